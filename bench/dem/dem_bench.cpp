// DEM throughput benchmark. Two problems:
//  * "lammps": the problem of bench/dem/lammps_biax2d.in (5,040 discs on a 70×72 lattice, 6-9 mm in
//    10 classes, k_n 1.5e8 N/m, k_s 1.0e8 N/m, μ 0.5, normal viscous damping, Δt 5e-6 s, skin
//    1.5 mm): settle under 50 g frictionless (phase A), 1 g with friction (phase B), then compress
//    the bed with the top wall moving down at 0.1 m/s (phase C, the timed phase);
//  * "--sample FILE": drained biaxial shearing of a prepared sample with bonds (R_tb = 1 kN).
// Phase C / shearing is timed from the same state on one thread pinned to each CPU, on one unpinned
// thread and on --threads threads (default 2); the figures are particle-steps per second
// (discs × steps / wall seconds) and bytes per disc.
#include <malloc.h>
#include <omp.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/setup.hpp"
#include "bondlab/dem/state.hpp"

namespace {

namespace cl = bondlab::contactlaw;
namespace dem = bondlab::dem;
namespace paper = bondlab::paper;

// CPU time of the process [s]: on a loaded machine it counts only the time the run was on a CPU.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The machine, printed with every set of figures: the CPU model (from /proc/cpuinfo), the CPUs
// this process may use and the load average (other work changes every wall-clock figure).
void print_machine() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown";
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  sched_getaffinity(0, sizeof allowed, &allowed);
  double load[3] = {0.0, 0.0, 0.0};
  getloadavg(load, 3);
  std::printf("cpu_model %s\ncpus_allowed %d\nload_average %.2f %.2f %.2f\n", model.c_str(),
              CPU_COUNT(&allowed), load[0], load[1], load[2]);
}

long peak_rss_kb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// A hash of the final positions: equal fingerprints mean bit-identical trajectories (the engine's
// results do not depend on the thread count, and an optimisation must not change them either).
std::string fingerprint(const dem::Engine& e) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the bytes of x and y
  for (const auto* v : {&e.particles().x, &e.particles().y}) {
    for (const double d : *v) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &d, sizeof bits);
      for (int b = 0; b < 8; ++b) h = (h ^ ((bits >> (8 * b)) & 0xffU)) * 1099511628211ULL;
    }
  }
  char text[32];
  std::snprintf(text, sizeof text, "positions %016llx", static_cast<unsigned long long>(h));
  return text;
}

