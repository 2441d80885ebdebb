// DEM throughput benchmark. Two problems:
//  * "lammps": the problem of bench/dem/lammps_biax2d.in (5,040 discs on a 70×72 lattice, 6-9 mm in
//    10 classes, k_n 1.5e8 N/m, k_s 1.0e8 N/m, μ 0.5, normal viscous damping, Δt 5e-6 s, skin
//    1.5 mm): settle under 50 g frictionless (phase A), 1 g with friction (phase B), then compress
//    the bed with the top wall moving down at 0.1 m/s (phase C, the timed phase);
//  * "--sample FILE": drained biaxial shearing of a prepared sample with bonds (R_tb = 1 kN).
// Phase C / shearing is timed on 1 thread and on 2 threads from the same state; the figures are
// particle-steps per second (discs × steps / wall seconds) and bytes per disc.
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/state.hpp"

namespace {

namespace cl = bondlab::contactlaw;
namespace dem = bondlab::dem;
namespace paper = bondlab::paper;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

struct Timing {
  double seconds = 0.0;
  std::int64_t steps = 0;
  std::size_t discs = 0, memory = 0;
  [[nodiscard]] double rate() const {
    return static_cast<double>(discs) * static_cast<double>(steps) / seconds;
  }
};

// The LAMMPS script's normal damping is a rate γ_n: F = m_eff·γ_n·v_n. bondlab's is a fraction of
// critical, F = 2β√(k m_eff)·v_n; β is matched at the median pair (d = 7.5 mm), same cost per contact.
double matched_beta(double gamma_n) {
  const double m = paper::dem_density * M_PI * 3.75e-3 * 3.75e-3;
  return gamma_n * std::sqrt(0.5 * m) / (2.0 * std::sqrt(paper::dem_k_n));
}

Timing lammps_problem(std::int64_t steps_a, std::int64_t steps_b, std::int64_t steps_c, int threads) {
  omp_set_num_threads(threads);  // phases A and B too: a busy machine makes idle threads costly
  const int nx = 70, ny = 72;
  const double sp = 0.0095, W = nx * sp, H = ny * sp * 1.05;
  dem::Particles p;
  std::mt19937_64 rng(4711);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double d = 0.006 + 0.003 * std::floor(u(rng) * 10.0) / 9.0;
      p.add((i + 0.5) * sp, (j + 0.5) * sp, 0.5 * d, paper::dem_density, 1.0);
      p.vx.back() = 2.0 * u(rng) - 1.0;
      p.vy.back() = 2.0 * u(rng) - 1.0;
    }
  }
  dem::Walls walls;
  walls.pos = {0.0, W, 0.0, H};
  dem::EngineSettings s;
  s.time_step = 5.0e-6;
  s.skin = 0.0015;
  s.contact_damping = matched_beta(2.0e4);
  auto frictionless = cl::paper_dem(0.0);
  frictionless.mu = 0.0;
  s.gravity_y = -490.5;
  dem::Engine a(p, walls, cl::BondLaw(frictionless), s);
  a.run(steps_a);
  s.gravity_y = -9.81;
  auto state = dem::capture(a);
  dem::Engine b = dem::restore_engine(state, cl::BondLaw(cl::paper_dem(0.0)), s);
  b.run(steps_b);
  // Phase C: the top wall starts 4.5 mm above the highest disc centre and moves down at 0.1 m/s.
  double ymax = 0.0;
  for (const double y : b.particles().y) ymax = std::max(ymax, y);
  state = dem::capture(b);
  state.walls.pos[dem::kTop] = ymax + 0.0045;
  state.walls.vel = {0.0, 0.0, 0.0, -0.1};
  dem::Engine c = dem::restore_engine(state, cl::BondLaw(cl::paper_dem(0.0)), s);
  const auto t0 = std::chrono::steady_clock::now();
  c.run(steps_c);
  Timing t{seconds_since(t0), steps_c, c.particles().size(), c.memory_bytes()};
  std::fprintf(stderr, "  phase C (%d thread%s): top wall at %.4f m, force %.1f N, %lld list builds\n",
               threads, threads == 1 ? "" : "s", c.walls().pos[dem::kTop], c.walls().force[dem::kTop],
               static_cast<long long>(c.list_builds()));
  return t;
}

