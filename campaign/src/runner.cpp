#include "bondlab/campaign/runner.hpp"

#include <fmt/format.h>
#include <fmt/printf.h>
#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/file_link.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/interrupt.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/dem/biaxial_output.hpp"
#include "bondlab/dem/preparation.hpp"
#include "bondlab/dem/setup.hpp"

namespace bondlab::campaign {

namespace cl = bondlab::contactlaw;

std::filesystem::path run_directory(const std::filesystem::path& out, const RunSpec& run) {
  return out / "runs" / run.name;
}

std::filesystem::path sample_path(const Plan& plan, const std::filesystem::path& out,
                                  std::size_t seed_index) {
  if (!plan.prepares_samples()) return plan.sample_file;
  return out / "samples" / ("seed-" + std::to_string(plan.seeds.at(seed_index)) + ".h5");
}

namespace {

dem::Config preparation_config(const Plan& plan, const std::vector<std::string>& cli_set,
                               std::uint64_t seed) {
  // --set reaches the preparation too, except the [biaxial] keys, which only the tests read (a
  // changed test setting must not make the campaign's sample look like another one).
  std::vector<std::string> all = plan.sample_set;
  for (const auto& assignment : cli_set)
    if (assignment.rfind("biaxial.", 0) != 0) all.push_back(assignment);
  all.push_back("sample.seed=" + std::to_string(seed));
  return dem::load_config(plan.sample_config, all);
}

// Calls work(k) once for every k in [0, count) on up to `jobs` threads of this process, each thread
// taking the next k when it is free; no further k starts once stop() says so.
void share_out(std::size_t count, int jobs, const std::function<void(std::size_t)>& work,
               const std::function<bool()>& stop) {
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t k = next++; k < count && !stop(); k = next++) work(k);
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(count)));
  if (threads == 1) {
    worker();
    return;
  }
  std::vector<std::jthread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
}

std::string format_seconds(double seconds) {
  if (seconds < 90.0) return fmt::format("{:.0f} s", seconds);
  if (seconds < 5400.0) return fmt::format("{:.1f} min", seconds / 60.0);
  return fmt::format("{:.1f} h", seconds / 3600.0);
}

}  // namespace