struct Timing {
  double seconds = 0.0;
  std::int64_t steps = 0;
  std::size_t discs = 0, memory = 0;
  std::int64_t contacts = 0;  // disc-disc contacts at the end (the contact updates per step)
  double cpu = 0.0;           // CPU seconds of the process during the run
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

// Phases A and B of the LAMMPS script; returns the state at the start of phase C and its settings.
std::pair<dem::EngineState, dem::EngineSettings> lammps_bed(std::int64_t steps_a, std::int64_t steps_b) {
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
  // The discs fell from a lattice into a bed and no longer lie in their lattice order; renumber
  // them in space, as bondlab prepare does for its samples and LAMMPS does for its atoms by
  // default (atom_modify sort, every 1000 steps).
  return {dem::spatially_ordered(state), s};
}

// Phase C from its start state. Results do not depend on the thread count, so every timing runs
// exactly the same trajectory (the fingerprints printed on stderr show it).
Timing lammps_phase_c(const dem::EngineState& start, const dem::EngineSettings& s, std::int64_t steps,
                      const std::string& label) {
  dem::Engine c = dem::restore_engine(start, cl::BondLaw(cl::paper_dem(0.0)), s);
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds();
  c.run(steps);
  Timing t{seconds_since(t0), steps, c.particles().size(), c.memory_bytes()};
  t.cpu = cpu_seconds() - cpu0;
  std::fprintf(stderr, "  phase C (%s): top wall at %.4f m, force %.10g N, %lld list builds, %s\n",
               label.c_str(), c.walls().pos[dem::kTop], c.walls().force[dem::kTop],
               static_cast<long long>(c.list_builds()), fingerprint(c).c_str());
  return t;
}

// The bonded law of the shearing benchmark (bonds of strength R_tb = r_tb; 0: none, frictional
// contacts): the base law, or the extended law with the named effect at its typical values
// ("none": the extended law without effects).
cl::AnyLaw shear_law(const dem::Config& c, const std::string& effect, double r_tb) {
  const auto p = dem::dem_parameters(c, r_tb);
  if (effect.empty()) return cl::BondLaw(p);
  if (effect == "none") return cl::ExtendedLaw(p, {});
  const auto* found = cl::EffectRegistry::instance().find(effect);
  if (found == nullptr) {
    std::fprintf(stderr, "dem_bench: unknown effect '%s' (known: %s)\n", effect.c_str(),
                 cl::EffectRegistry::instance().names().c_str());
    std::exit(2);
  }
  cl::ActiveEffect active{found, {}};
  for (const auto& parameter : found->parameters()) active.values.push_back(parameter.typical);
  return cl::ExtendedLaw(p, {active});
}

// --simd 0: the scalar contact walk throughout (EngineSettings::simd_contacts), for comparison.
bool g_simd_contacts = true;
// --simd-max-intact-share X: the SIMD walk while intact bonds are at most this share of the list's
// pairs (EngineSettings::simd_max_intact_share; 1: at every step, the bonded sample's too).
double g_simd_max_intact_share = dem::EngineSettings{}.simd_max_intact_share;
// --effect-fast-paths 0: the extended law's general path for every effect list
// (EngineSettings::effect_fast_paths), for comparison with the fast laws.
bool g_effect_fast_paths = true;

Timing shear_sample(const dem::Sample& sample, const cl::AnyLaw& law, std::int64_t steps,
                    const std::string& label) {
  const auto& c = sample.config;
  dem::EngineSettings settings = dem::engine_settings(c);
  settings.simd_contacts = g_simd_contacts;
  settings.simd_max_intact_share = g_simd_max_intact_share;
  settings.effect_fast_paths = g_effect_fast_paths;
  dem::Engine e = dem::restore_engine(sample.state, law, settings);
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
  const double seconds = seconds_since(t0);
  std::fprintf(stderr, "  shearing (%s): %lld list builds, %lld bonds broken, %s\n", label.c_str(),
               static_cast<long long>(e.list_builds()),
               static_cast<long long>(e.bond_counts().broken_tension + e.bond_counts().broken_shear),
               fingerprint(e).c_str());
  return {seconds, steps, e.particles().size(), e.memory_bytes(), e.disc_contacts()};
}

// Times `run` on one thread pinned to each CPU this process may use, on one unpinned thread and
// on `threads` threads, `repeat` rounds of all of them in turn, and keeps each one's best (the
// machine's speed varies; a round-robin gives every configuration the same chances). A virtual
// machine's CPUs need not be equally fast (another guest may load the core behind one of them);
// the per-CPU figures show it, and the N-thread rate is also given as a fraction of the sum of
// the per-CPU rates, the most N threads could reach there.
template <class Run>
void thread_scaling(const std::string& prefix, int threads, int repeat, Run run) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  sched_getaffinity(0, sizeof allowed, &allowed);
  std::vector<int> cpus;
  for (int cpu = 0; threads > 1 && cpu < CPU_SETSIZE && cpus.size() < static_cast<std::size_t>(threads);
       ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) cpus.push_back(cpu);
  }
  std::vector<double> per_cpu(cpus.size(), 0.0);
  Timing one, many;
  for (int round = 0; round < repeat; ++round) {
    omp_set_num_threads(1);
    for (std::size_t c = 0; c < cpus.size(); ++c) {
      cpu_set_t pinned;
      CPU_ZERO(&pinned);
      CPU_SET(cpus[c], &pinned);
      sched_setaffinity(0, sizeof pinned, &pinned);
      per_cpu[c] = std::max(per_cpu[c], run("1 thread on cpu " + std::to_string(cpus[c])).rate());
    }
    sched_setaffinity(0, sizeof allowed, &allowed);  // threads created later inherit the mask
    const Timing t1 = run("1 thread");
    const double least_cpu = one.steps == 0 ? t1.cpu : std::min(one.cpu, t1.cpu);
    if (one.steps == 0 || t1.rate() > one.rate()) one = t1;
    one.cpu = least_cpu;  // the best CPU time of the rounds, which need not be the best wall time's
    if (threads > 1) {
      omp_set_num_threads(threads);
      const Timing tn = run(std::to_string(threads) + " threads");
      if (many.steps == 0 || tn.rate() > many.rate()) many = tn;
      omp_set_num_threads(1);
    }
  }
  double sum = 0.0;
  for (std::size_t c = 0; c < cpus.size(); ++c) {
    std::printf("%s_1thread_cpu%d_particle_steps_per_s %.4g\n", prefix.c_str(), cpus[c], per_cpu[c]);
    sum += per_cpu[c];
  }
  std::printf("%s_1thread_seconds %.4f\n", prefix.c_str(), one.seconds);
  if (one.cpu > 0.0) std::printf("%s_1thread_cpu_seconds %.4f\n", prefix.c_str(), one.cpu);
  std::printf("%s_1thread_particle_steps_per_s %.4g\n", prefix.c_str(), one.rate());
  if (one.contacts > 0) {
    std::printf("%s_1thread_ns_per_contact_update %.2f (whole step / disc-disc contacts)\n", prefix.c_str(),
                1e9 * one.seconds / (static_cast<double>(one.steps) * static_cast<double>(one.contacts)));
  }
  if (threads > 1) {
    std::printf("%s_%dthreads_particle_steps_per_s %.4g\n", prefix.c_str(), threads, many.rate());
    std::printf("%s_speedup_1_to_%d_threads %.3f\n", prefix.c_str(), threads, many.rate() / one.rate());
    if (cpus.size() == static_cast<std::size_t>(threads)) {
      std::printf("%s_%dthreads_fraction_of_per_cpu_sum %.3f\n", prefix.c_str(), threads, many.rate() / sum);
    }
  }
  if (repeat > 1) std::printf("%s_rounds %d (best of each)\n", prefix.c_str(), repeat);
  std::printf("%s_engine_bytes_per_disc %.1f\n", prefix.c_str(),
              static_cast<double>(one.memory) / static_cast<double>(one.discs));
}

