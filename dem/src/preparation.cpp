#include "bondlab/dem/preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bondlab/common/interrupt.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/validate.hpp"

namespace bondlab::dem {
namespace {

// Uniform [0, 1) from the 53 high bits: the mapping is ours, so streams are portable.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double void_ratio(const Walls& walls, double solid_area) {
  return (walls.width() * walls.height() - solid_area) / solid_area;
}

// Places discs of the given radii without overlap in [0, W] × [base, top] by random sequential
// addition; the band is raised by 10 % whenever a disc finds no room in 2000 draws.
std::vector<std::pair<double, double>> place_layer(const std::vector<double>& radii, double width,
                                                   double base, double& top, std::mt19937_64& rng) {
  const double rmax = *std::max_element(radii.begin(), radii.end());
  const double cell = 2.0 * rmax;
  for (;;) {
    const int nx = std::max(1, static_cast<int>(width / cell));
    const int ny = std::max(1, static_cast<int>((top - base) / cell));
    const double cw = width / nx, ch = (top - base) / ny;
    std::vector<std::vector<int>> grid(static_cast<std::size_t>(nx) * ny);
    std::vector<std::pair<double, double>> placed;
    placed.reserve(radii.size());
    bool ok = true;
    for (std::size_t a = 0; a < radii.size() && ok; ++a) {
      const double r = radii[a];
      bool found = false;
      for (int attempt = 0; attempt < 2000 && !found; ++attempt) {
        const double x = r + uniform(rng) * (width - 2.0 * r);
        const double y = base + r + uniform(rng) * (top - base - 2.0 * r);
        const int cx = std::min(nx - 1, static_cast<int>(x / cw));
        const int cy = std::min(ny - 1, static_cast<int>((y - base) / ch));
        bool free = true;
        for (int gy = std::max(0, cy - 1); gy <= std::min(ny - 1, cy + 1) && free; ++gy) {
          for (int gx = std::max(0, cx - 1); gx <= std::min(nx - 1, cx + 1) && free; ++gx) {
            for (const int b : grid[static_cast<std::size_t>(gy) * nx + gx]) {
              const double dx = placed[b].first - x, dy = placed[b].second - y, rs = radii[b] + r;
              if (dx * dx + dy * dy < rs * rs) {
                free = false;
                break;
              }
            }
          }
        }
        if (free) {
          grid[static_cast<std::size_t>(cy) * nx + cx].push_back(static_cast<int>(placed.size()));
          placed.emplace_back(x, y);
          found = true;
        }
      }
      ok = found;
    }
    if (ok) return placed;
    top = base + 1.1 * (top - base);
  }
}

// A signal (common/interrupt.hpp) stops the preparation between two steps. It keeps no checkpoint
// (a minute at full size): nothing was written, and the command starts again from the grading.
// `layer` 0: the 1D compression.
void stop_if_interrupted(const Engine& engine, std::int64_t steps, int layer) {
  if (!interrupt_requested()) return;
  throw_if_interrupted(
      [&] {
        std::ostringstream where;
        where << "at step " << steps << " (t = " << engine.time() << " s) of the preparation ("
              << (layer > 0 ? "layer " + std::to_string(layer) : std::string("1D compression"))
              << "); nothing was written: the preparation keeps no checkpoint and starts over";
        return where.str();
      },
      Continuation::rerun);
}

void check_preparation_config(const Config& c) {
  if (c.n_discs < 2) throw std::invalid_argument("sample.n_discs must be at least 2");
  if (c.layers < 1) throw std::invalid_argument("preparation.layers must be at least 1");
  if (!(c.void_ratio > 0.0)) throw std::invalid_argument("sample.void_ratio must be positive");
  if (!(c.width > 0.0)) throw std::invalid_argument("sample.width must be positive");
  if (!(c.compaction_rate > 0.0)) throw std::invalid_argument("preparation.compaction_rate must be positive");
  if (!(c.pressure > 0.0)) throw std::invalid_argument("preparation.pressure must be positive");
}

std::string grading_line(const GradingStats& g, const Config& c) {
  std::ostringstream line;
  line << "grading: " << g.classes << " classes, d10 " << g.d10 * 1e3 << " mm, d50 " << g.d50 * 1e3
       << " mm (target " << c.d50 * 1e3 << "), d60 " << g.d60 * 1e3 << " mm, C_u " << g.C_u << " (target "
       << c.C_u << ")";
  return line.str();
}

// What the stages of a preparation share: the settings, the state between stages, the solid
// area placed so far and the steps taken so far.
struct Preparation {
  const Config& c;
  const contactlaw::BondLaw& law;
  const EngineSettings& settings;
  const LogFunction& log;
  EngineState state;
  double solid_before = 0.0;
  std::int64_t total_steps = 0;

