#include "bondlab/dem/biaxial.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bondlab/common/interrupt.hpp"
#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/validate.hpp"
#include "checkpoint.hpp"

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

namespace {

// Steps over which the lateral walls' servo velocity is averaged for the affine field of local
// damping: far longer than the servo's own response (a few steps, whose jitter must not reach the
// damping reference), far shorter than a change of the dilation rate (thousands of steps per 0.1 %).
constexpr double kAffineSmoothingSteps = 1000.0;

// Identifies a run, so that --resume refuses a checkpoint of another test.
std::string signature(const BiaxialRun& run) {
  return run.sample_name + "\n" + to_toml(run.config) + "\n" + cl::format_law(run.law) + "\n" +
         run.law_origin;
}

// RMS of the discs' velocity about the walls' affine field (Walls::affine_vel).
double velocity_fluctuation(const Engine& engine) {
  const auto& p = engine.particles();
  const auto& w = engine.walls();
  const double gx = (w.affine_vel[kRight] - w.affine_vel[kLeft]) / w.width();
  const double gy = (w.affine_vel[kTop] - w.affine_vel[kBottom]) / w.height();
  double sum = 0.0;
  std::size_t moving = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (!(p.inv_mass[a] > 0.0)) continue;
    const double ux = p.vx[a] - (w.affine_vel[kLeft] + gx * (p.x[a] - w.pos[kLeft]));
    const double uy = p.vy[a] - (w.affine_vel[kBottom] + gy * (p.y[a] - w.pos[kBottom]));
    sum += ux * ux + uy * uy;
    ++moving;
  }
  return moving > 0 ? std::sqrt(sum / static_cast<double>(moving)) : 0.0;
}

// A record of the engine's state; with an interval of steps, its mean wall stresses and rates.
SeriesRow measure(const Engine& engine, const BiaxialInfo& info, const Config& c,
                  const RecordInterval* interval = nullptr) {
  const auto& w = engine.walls();
  SeriesRow row;
  row.step = engine.steps_done();
  row.time = engine.time();
  row.axial_strain = (info.H0 - w.height()) / info.H0;
  const double area = w.width() * w.height();
  row.volumetric_strain = (area - info.A0) / info.A0;  // dilation positive
  const bool averaged = interval != nullptr && interval->steps > 0;
  row.sigma1 =
      averaged ? interval->sum_sigma_y / static_cast<double>(interval->steps) : w.sigma_y(c.thickness);
  row.sigma3 =
      averaged ? interval->sum_sigma_x / static_cast<double>(interval->steps) : w.sigma_x(c.thickness);
  row.p = 0.5 * (row.sigma1 + row.sigma3);
  row.q = 0.5 * (row.sigma1 - row.sigma3);
  row.void_ratio = (area - info.solid_area) / info.solid_area;
  row.coordination = engine.coordination_number();
  const auto counts = engine.bond_counts();
  row.bonds_intact = counts.intact;
  row.bonds_broken_tension = counts.broken_tension;
  row.bonds_broken_shear = counts.broken_shear;
  row.bonds_crushed = counts.crushed;
  row.kinetic_energy = engine.kinetic_energy();
  row.unbalanced_force_ratio = engine.unbalanced_force_ratio();
  row.velocity_fluctuation = velocity_fluctuation(engine);
  if (averaged && engine.time() > interval->start_time && row.p > 0.0) {
    const double dt = engine.time() - interval->start_time;
    const double rate_1 = (interval->start_height - w.height()) / (interval->start_height * dt);
    const double rate_3 = (interval->start_width - w.width()) / (interval->start_width * dt);
    const double shear_rate = std::fabs(rate_1 - rate_3);
    row.inertial_number = shear_rate * c.d50 * std::sqrt(c.density / row.p);
    row.fluctuation_ratio = shear_rate > 0.0 ? row.velocity_fluctuation / (shear_rate * c.d50) : 0.0;
  }
  row.sigma3_error = (row.sigma3 - info.sigma3) / info.sigma3;
  return row;
}