// A field of /proc/self/status in bytes (VmRSS: resident now, VmHWM: peak resident), 0 if absent.
double status_bytes(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) return 1024.0 * std::atof(line.c_str() + field.size() + 1);
  }
  return 0.0;
}
// Resets VmHWM to the current resident size (Linux: clear_refs 5), so that the peak of what follows
// can be told from that of what came before; false where the kernel refuses.
bool reset_peak_rss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5" << std::flush;
  return static_cast<bool>(clear);
}

// `copies` copies of a bed side by side in one box, every other one mirrored (x → −x, with its
// velocities, rotations and shear histories), so that at each seam a disc that touched a side wall
// meets its own mirror image at the same height and keeps the support it had; with their contacts
// and histories, renumbered in space as a prepared sample is. Side by side, not stacked: each copy
// carries only its own discs' weight, so every disc does the same work as in the original bed
// whatever the size (stacked copies would first fall onto each other).
dem::EngineState tiled(const dem::EngineState& bed, int copies) {
  const auto& p = bed.particles;
  const auto n = static_cast<std::int32_t>(p.size());
  const double left = bed.walls.pos[dem::kLeft], right = bed.walls.pos[dem::kRight];
  // A disc pressed δ into a wall would overlap its image by 2δ: the copies lie the walls' mean
  // overlap further apart than the box's width, so seam contacts carry about the walls' forces.
  double pressed = 0.0;
  int touching = 0;
  for (std::int32_t a = 0; a < n; ++a) {
    const double into = std::max(left - (p.x[a] - p.r[a]), p.x[a] + p.r[a] - right);
    if (into > 0.0) pressed += into, ++touching;
  }
  const double pitch = right - left + pressed / std::max(touching, 1);
  dem::EngineState out;
  out.walls = bed.walls;
  out.walls.pos[dem::kRight] = right + (copies - 1) * pitch;
  out.contacts.reserve(static_cast<std::size_t>(copies) * bed.contacts.size());
  for (int copy = 0; copy < copies; ++copy) {
    const bool mirrored = copy % 2 == 1;
    const double sign = mirrored ? -1.0 : 1.0;
    for (std::int32_t a = 0; a < n; ++a) {
      const double x = mirrored ? left + right - p.x[a] : p.x[a];
      out.particles.add(x + copy * pitch, p.y[a], p.r[a], 1.0, 1.0);
      out.particles.vx.back() = sign * p.vx[a];
      out.particles.vy.back() = p.vy[a];
      out.particles.theta.back() = sign * p.theta[a];
      out.particles.omega.back() = sign * p.omega[a];
      out.particles.inv_mass.back() = p.inv_mass[a];
      out.particles.inv_inertia.back() = p.inv_inertia[a];
    }
    for (auto c : bed.contacts) {
      c.i += copy * n;
      c.j += copy * n;
      c.state.u_s *= sign;  // a mirror turns the tangent (−n_y, n_x) around
      c.f_s *= sign;
      out.contacts.push_back(c);
    }
  }
  return dem::spatially_ordered(out);
}