Timing shear_sample(const dem::Sample& sample, std::int64_t steps, int threads) {
  omp_set_num_threads(threads);
  const auto& c = sample.config;
  const cl::BondLaw law(dem::dem_parameters(c, 1000.0));
  dem::Engine e = dem::restore_engine(sample.state, law, dem::engine_settings(c));
  e.bond_contacts(c.bond_gap_tolerance * c.d_min);
  const double rate = c.inertial_number / (c.d50 * std::sqrt(c.density / c.sigma3));
  const double v = 0.5 * rate * e.walls().height();
  const dem::StressServo servo{c.servo_alpha, c.servo_max_speed, c.servo_integral};
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t s = 0; s < steps; ++s) {
    auto& w = e.walls();
    w.vel[dem::kTop] = -v;
    w.vel[dem::kBottom] = v;
    for (const int k : {dem::kLeft, dem::kRight}) {
      w.vel[k] = servo.velocity(w, k, c.sigma3, c.thickness, e.wall_stiffness(), e.time_step());
    }
    e.step();
  }
  return {seconds_since(t0), steps, e.particles().size(), e.memory_bytes()};
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t steps_a = 30000, steps_b = 40000, steps_c = 40000;
  std::string sample_path;
  int max_threads = 2;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string key = argv[k];
    const std::int64_t value = std::atoll(argv[k + 1]);
    if (key == "--steps-a")
      steps_a = value;
    else if (key == "--steps-b")
      steps_b = value;
    else if (key == "--steps-c")
      steps_c = value;
    else if (key == "--sample")
      sample_path = argv[k + 1];
    else if (key == "--threads")
      max_threads = static_cast<int>(value);
    else {
      std::fprintf(
          stderr,
          "usage: dem_bench [--steps-a N] [--steps-b N] [--steps-c N] [--sample FILE] [--threads 1|2]\n");
      return 2;
    }
  }
  if (!sample_path.empty()) {
    const auto sample = dem::read_sample(sample_path);
    const auto one = shear_sample(sample, steps_c, 1);
    const auto two = max_threads > 1 ? shear_sample(sample, steps_c, 2) : one;
    std::printf("bondlab biaxial shearing, bonded (R_tb 1 kN): %zu discs, %lld steps\n", one.discs,
                static_cast<long long>(one.steps));
    std::printf("bondlab_shear_1thread_particle_steps_per_s %.4g\n", one.rate());
    std::printf("bondlab_shear_2threads_particle_steps_per_s %.4g\n", two.rate());
    std::printf("bondlab_shear_speedup_1_to_2_threads %.3f\n", two.rate() / one.rate());
    std::printf("bondlab_engine_bytes_per_disc %.1f\n",
                static_cast<double>(one.memory) / static_cast<double>(one.discs));
    return 0;
  }
  const auto one = lammps_problem(steps_a, steps_b, steps_c, 1);
  const auto two = max_threads > 1 ? lammps_problem(steps_a, steps_b, steps_c, 2) : one;
  std::printf("bondlab lammps_biax2d problem: %zu discs, phase C %lld steps\n", one.discs,
              static_cast<long long>(one.steps));
  std::printf("bondlab_1thread_seconds %.4f\n", one.seconds);
  std::printf("bondlab_1thread_particle_steps_per_s %.4g\n", one.rate());
  std::printf("bondlab_2threads_particle_steps_per_s %.4g\n", two.rate());
  std::printf("bondlab_speedup_1_to_2_threads %.3f\n", two.rate() / one.rate());
  std::printf("bondlab_engine_bytes_per_disc %.1f\n",
              static_cast<double>(one.memory) / static_cast<double>(one.discs));
  std::printf("bondlab_peak_rss_bytes_per_disc %.1f\n",
              static_cast<double>(peak_rss_kb()) * 1024.0 / static_cast<double>(one.discs));
  return 0;
}