Snapshot snapshot(const Engine& engine, double axial_strain) {
  Snapshot s;
  s.step = engine.steps_done();
  s.time = engine.time();
  s.axial_strain = axial_strain;
  const auto& p = engine.particles();
  s.particles.x = p.x;
  s.particles.y = p.y;
  s.particles.r = p.r;
  s.particles.vx = p.vx;
  s.particles.vy = p.vy;
  s.particles.theta = p.theta;
  s.particles.omega = p.omega;
  s.contacts = engine.contact_records();
  s.layout = history_layout(engine.law());
  return s;
}

// Where an interrupted run stopped, and what it kept.
std::string stop_point(const Engine& engine, const ProtocolState& ps,
                       const std::filesystem::path& checkpoint) {
  std::ostringstream where;
  where << "at step " << engine.steps_done() << " (t = " << engine.time() << " s, "
        << (ps.stage == 0 ? "consolidating" : "shearing") << ")";
  if (checkpoint.empty())
    where << "; this run keeps no checkpoint";
  else
    where << "; checkpoint " << checkpoint.string() << " written";
  return where.str();
}

void check_biaxial_config(const Config& c) {
  if (!(c.sigma3 > 0.0)) throw std::invalid_argument("biaxial.sigma3 must be positive");
  if (!(c.max_axial_strain > 0.0 && c.max_axial_strain < 0.9)) {
    throw std::invalid_argument("biaxial.max_axial_strain must lie in (0, 0.9)");
  }
  if (!(c.record_every > 0.0) || !(c.snapshot_every > 0.0)) {
    throw std::invalid_argument("biaxial.record_every and biaxial.snapshot_every must be positive");
  }
}

// ε̇ from the inertial number: I = ε̇ d50 √(ρ/σ3); a rate too fast for a quasi-static test is refused.
void set_strain_rate(BiaxialInfo& info, const Config& c) {
  const double inertia_scale = c.d50 * std::sqrt(c.density / c.sigma3);
  info.strain_rate = c.strain_rate > 0.0 ? c.strain_rate : c.inertial_number / inertia_scale;
  info.inertial_number = info.strain_rate * inertia_scale;
  if (info.inertial_number > c.max_inertial_number) {
    std::ostringstream message;
    message << "axial strain rate " << info.strain_rate
            << " 1/s gives the inertial number I = " << info.inertial_number
            << " > biaxial.max_inertial_number = " << c.max_inertial_number
            << ": the test would not be quasi-static (lower biaxial.strain_rate)";
    throw std::invalid_argument(message.str());
  }
}

// The engine at the checkpoint (resumed), or at the prepared sample with its walls at rest and its
// bonds formed.
Engine start_engine(const Sample& sample, const BiaxialRun& run, const cl::AnyLaw& law,
                    const EngineSettings& settings, const std::string& sig, ProtocolState& ps) {
  const bool have_checkpoint =
      run.resume && !run.checkpoint.empty() && std::filesystem::exists(run.checkpoint);
  if (have_checkpoint) return restore_engine(read_checkpoint(run.checkpoint, sig, ps), law, settings);
  Engine fresh = restore_engine(sample.state, law, settings);
  fresh.walls().vel = {0.0, 0.0, 0.0, 0.0};
  fresh.walls().servo_integral = {0.0, 0.0, 0.0, 0.0};
  ps.info.bonds_formed = fresh.bond_contacts(ps.info.bond_gap);
  return fresh;
}

// The two stages of the test on a started engine, with what each step does besides stepping.
struct BiaxialProtocol {
  const BiaxialRun& run;
  const Config& c;
  const std::string& sig;
  Engine& engine;
  ProtocolState& ps;
  StressServo servo;
  double dt, k_wall;

  void report(bool consolidating, double strain, double q, double error) const {
    if (!run.progress) return;
    const auto counts = engine.bond_counts();
    run.progress({consolidating, strain, c.max_axial_strain, q, error,
                  counts.broken_tension + counts.broken_shear, engine.steps_done()});
  }