// Cost growth with size: the LAMMPS problem's phase C start state tiled to 5,040, 50,400 and
// 504,000 discs (1, 10 and 100 copies side by side), each run `warm` steps (the upper copies
// settle) and then `steps` timed steps on one thread, `repeat` rounds, best of each size.
// The sizes' timed steps are interleaved: each size runs its steps in `chunks` pieces, the sizes
// in turn, so that all three are timed over the same minutes. Run one after the other, the small
// bed's fraction of a second and the large bed's half minute fell in different phases of a
// virtual machine whose speed drifts by 20-40 % from minute to minute, and their ratio moved
// with that drift (one build gave 1.15-1.62 in five runs on one day). A chunk of the small
// bed after one of the large bed starts with a cold cache (an estimate: 2.6 MB reloaded at
// ~10 GB/s, 0.3 ms of a 200-step chunk's ~25 ms).
// Memory per disc: the engine's arrays, and the peak resident size while the size is built and
// warmed up above the resident size before it (VmHWM after a reset); the sizes built before it
// are resident then and not counted.
int cost_with_size(const dem::EngineState& start, const dem::EngineSettings& s, std::int64_t warm,
                   std::int64_t steps, int repeat, int only_copies, int chunks) {
  omp_set_num_threads(1);
  struct Size {
    int copies;
    Timing best;
    double peak_bytes = 0.0;
    std::int64_t builds = 0;
  };
  std::vector<Size> sizes{{1, {}}, {10, {}}, {100, {}}};
  if (only_copies > 0) sizes = {{only_copies, {}}};  // --copies: one size, e.g. for an A/B of two builds
  const bool peak_known = reset_peak_rss();
  std::printf(
      "cost with size, LAMMPS problem phase C tiled: %lld warm-up and %lld timed steps, 1 thread, the "
      "sizes interleaved in %d chunks, best of %d\n",
      static_cast<long long>(warm), static_cast<long long>(steps), chunks, repeat);
  for (int round = 0; round < repeat; ++round) {
    std::vector<dem::Engine> engines;
    std::vector<std::int64_t> builds_before;
    engines.reserve(sizes.size());
    for (auto& size : sizes) {
      malloc_trim(0);  // freed memory back to the system: what this size allocates shows in the RSS
      reset_peak_rss();
      const double before = status_bytes("VmRSS");
      engines.push_back([&] {
        const dem::EngineState state = tiled(start, size.copies);
        return dem::restore_engine(state, cl::BondLaw(cl::paper_dem(0.0)), s);
      }());
      engines.back().run(warm);
      builds_before.push_back(engines.back().list_builds());
      if (peak_known) size.peak_bytes = std::max(size.peak_bytes, status_bytes("VmHWM") - before);
    }
    std::vector<double> seconds(sizes.size(), 0.0);
    for (int c = 0; c < chunks; ++c) {
      const std::int64_t piece = steps * (c + 1) / chunks - steps * c / chunks;
      for (std::size_t z = 0; z < sizes.size(); ++z) {
        const auto t0 = std::chrono::steady_clock::now();
        engines[z].run(piece);
        seconds[z] += seconds_since(t0);
      }
    }
    for (std::size_t z = 0; z < sizes.size(); ++z) {
      auto& size = sizes[z];
      const dem::Engine& e = engines[z];
      const Timing t{seconds[z], steps, e.particles().size(), e.memory_bytes(), e.disc_contacts()};
      size.builds = e.list_builds() - builds_before[z];
      std::fprintf(stderr, "  %zu discs: %lld list builds in the timed steps, %s\n", t.discs,
                   static_cast<long long>(size.builds), fingerprint(e).c_str());
      if (size.best.steps == 0 || t.rate() > size.best.rate()) size.best = t;
    }
  }
  for (const auto& size : sizes) {
    const auto& t = size.best;
    const double discs = static_cast<double>(t.discs);
    std::printf("size_%zu_discs_particle_steps_per_s %.4g\n", t.discs, t.rate());
    std::printf("size_%zu_discs_contacts_per_disc %.3f\n", t.discs, static_cast<double>(t.contacts) / discs);
    std::printf("size_%zu_discs_list_builds_per_1000_steps %.1f\n", t.discs,
                1000.0 * static_cast<double>(size.builds) / static_cast<double>(steps));
    std::printf("size_%zu_discs_engine_bytes_per_disc %.1f\n", t.discs,
                static_cast<double>(t.memory) / discs);
    if (peak_known)
      std::printf("size_%zu_discs_peak_rss_bytes_per_disc %.1f\n", t.discs, size.peak_bytes / discs);
  }
  if (sizes.size() == 3) {
    std::printf("rate_ratio_5k_over_500k %.3f\n", sizes.front().best.rate() / sizes.back().best.rate());
    std::printf("rate_ratio_5k_over_50k %.3f\n", sizes.front().best.rate() / sizes[1].best.rate());
  }
  return 0;
}