  void say(const std::string& line) const {
    if (log) log(line);
  }
};

// Preparation with rotation held (preparation.fixed_rotation): a disc with 1/I = 0 keeps its
// angular velocity, here zero, so the contacts slide but never roll. Free discs roll into the pores
// under the 1D load whatever their friction; held, they keep the under-compacted packing's void
// ratio, the way a real sand's angular grains and a rolling resistance do.
void hold_rotation(Particles& particles) {
  std::fill(particles.omega.begin(), particles.omega.end(), 0.0);
  std::fill(particles.inv_inertia.begin(), particles.inv_inertia.end(), 0.0);
}
// The discs' own inertia again (as Particles::add gives it, so a sample made this way has the same
// numbers as one made without holding), at rest in rotation.
void release_rotation(Particles& particles, const Config& c) {
  for (std::size_t a = 0; a < particles.size(); ++a) {
    particles.inv_inertia[a] = Particles::disc_inverse_inertia(particles.r[a], c.density, c.thickness);
    particles.omega[a] = 0.0;
  }
}

// Compacts a layer: the top wall moves down at a constant speed and stops exactly at H_k. Returns
// the steps taken.
std::int64_t compact_layer(const Preparation& p, Engine& engine, double H_k, double speed, int k) {
  const double dt = engine.time_step();
  std::int64_t steps = 0;
  while (engine.walls().pos[kTop] > H_k) {
    const double remaining = engine.walls().pos[kTop] - H_k;
    engine.walls().vel[kTop] = -std::min(speed, remaining / dt);
    engine.step();
    if (++steps > p.c.max_steps) throw std::runtime_error("layer compaction did not reach its height");
    if (steps % 100 == 0) stop_if_interrupted(engine, p.total_steps + steps, k);
    if (steps % 1000 == 0) check_physical_state(engine.particles(), engine.walls(), steps, engine.time());
  }
  engine.walls().vel[kTop] = 0.0;
  engine.walls().pos[kTop] = H_k;
  return steps;
}

// Lets the layer settle (lighter criterion between layers, the full one at the end); `steps`
// counts on from the compaction's.
void settle_layer(const Preparation& p, Engine& engine, std::int64_t& steps, int k, int L) {
  const double ratio_goal = k == L ? p.c.unbalanced_force_ratio : 10.0 * p.c.unbalanced_force_ratio;
  for (std::int64_t s = 0; s < p.c.max_steps; s += 100) {
    engine.run(100);
    steps += 100;
    check_physical_state(engine.particles(), engine.walls(), steps, engine.time());
    stop_if_interrupted(engine, p.total_steps + steps, k);
    if (engine.unbalanced_force_ratio() < ratio_goal) break;
  }
}

// Layer k of L of the under-compaction: placed loosely on the layers below, compacted to the
// layer's target height, settled.
void add_layer(Preparation& p, int k, int L, const std::vector<double>& diameters, std::mt19937_64& rng) {
  const Config& c = p.c;
  const double W = c.width;
  const std::size_t first = static_cast<std::size_t>(c.n_discs) * (k - 1) / L;
  const std::size_t last = static_cast<std::size_t>(c.n_discs) * k / L;
  std::vector<double> radii;
  double layer_area = 0.0;
  for (std::size_t a = first; a < last; ++a) {
    radii.push_back(0.5 * diameters[a]);
    layer_area += std::numbers::pi * radii.back() * radii.back();
  }
  double base = 0.0;
  for (std::size_t a = 0; a < p.state.particles.size(); ++a) {
    base = std::max(base, p.state.particles.y[a] + p.state.particles.r[a]);
  }
  // Loose placement at a solid fraction of about 0.4 (random sequential addition jams at 0.55).
  double top = base + layer_area / (W * 0.4);
  const auto placed = place_layer(radii, W, base, top, rng);
  for (std::size_t a = 0; a < radii.size(); ++a) {
    p.state.particles.add(placed[a].first, placed[a].second, radii[a], c.density, c.thickness);
  }
  p.state.walls.pos[kTop] = top;
  p.state.walls.vel = {0.0, 0.0, 0.0, 0.0};
  if (c.fixed_rotation >= 2) hold_rotation(p.state.particles);
  const double solid = p.solid_before + layer_area;
  const double U_k = L > 1 ? c.under_compaction * static_cast<double>(L - k) / (L - 1) : 0.0;
  const double e_k = c.void_ratio * (1.0 + U_k);
  const double H_k = (1.0 + e_k) * solid / W;
  Engine engine = restore_engine(p.state, p.law, p.settings);
  const double speed = c.compaction_rate * (top - H_k > 0.0 ? top - base : 0.0);
  std::int64_t steps = compact_layer(p, engine, H_k, speed, k);
  settle_layer(p, engine, steps, k, L);
  p.total_steps += steps;
  p.state = capture(engine);
  p.solid_before = solid;
  std::ostringstream msg;
  msg << "layer " << k << "/" << L << ": " << radii.size() << " discs, void ratio of layers 1-" << k << " "
      << void_ratio(engine.walls(), solid) << " (target " << e_k << "), " << steps << " steps";
  p.say(msg.str());
}

// 1D compression with friction mu from the under-compacted state: top wall servo-controlled at
// `pressure`, bottom and lateral walls fixed, until the stress and the unbalanced force settle.
Engine compress_1d(const Preparation& p, double mu, std::int64_t& steps) {
  const Config& c = p.c;
  const StressServo servo{c.servo_alpha, c.servo_max_speed, c.servo_integral};
  auto parameters = p.law.parameters();
  parameters.mu = mu;
  EngineState start = p.state;
  if (c.fixed_rotation >= 1) hold_rotation(start.particles);
  Engine engine = restore_engine(start, contactlaw::BondLaw(parameters), p.settings);
  steps = 0;
  bool settled = false;
  while (steps < c.max_steps && !settled) {
    for (int s = 0; s < 100; ++s) {
      engine.walls().vel[kTop] = servo.velocity(engine.walls(), kTop, c.pressure, c.thickness,
                                                engine.wall_stiffness(), engine.time_step());
      engine.step();
    }
    steps += 100;
    check_physical_state(engine.particles(), engine.walls(), steps, engine.time());
    stop_if_interrupted(engine, p.total_steps + steps, 0);
    const double error = std::fabs(engine.walls().stress(kTop, c.thickness) / c.pressure - 1.0);
    settled = error < c.stress_tolerance && engine.unbalanced_force_ratio() < c.unbalanced_force_ratio;
  }
  if (!settled)
    throw std::runtime_error("1D compression did not reach equilibrium within equilibrium.max_steps");
  engine.walls().vel = {0.0, 0.0, 0.0, 0.0};
  engine.walls().servo_integral = {0.0, 0.0, 0.0, 0.0};
  return engine;
}

// How far a packing at e settles under the pressure depends on its friction; with
// preparation.void_ratio_tolerance > 0 the friction of this stage is calibrated by bisection
// (each try restarts from the under-compacted state) until the settled sample has the target
// void ratio: looser than the target -> less friction, denser -> more. The tests then run with
// contact.mu. This is the friction-controlled target-porosity technique of DEM practice.
// `best` receives the compressed sample closest to the target.
void compress_to_void_ratio(Preparation& p, PreparationReport& report, std::optional<Engine>& best) {
  const Config& c = p.c;
  double mu = p.law.parameters().mu;
  double mu_lo = 0.0, mu_hi = -1.0;  // -1: no upper bound found yet
  double best_error = std::numeric_limits<double>::infinity();
  const int tries = c.void_ratio_tolerance > 0.0 ? 8 : 1;
  for (int attempt = 0; attempt < tries; ++attempt) {
    std::int64_t steps = 0;
    Engine engine = compress_1d(p, mu, steps);
    p.total_steps += steps;
    const double e = void_ratio(engine.walls(), p.solid_before);
    std::ostringstream msg;
    msg << "1D compression at " << c.pressure / 1e3 << " kPa with mu " << mu << ": void ratio " << e << ", "
        << steps << " steps";
    p.say(msg.str());
    const double error = e - c.void_ratio;
    if (std::fabs(error) < best_error) {
      best_error = std::fabs(error);
      best.emplace(std::move(engine));
      report.friction_1d = mu;
    }
    if (best_error <= c.void_ratio_tolerance) break;
    if (error < 0.0)
      mu_lo = mu;  // settled too dense: more friction
    else
      mu_hi = mu;
    mu = mu_hi < 0.0 ? 2.0 * std::max(mu, 0.05) : 0.5 * (mu_lo + mu_hi);
  }
}

void report_prepared(const Preparation& p, const Engine& engine, PreparationReport& report) {
  report.height = engine.walls().height();
  report.void_ratio = void_ratio(engine.walls(), p.solid_before);
  report.sigma_y = engine.walls().stress(kTop, p.c.thickness);
  report.unbalanced_force_ratio = engine.unbalanced_force_ratio();
  report.coordination = engine.coordination_number();
  report.steps = p.total_steps;
  std::ostringstream msg;
  msg << "prepared: sigma_y " << report.sigma_y / 1e3 << " kPa, void ratio " << report.void_ratio
      << " (after under-compaction " << report.void_ratio_ucm << ", target " << p.c.void_ratio
      << "), 1D friction " << report.friction_1d << ", height " << report.height * 1e3 << " mm, coordination "
      << report.coordination;
  p.say(msg.str());
}

}  // namespace