void prepare_samples(const Plan& plan, const std::filesystem::path& out,
                     const std::vector<std::string>& cli_set, const std::vector<std::size_t>& seed_indices,
                     int jobs, int threads_per_sample) {
  if (!plan.prepares_samples()) return;
  std::filesystem::create_directories(out / "samples");
  std::vector<std::pair<std::size_t, dem::Config>> todo;
  for (const std::size_t k : seed_indices) {
    const auto path = sample_path(plan, out, k);
    auto config = preparation_config(plan, cli_set, plan.seeds[k]);
    if (std::filesystem::exists(path)) {
      if (dem::to_toml(dem::read_sample(path).config) != dem::to_toml(config)) {
        throw InputError({path.string(), 0, 0},
                         "this sample was prepared with another configuration than the campaign's; "
                         "use another --out directory or remove the sample");
      }
      continue;
    }
    todo.emplace_back(k, std::move(config));
  }
  // Replicate samples are independent: up to `jobs` at once, each on its own threads, as the runs
  // (a sample is the same bit for bit on any thread count). The first failure stops the others
  // before their next sample and is rethrown; a sample is written whole or not at all.
  std::atomic<bool> failed{false};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto prepare = [&](std::size_t t) {
    const auto& [k, config] = todo[t];
    try {
      if (threads_per_sample > 0) omp_set_num_threads(threads_per_sample);  // this thread only
      const auto path = sample_path(plan, out, k);
      std::fprintf(stderr, "campaign: preparing sample seed %llu (%d discs)\n",
                   static_cast<unsigned long long>(plan.seeds[k]), config.n_discs);
      const auto sample = dem::prepare_sample(config);
      dem::write_sample(path, sample);
      std::fprintf(stderr, "campaign: wrote %s (void ratio %.4f, %.1f s)\n", path.string().c_str(),
                   sample.report.void_ratio, sample.report.wall_seconds);
    } catch (...) {
      const std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  };
  share_out(todo.size(), jobs, prepare, [&] { return failed.load(); });
  if (failure) std::rethrow_exception(failure);
}

ResolvedRun resolve_run(const Plan& plan, const RunSpec& run, const dem::Sample& sample,
                        const std::string& sample_name) {
  ResolvedRun r;
  // As `bondlab biaxial`: today's protocol defaults over the sample's configuration, then the run's.
  r.config = dem::load_config(dem::test_config(sample.config), plan.run_config, run.overrides);
  r.sample_name = sample_name;
  const double R_tb = run.R_tb.value_or(0.0);
  auto p = dem::dem_parameters(r.config, R_tb);
  std::string text;
  if (run.law_sample) {
    // A calibrated (bootstrap) rod law: its envelope shape with the DEM's stiffnesses, μ and R_tb,
    // as `biaxial --envelope-from` (paper Eq. 1 -> Eq. 2).
    const auto& sample_law = plan.law_samples.at(*run.law_sample);
    if (!(sample_law.parameters.R_tb > 0.0))
      throw InputError({plan.law_samples_file.string(), 0, 0},
                       "law sample " + std::to_string(*run.law_sample) + " has R_tb = 0: no envelope shape");
    const double ratio = sample_law.parameters.R_s0 / sample_law.parameters.R_tb;
    p = dem::with_envelope_shape(p, sample_law.parameters);
    text = fmt::format(
        "law sample {} of {} (R_s0/R_tb = {:.6g}, m = {:.6g}, n = {:.6g}) with the DEM's stiffnesses "
        "(k_n {:g} N/m, k_s {:g} N/m), mu {:g} and R_tb = {:g} N",
        *run.law_sample, plan.law_samples_file.string(), ratio, p.m, p.n, p.k_c, p.k_s, p.mu, p.R_tb);
    r.law = cl::LawFile{"dem-law-sample", text, p, {}, {{"law_samples", plan.law_samples_file.string()}}};
  } else {
    cl::validate(p);
    text = fmt::format(
        "paper-dem: Table 1 stiffnesses (k_n {:g} N/m, k_s {:g} N/m), mu {:g}, Eq. 2 envelope, R_tb = {:g} N",
        p.k_c, p.k_s, p.mu, p.R_tb);
    r.law = cl::LawFile{"paper-dem", text, p, {}, {}};
  }
  r.law_origin = text;
  if (!run.effects.empty()) {
    // The runs' effects ([run].effects and the effect axes): checked now, named in the origin.
    r.law.effects = run.effects;
    (void)cl::make_law(r.law, plan.source.string());
    std::string names;
    for (const auto& [name, values] : run.effects) {
      names += (names.empty() ? "" : "; ") + name;
      for (const auto& [key, value] : values) names += " " + key + " = " + fmt::sprintf("%g", value);
    }
    r.law_origin += ", with effects: " + names;
  }
  r.signature = r.sample_name + "\n" + dem::to_toml(r.config) + "\n" + cl::format_law(r.law);
  return r;
}

MarkerInfo read_marker(const std::filesystem::path& run_dir) {
  MarkerInfo info;
  std::ifstream in(run_dir / kMarkerName);
  if (!in) return info;
  try {
    const auto j = nlohmann::json::parse(in);
    const std::string status = j.at("status");
    info.state = status == "done" ? RunState::done : RunState::failed;
    info.signature = j.value("signature", "");
    info.reason = j.value("reason", "");
    info.wall_time_s = j.value("wall_time_s", 0.0);
    info.resumed = j.value("resumed", false);
  } catch (const std::exception& error) {
    info.state = RunState::failed;
    info.reason = std::string("unreadable marker: ") + error.what();
  }
  return info;
}

void adopt_run(const Plan& plan, const RunSpec& run, const std::filesystem::path& out,
               const std::filesystem::path& source, const std::string& why) {
  namespace fs = std::filesystem;
  const auto dir = run_directory(out, run);
  if (read_marker(dir).state == RunState::done) return;
  const auto from = read_marker(source);
  if (from.state != RunState::done)
    throw std::runtime_error("cannot take " + source.string() + " as run " + run.name +
                             ": it is not a finished run");
  fs::create_directories(dir);
  std::error_code ignored;
  fs::remove(dir / kMarkerName, ignored);  // a failed earlier attempt
  for (const auto& entry : fs::directory_iterator(source)) {
    const auto name = entry.path().filename().string();
    // Neither the source's marker nor a lock file of a process writing it.
    if (!entry.is_regular_file() || name == kMarkerName || name.starts_with(".")) continue;
    const auto to = dir / name;
    fs::remove(to, ignored);  // a file of a failed earlier attempt
    link_or_copy_file(entry.path(), to);
  }
  const auto path = sample_path(plan, out, run.seed_index);
  const auto resolved = resolve_run(plan, run, dem::read_sample(path), path.filename().string());
  const nlohmann::json marker{{"status", "done"},
                              {"name", run.name},
                              {"index", run.index},
                              {"reason", ""},
                              {"signature", resolved.signature},
                              {"wall_time_s", 0.0},
                              {"resumed", false},
                              {"reused_from", fs::absolute(source).lexically_normal().string()},
                              {"reused_because", why}};
  write_file_atomically(dir / kMarkerName, [&](std::ostream& o) { o << marker.dump(2) << "\n"; });
}

Progress::Progress(std::size_t to_run, std::size_t skipped, bool enabled, ProgressObserver observer)
    : to_run_(to_run),
      skipped_(skipped),
      enabled_(enabled),
      tty_(::isatty(STDERR_FILENO) != 0),
      observer_(std::move(observer)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

// Under the mutex: the observer sees the events one at a time, in the order of the tally.
void Progress::notify_locked(ProgressEvent event) {
  if (!observer_) return;
  event.done = done_;
  event.failed = failed_;
  event.stopped = stopped_;
  event.running = running_.size();
  event.to_run = to_run_;
  event.finished_before = skipped_;
  observer_(event);
}

void Progress::started(std::size_t index, const std::string& name) {
  const std::lock_guard lock(mutex_);
  running_[index] = 0.0;
  print_locked("started " + name);
  ProgressEvent event;
  event.event = "started";
  event.run = name;
  event.index = index;
  notify_locked(std::move(event));
}

void Progress::fraction(std::size_t index, double fraction) {
  const std::lock_guard lock(mutex_);
  running_[index] = std::clamp(fraction, 0.0, 1.0);
  const auto now = std::chrono::steady_clock::now();
  if (tty_ && now - last_ > std::chrono::seconds(1)) print_locked("");
}

void Progress::step(std::size_t index, const std::string& name, const dem::BiaxialProgress& state) {
  if (!state.consolidating && state.target_strain > 0.0)
    fraction(index, state.axial_strain / state.target_strain);
  const std::lock_guard lock(mutex_);
  ProgressEvent event;
  event.event = "step";
  event.run = name;
  event.index = index;
  event.consolidating = state.consolidating;
  event.axial_strain = state.axial_strain;
  event.target_strain = state.target_strain;
  event.q = state.q;
  event.steps = state.steps;
  notify_locked(std::move(event));
}

void Progress::finished(std::size_t index, const std::string& name, bool ok, const std::string& reason,
                        double seconds) {
  const std::lock_guard lock(mutex_);
  running_.erase(index);
  (ok ? done_ : failed_) += 1;
  print_locked(ok ? "finished " + name + " (" + format_seconds(seconds) + ")"
                  : "FAILED " + name + ": " + reason);
  ProgressEvent event;
  event.event = ok ? "finished" : "failed";
  event.run = name;
  event.index = index;
  event.reason = ok ? std::string() : reason;
  event.seconds = seconds;
  notify_locked(std::move(event));
}

void Progress::stopped(std::size_t index, const std::string& name, const std::string& where) {
  const std::lock_guard lock(mutex_);
  running_.erase(index);
  ++stopped_;
  print_locked("interrupted " + name + " " + where);
  ProgressEvent event;
  event.event = "interrupted";
  event.run = name;
  event.index = index;
  event.reason = where;
  notify_locked(std::move(event));
}

void Progress::print_locked(const std::string& event) {
  if (!enabled_) return;
  last_ = std::chrono::steady_clock::now();
  double running_fraction = 0.0;
  for (const auto& [index, f] : running_) running_fraction += f;
  const std::size_t finished = done_ + failed_ + stopped_;
  const double fraction =
      to_run_ > 0 ? (static_cast<double>(finished) + running_fraction) / static_cast<double>(to_run_) : 1.0;
  const double elapsed = std::chrono::duration<double>(last_ - start_).count();
  const std::string eta = fraction > 1e-3 && fraction < 1.0
                              ? "ETA " + format_seconds(elapsed * (1.0 - fraction) / fraction)
                              : (fraction >= 1.0 ? "all runs finished" : "ETA -");
  const std::size_t left = to_run_ - finished - running_.size();
  const std::string line = fmt::format(
      "{} done, {} failed, {} running, {} left{}; {}, {} elapsed", done_, failed_, running_.size(), left,
      skipped_ > 0 ? " (" + std::to_string(skipped_) + " finished before)" : std::string(), eta,
      format_seconds(elapsed));
  if (tty_) {  // one status line, rewritten in place; events scroll above it
    std::fputs("\r\033[K", stderr);
    if (!event.empty()) std::fprintf(stderr, "campaign: %s\n", event.c_str());
    std::fprintf(stderr, "campaign: %s", line.c_str());
    if (finished == to_run_) std::fputc('\n', stderr);
  } else if (!event.empty()) {
    std::fprintf(stderr, "campaign: %s -- %s\n", event.c_str(), line.c_str());
  }
  std::fflush(stderr);
}

RunOutcome run_one(const Plan& plan, const RunSpec& spec, const RunnerOptions& options, Progress& progress) {
  const auto started = std::chrono::steady_clock::now();
  const auto dir = run_directory(options.out, spec);
  RunOutcome outcome;
  std::string signature;
  bool resumed = false;
  progress.started(spec.index, spec.name);
  std::optional<OutputLock> lock;
  try {
    if (options.lock_runs) lock.emplace(dir, "run " + spec.name);
  } catch (const std::exception& error) {
    // Another process writes this run: its directory (marker included) is left to it.
    outcome.reason = error.what();
    progress.finished(spec.index, spec.name, false, outcome.reason, 0.0);
    return outcome;
  }
  try {
    std::filesystem::create_directories(dir);
    std::error_code ignored;
    std::filesystem::remove(dir / kMarkerName, ignored);  // a failed earlier attempt
    const auto path = sample_path(plan, options.out, spec.seed_index);
    const auto sample = dem::read_sample(path);
    const auto resolved = resolve_run(plan, spec, sample, path.filename().string());
    signature = resolved.signature;
    dem::BiaxialRun run;
    run.config = resolved.config;
    run.law = resolved.law;
    run.law_origin = resolved.law_origin;
    run.sample_name = resolved.sample_name;
    run.checkpoint = dir / "checkpoint.h5";
    run.resume = std::filesystem::exists(run.checkpoint);
    resumed = run.resume;
    if (!options.kill_run || *options.kill_run == spec.index) {
      run.kill_at_step = options.kill_at_step;
      run.kill_signal = options.kill_signal;
    }
    run.progress = [&](const dem::BiaxialProgress& p) { progress.step(spec.index, spec.name, p); };
    // Threads of this run: the configuration's dem.threads when set, else the campaign's choice.
    // (Set on this thread only; the configuration, and so the checkpoint's signature, is unchanged.)
    if (run.config.threads == 0 && options.threads_per_run > 0) omp_set_num_threads(options.threads_per_run);
    const auto result = dem::run_biaxial(sample, run);
    (void)write_biaxial_outputs(dir, result, run.config, run.sample_name, run.law_origin, run.law,
                                sample.state.particles.size(), options.plots, run.checkpoint);
    outcome.ok = true;
  } catch (const Interrupted& stop) {
    // Its checkpoint is written; no marker, so that the next call resumes it.
    outcome.interrupted = true;
    outcome.reason = stop.where();
    outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    progress.stopped(spec.index, spec.name, outcome.reason);
    return outcome;
  } catch (const std::exception& error) {
    outcome.ok = false;
    outcome.reason = error.what();
  } catch (...) {  // e.g. an HDF5 exception, which is not a std::exception: still one failed run
    outcome.ok = false;
    outcome.reason = "an error that is not a standard exception (HDF5 or another library)";
  }
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  try {
    const nlohmann::json marker{{"status", outcome.ok ? "done" : "failed"},
                                {"name", spec.name},
                                {"index", spec.index},
                                {"reason", outcome.reason},
                                {"signature", signature},
                                {"wall_time_s", outcome.seconds},
                                {"resumed", resumed}};
    write_file_atomically(dir / kMarkerName, [&](std::ostream& out) { out << marker.dump(2) << "\n"; });
  } catch (const std::exception& error) {
    if (outcome.ok) {
      outcome.ok = false;
      outcome.reason = std::string("cannot write the completion marker: ") + error.what();
    }
  }
  progress.finished(spec.index, spec.name, outcome.ok, outcome.reason, outcome.seconds);
  return outcome;
}

void run_local(const std::vector<std::size_t>& indices, int jobs,
               const std::function<RunOutcome(std::size_t)>& run) {
  share_out(
      indices.size(), jobs, [&](std::size_t k) { (void)run(indices[k]); }, interrupt_requested);
}

}  // namespace bondlab::campaign