// One CPU-bound process beside the benchmark (a busy loop in a child), for as long as it lives.
class BusyNeighbour {
 public:
  BusyNeighbour() {
    pid_ = fork();
    if (pid_ == 0) {
      volatile std::uint64_t spin = 0;
      for (;;) spin = spin + 1;
    }
  }
  BusyNeighbour(const BusyNeighbour&) = delete;
  BusyNeighbour& operator=(const BusyNeighbour&) = delete;
  ~BusyNeighbour() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  [[nodiscard]] bool running() const noexcept { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

// The team choice measured: phase C of the LAMMPS problem on one thread, on OpenMP's default team
// with the engine's tuner (the default run) and on that team without it, first on the machine as
// it is, then with one busy process beside it; `repeat` rounds of the three in turn, best of each.
int threads_under_load(const dem::EngineState& start, dem::EngineSettings s, std::int64_t steps, int repeat,
                       int team) {
  const auto round_of = [&](const char* condition) {
    Timing one, tuned, fixed;
    const auto keep_best = [](Timing& best, const Timing& t) {
      if (best.steps == 0 || t.seconds < best.seconds) best = t;
    };
    for (int round = 0; round < repeat; ++round) {
      omp_set_num_threads(1);
      s.adapt_threads = true;
      keep_best(one, lammps_phase_c(start, s, steps, std::string(condition) + ", 1 thread"));
      omp_set_num_threads(team);
      keep_best(tuned, lammps_phase_c(start, s, steps, std::string(condition) + ", default (tuned)"));
      s.adapt_threads = false;
      keep_best(fixed, lammps_phase_c(start, s, steps, std::string(condition) + ", fixed team"));
    }
    omp_set_num_threads(1);
    std::printf("%s_1thread_particle_steps_per_s %.4g\n", condition, one.rate());
    std::printf("%s_default_%dthreads_tuned_particle_steps_per_s %.4g\n", condition, team, tuned.rate());
    std::printf("%s_fixed_%dthreads_particle_steps_per_s %.4g\n", condition, team, fixed.rate());
    std::printf("%s_time_ratio_default_over_1thread %.3f\n", condition, tuned.seconds / one.seconds);
    std::printf("%s_time_ratio_fixed_%dthreads_over_1thread %.3f\n", condition, team,
                fixed.seconds / one.seconds);
    std::printf("%s_speedup_default_over_1thread %.3f\n", condition, one.seconds / tuned.seconds);
    std::printf("%s_speedup_fixed_%dthreads_over_1thread %.3f\n", condition, team,
                one.seconds / fixed.seconds);
  };
  std::printf(
      "team choice, LAMMPS problem phase C: %zu discs, %lld steps, best of %d rounds, default team %d\n",
      start.particles.size(), static_cast<long long>(steps), repeat, team);
  round_of("as_is");
  {
    const BusyNeighbour busy;
    if (!busy.running()) {
      std::fputs("dem_bench: could not start the busy process\n", stderr);
      return 1;
    }
    double load[1] = {0.0};
    round_of("one_busy_process");
    getloadavg(load, 1);
    std::printf("one_busy_process_load_average_1min %.2f\n", load[0]);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t steps_a = 30000, steps_b = 40000, steps_c = 40000;
  std::string sample_path, effect;
  double r_tb = 1000.0;  // --rtb: the bonds' tensile strength in the shearing benchmark [N]
  int max_threads = 2;
  const int default_team = omp_get_max_threads();  // OpenMP's default (OMP_NUM_THREADS or the CPUs)
  int repeat = 1;
  std::string mode, bed_path;
  std::int64_t steps_warm = 500;
  int copies = 0;   // --mode sizes: 0 runs 1, 10 and 100 copies of the bed
  int chunks = 10;  // --mode sizes: the pieces in which the sizes' timed steps alternate
  constexpr const char* kUsage =
      "usage: dem_bench [--steps-a N] [--steps-b N] [--steps-c N] [--sample FILE] [--threads N] [--repeat "
      "R] [--effect NAME|none] [--mode threads-under-load|sizes] [--steps-warm N] [--copies N] [--chunks "
      "N] [--bed FILE] [--simd 0|1] [--simd-max-intact-share X] [--rtb N] [--effect-fast-paths 0|1]\n";
  if (argc % 2 == 0) {
    std::fputs(kUsage, stderr);
    return 2;
  }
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
    else if (key == "--effect")  // the shearing benchmark with the extended law
      effect = argv[k + 1];
    else if (key == "--threads")
      max_threads = static_cast<int>(value);
    else if (key == "--repeat")
      repeat = static_cast<int>(value);
    else if (key == "--bed")
      bed_path = argv[k + 1];
    else if (key == "--mode")
      mode = argv[k + 1];
    else if (key == "--steps-warm")  // --mode sizes: untimed steps before the timed ones
      steps_warm = value;
    else if (key == "--copies")  // --mode sizes: only this many copies of the bed
      copies = static_cast<int>(value);
    else if (key == "--chunks")  // --mode sizes: pieces of the timed steps, the sizes in turn
      chunks = static_cast<int>(value);
    else if (key == "--simd" && (value == 0 || value == 1))
      g_simd_contacts = value == 1;
    else if (key == "--simd-max-intact-share" && std::atof(argv[k + 1]) >= 0.0)
      g_simd_max_intact_share = std::atof(argv[k + 1]);
    else if (key == "--rtb" && std::atof(argv[k + 1]) >= 0.0)
      r_tb = std::atof(argv[k + 1]);
    else if (key == "--effect-fast-paths" && (value == 0 || value == 1))
      g_effect_fast_paths = value == 1;
    else {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  if (max_threads < 1 || repeat < 1 || steps_c < 1 || steps_a < 0 || steps_b < 0 || steps_warm < 0 ||
      copies < 0 || chunks < 1 || !(mode.empty() || mode == "threads-under-load" || mode == "sizes")) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  print_machine();
  if (!sample_path.empty()) {
    const auto sample = dem::read_sample(sample_path);
    const auto law = shear_law(sample.config, effect, r_tb);
    std::printf("bondlab biaxial shearing, bonded (R_tb %g N), %s: %zu discs, %lld steps\n", r_tb,
                effect.empty() ? "base law" : ("extended law, effect " + effect).c_str(),
                sample.state.particles.size(), static_cast<long long>(steps_c));
    thread_scaling("bondlab_shear", max_threads, repeat,
                   [&](const std::string& label) { return shear_sample(sample, law, steps_c, label); });
    return 0;
  }
  omp_set_num_threads(1);
  // --bed FILE keeps the phase C start state (phases A and B, the longer part of a run) in a sample
  // file, made if missing: profiling runs (callgrind) then simulate phase C only.
  auto [start, settings] = lammps_bed(bed_path.empty() || !std::filesystem::exists(bed_path) ? steps_a : 0,
                                      bed_path.empty() || !std::filesystem::exists(bed_path) ? steps_b : 0);
  if (!bed_path.empty()) {
    if (std::filesystem::exists(bed_path)) {
      start = dem::read_sample(bed_path).state;
    } else {
      dem::Config grading;  // what reading the file checks the discs against
      grading.d_min = 0.006;
      grading.d_max = 0.009;
      dem::write_sample(bed_path, dem::Sample{grading, start, {}});
    }
  }
  settings.simd_contacts = g_simd_contacts;
  if (mode == "threads-under-load") return threads_under_load(start, settings, steps_c, repeat, default_team);
  if (mode == "sizes") return cost_with_size(start, settings, steps_warm, steps_c, repeat, copies, chunks);
  std::printf("bondlab lammps_biax2d problem: %zu discs, phase C %lld steps\n", start.particles.size(),
              static_cast<long long>(steps_c));
  thread_scaling("bondlab", max_threads, repeat,
                 [&](const std::string& label) { return lammps_phase_c(start, settings, steps_c, label); });
  const double discs = static_cast<double>(start.particles.size());
  std::printf("bondlab_peak_rss_bytes_per_disc %.1f\n", static_cast<double>(peak_rss_kb()) * 1024.0 / discs);
  return 0;
}