Sample prepare_sample(const Config& c, const LogFunction& log) {
  const auto started = std::chrono::steady_clock::now();
  check_preparation_config(c);
  apply_threads(c);

  const GradingTarget target{c.size_classes, c.d_min, c.d_max, c.d50, c.C_u};
  const auto diameters = generate_diameters(target, c.n_discs, c.seed);
  PreparationReport report;
  report.grading = grading_stats(diameters);
  if (log) log(grading_line(report.grading, c));

  auto parameters = frictional_parameters(c);
  if (c.friction >= 0.0) parameters.mu = c.friction;
  const contactlaw::BondLaw law(parameters);
  const EngineSettings settings = engine_settings(c);
  std::mt19937_64 rng(c.seed * 0x9E3779B97F4A7C15ull + 1);

  Preparation p{c, law, settings, log, {}};
  p.state.walls.pos = {0.0, c.width, 0.0, 0.0};
  const int L = std::min(c.layers, c.n_discs);
  for (int k = 1; k <= L; ++k) add_layer(p, k, L, diameters, rng);
  report.void_ratio_ucm = void_ratio(p.state.walls, p.solid_before);

  std::optional<Engine> best;
  compress_to_void_ratio(p, report, best);
  Engine& engine = *best;
  report_prepared(p, engine, report);
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EngineState prepared = capture(engine);
  if (c.fixed_rotation >= 1) release_rotation(prepared.particles, c);
  // Renumbered so that neighbours have nearby numbers (cache, thread ranges); see spatially_ordered.
  return {c, spatially_ordered(prepared), report};
}

}  // namespace bondlab::dem