  void after_step() {
    const std::int64_t s = engine.steps_done();
    const bool periodic = c.checkpoint_every > 0 && !run.checkpoint.empty() && s % c.checkpoint_every == 0;
    if (periodic) write_checkpoint(run.checkpoint, sig, capture(engine), ps);
    // A non-finite or impossible state stops the run (exit 1, with its step) instead of looping on.
    if (s % 100 == 0) check_physical_state(engine.particles(), engine.walls(), s, engine.time());
    if (s == run.kill_at_step) std::raise(run.kill_signal);  // testing aid: killed, or signalled
    // A signal (common/interrupt.hpp): stop here, between two steps, where a checkpoint resumes.
    if (interrupt_requested()) {
      if (!periodic && !run.checkpoint.empty()) write_checkpoint(run.checkpoint, sig, capture(engine), ps);
      throw Interrupted(interrupt_signal(), stop_point(engine, ps, run.checkpoint),
                        Continuation::resume_flag);
    }
  }

  // Consolidated: the reference sizes, the first record and snapshot, the shearing stage.
  void start_shearing(Walls& walls) {
    auto& info = ps.info;
    ps.stage = 1;
    walls.vel = {0.0, 0.0, 0.0, 0.0};
    info.H0 = walls.height();
    info.W0 = walls.width();
    info.A0 = info.H0 * info.W0;
    info.shear_start_step = engine.steps_done();
    ps.series.push_back(measure(engine, info, c));
    ps.snapshots.push_back(snapshot(engine, 0.0));
    ps.next_record = c.record_every;
    ps.next_snapshot = c.snapshot_every;
    ps.interval.restart(engine);
  }

  // ---- consolidation: all four walls servo-controlled to σ3
  void consolidate() {
    auto& info = ps.info;
    while (ps.stage == 0) {
      auto& walls = engine.walls();
      for (int w = 0; w < 4; ++w) walls.vel[w] = servo.velocity(walls, w, c.sigma3, c.thickness, k_wall, dt);
      engine.step();
      ++info.consolidation_steps;
      if (info.consolidation_steps % 100 == 0) {
        double worst = 0.0;
        for (int w = 0; w < 4; ++w)
          worst = std::max(worst, std::fabs(walls.stress(w, c.thickness) / c.sigma3 - 1.0));
        if (info.consolidation_steps % 1000 == 0) report(true, 0.0, 0.0, worst);
        if (worst < c.stress_tolerance && engine.unbalanced_force_ratio() < c.unbalanced_force_ratio) {
          start_shearing(walls);
        } else if (info.consolidation_steps >= c.max_steps) {
          throw std::runtime_error("consolidation did not reach equilibrium within equilibrium.max_steps");
        }
      }
      after_step();
    }
  }

  // The affine field of local damping follows the lateral walls' smoothed servo velocities.
  void update_affine_field(Walls& walls, double v_axial) {
    for (int side = 0; side < 2; ++side) {
      double& mean = ps.lateral_mean_velocity[side];
      mean += (walls.vel[side == 0 ? kLeft : kRight] - mean) / kAffineSmoothingSteps;
    }
    // The reference is the deformation alone, without the lateral walls' common drift. Between
    // frictionless platens nothing but the two servos holds the sample sideways, and a reference
    // that moved with them would push every disc lagging behind it the same way (a damping force
    // opposes the velocity relative to the reference): a sideways slip of the sample, once a
    // band forms, fed itself, and both walls ran at the speed cap with σ3 off by 3.5 and 7.4 %
    // for two of four 800-disc samples (R_tb = 2 kN, σ3 = 50 kPa; within 0.14 % without it).
    const double drift = 0.5 * (ps.lateral_mean_velocity[0] + ps.lateral_mean_velocity[1]);
    walls.affine_vel = {ps.lateral_mean_velocity[0] - drift, ps.lateral_mean_velocity[1] - drift, v_axial,
                        -v_axial};
  }

  // A record (with the interval's means) and a snapshot when the strain has passed their next marks.
  void record_if_due(double strain, bool done) {
    if (strain >= ps.next_record || done) {
      ps.series.push_back(measure(engine, ps.info, c, &ps.interval));
      ps.interval.restart(engine);
      while (ps.next_record <= strain) ps.next_record += c.record_every;
      const auto& row = ps.series.back();
      report(false, strain, row.q, row.sigma3_error);
    }
    if (strain >= ps.next_snapshot || done) {
      ps.snapshots.push_back(snapshot(engine, strain));
      while (ps.next_snapshot <= strain) ps.next_snapshot += c.snapshot_every;
    }
  }

  // ---- drained compression at constant ε̇, lateral walls servo-controlled to σ3
  void shear() {
    const auto& info = ps.info;
    const double v_axial = 0.5 * info.strain_rate * info.H0;
    // While shearing, a lateral wall must follow the sample's lateral expansion (ε̇·W0/2 and more when
    // it dilates) and, once a shear band has formed, the block that slides on it towards one wall (up
    // to the axial walls' closing speed ε̇·H0): the servo's speed cap is raised to twice their sum.
    StressServo lateral = servo;
    lateral.v_max = std::max(servo.v_max, 2.0 * info.strain_rate * (info.W0 + info.H0));
    while (ps.stage == 1) {
      auto& walls = engine.walls();
      walls.vel[kTop] = -v_axial;
      walls.vel[kBottom] = v_axial;
      for (const int w : {kLeft, kRight})
        walls.vel[w] = lateral.velocity(walls, w, c.sigma3, c.thickness, k_wall, dt);
      if (c.damp_fluctuation != 0) update_affine_field(walls, v_axial);
      engine.step();
      ps.interval.add(walls, c.thickness);
      const double strain = (info.H0 - walls.height()) / info.H0;
      const bool done = strain >= c.max_axial_strain;
      record_if_due(strain, done);
      if (done) ps.stage = 2;
      after_step();
    }
  }
};

}  // namespace

std::pair<double, double> peak_q(const std::vector<SeriesRow>& series) {
  double q = 0.0, strain = 0.0;
  for (const auto& row : series) {
    if (row.q > q) {
      q = row.q;
      strain = row.axial_strain;
    }
  }
  return {q, strain};
}

BiaxialResult run_biaxial(const Sample& sample, const BiaxialRun& run) {
  const auto started = std::chrono::steady_clock::now();
  const Config& c = run.config;
  check_biaxial_config(c);
  apply_threads(c);
  // The law as the file gives it, effects and all (InputError for effects it cannot build).
  const cl::AnyLaw law = cl::make_law(run.law, run.law_origin);

  ProtocolState ps;
  auto& info = ps.info;
  info.law_origin = run.law_origin;
  info.law = run.law;
  info.sigma3 = c.sigma3;
  info.solid_area = sample.state.particles.solid_area();
  set_strain_rate(info, c);
  const std::string sig = signature(run);
  const EngineSettings settings = engine_settings(c);

  double d_min = std::numeric_limits<double>::infinity();
  for (const double r : sample.state.particles.r) d_min = std::min(d_min, 2.0 * r);
  info.bond_gap = c.bond_gap_tolerance * d_min;

  Engine engine = start_engine(sample, run, law, settings, sig, ps);
  info.time_step = engine.time_step();
  info.critical_time_step = engine.critical_time_step();
  info.contact_kernel = engine.contact_kernel();
  const std::int64_t start_steps = engine.steps_done();
  const std::size_t n = engine.particles().size();

  BiaxialProtocol protocol{run,
                           c,
                           sig,
                           engine,
                           ps,
                           StressServo{c.servo_alpha, c.servo_max_speed, c.servo_integral},
                           engine.time_step(),
                           engine.wall_stiffness()};
  protocol.consolidate();
  protocol.shear();

  BiaxialResult result;
  result.info = info;
  result.series = std::move(ps.series);
  result.snapshots = std::move(ps.snapshots);
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  result.particle_steps = static_cast<std::int64_t>(n) * (engine.steps_done() - start_steps);
  return result;
}

}  // namespace bondlab::dem
