#include "bondlab/specimen/fit.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <random>
#include <stdexcept>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "misfit_json.hpp"

namespace bondlab::specimen {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// The recorded evaluations as the replayed CMA-ES sees them: a fitness per unit-box point; a point
// not recorded is asked for (in order) and gets the placeholder.
struct Book {
  std::map<std::vector<double>, double> known;
  std::vector<std::vector<double>> asked;
  std::vector<std::size_t> asked_at_call;  // the fitness call that asked for it (0-based)
  std::size_t calls = 0;
  double placeholder = 0.0;
};

struct ReplayProblem {
  std::shared_ptr<Book> book;
  std::size_t dimension = 1;
  [[nodiscard]] pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::size_t call = book->calls++;
    if (const auto it = book->known.find(x); it != book->known.end()) return {it->second};
    if (std::find(book->asked.begin(), book->asked.end(), x) == book->asked.end()) {
      book->asked.push_back(x);
      book->asked_at_call.push_back(call);
    }
    return {book->placeholder};
  }
  [[nodiscard]] std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(dimension, 0.0), pagmo::vector_double(dimension, 1.0)};
  }
};

std::string generation_name(int g) { return fmt::format("{:03d}", g); }

double number_or_nan(const json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

json misfit_json(const Misfit& m) {
  return {{"objective", m.objective}, {"terms", m.terms}, {"segments", segments_json(m)}};
}

// A segment's name in the fit's own files; another is a file bondlab did not write.
campaign::TriaxialSegment segment_from(const json& j) {
  const auto name = j.get<std::string>();
  const auto segment = campaign::parse_triaxial_segment(name);
  if (!segment) throw std::runtime_error("unknown segment '" + name + "' in the fit's history");
  return *segment;
}

Misfit misfit_from(const json& j) {
  Misfit m;
  m.objective = number_or_nan(j.at("objective"));
  m.terms = j.at("terms").get<std::size_t>();
  for (const auto& s : j.at("segments"))
    m.segments.push_back({s.at("sigma3_Pa").get<double>(), segment_from(s.at("segment")),
                          s.at("points").get<std::size_t>(), number_or_nan(s.at("rmse_q_Pa")),
                          number_or_nan(s.at("rmse_volumetric_strain")), number_or_nan(s.at("z2_q")),
                          number_or_nan(s.at("z2_volumetric_strain"))});
  return m;
}

json noise_json(const NoiseModel& noise) {
  json terms = json::array();
  for (const auto& t : noise.terms)
    terms.push_back({{"sigma3_Pa", t.sigma3},
                     {"segment", campaign::to_string(t.segment)},
                     {"replicate_q_Pa", t.replicate_q},
                     {"replicate_volumetric_strain", t.replicate_volumetric},
                     {"measurement_q_Pa", t.measurement_q},
                     {"measurement_volumetric_strain", t.measurement_volumetric},
                     {"floor_q_Pa", t.floor_q},
                     {"floor_volumetric_strain", t.floor_volumetric},
                     {"total_q_Pa", t.total_q},
                     {"total_volumetric_strain", t.total_volumetric}});
  return {{"replicates", noise.replicates}, {"terms", terms}};
}

NoiseModel noise_from(const json& j) {
  NoiseModel noise;
  noise.replicates = j.at("replicates").get<std::size_t>();
  for (const auto& t : j.at("terms"))
    noise.terms.push_back(
        {t.at("sigma3_Pa").get<double>(), segment_from(t.at("segment")), t.at("replicate_q_Pa").get<double>(),
         t.at("replicate_volumetric_strain").get<double>(), t.at("measurement_q_Pa").get<double>(),
         t.at("measurement_volumetric_strain").get<double>(), t.at("floor_q_Pa").get<double>(),
         t.at("floor_volumetric_strain").get<double>(), t.at("total_q_Pa").get<double>(),
         t.at("total_volumetric_strain").get<double>()});
  return noise;
}

void write_json(const fs::path& file, const json& j) {
  write_file_atomically(file, [&](std::ostream& o) { o << j.dump(1) << "\n"; });
}

json read_json(const fs::path& file) {
  std::ifstream in(file);
  try {
    return json::parse(in);
  } catch (const json::exception& error) {
    throw InputError({file.string(), 0, 0}, std::string("unreadable record: ") + error.what() +
                                                "; remove the file to evaluate the generation again");
  }
}

}  // namespace

int default_population(std::size_t free_parameters) {
  const double d = static_cast<double>(std::max<std::size_t>(free_parameters, 1));
  return std::max(5, 4 + static_cast<int>(std::floor(3.0 * std::log(d))));
}

// Generation 0: the start point, then uniform points from the seed (53-bit fractions of a 64-bit
// Mersenne twister: the same on every platform), in the box or within the spread of the start.
std::vector<std::vector<double>> generation_zero(std::size_t dimension, int population,
                                                 const FitOptions& options) {
  std::vector<std::vector<double>> out = options.initial;
  if (out.empty()) out.emplace_back(dimension, 0.5);
  const auto start = out.front();
  for (const auto& u : out)
    if (u.size() != dimension) throw std::logic_error("generation_zero: a point of the wrong dimension");
  if (!options.spread.empty() && options.spread.size() != dimension)
    throw std::logic_error("generation_zero: the spread has the wrong dimension");
  std::mt19937_64 engine(options.seed);
  while (out.size() < static_cast<std::size_t>(population)) {
    std::vector<double> u(dimension);
    for (std::size_t k = 0; k < dimension; ++k) {
      const double fraction = static_cast<double>(engine() >> 11) * 0x1.0p-53;
      const double w = options.spread.empty() ? 1.0 : options.spread[k];
      const double low = std::max(0.0, start[k] - w), high = std::min(1.0, start[k] + w);
      u[k] = low + fraction * (high - low);
    }
    out.push_back(std::move(u));
  }
  return out;
}

std::vector<double> to_si(const SpecimenSetup& setup, const std::vector<double>& unit) {
  std::vector<double> x;
  for (std::size_t k = 0; k < setup.free.size(); ++k) {
    const auto& p = setup.free[k];
    x.push_back(p.settable(p.low + std::clamp(unit.at(k), 0.0, 1.0) * (p.high - p.low)));
  }
  return x;
}

std::vector<std::vector<double>> asked_candidates(
    std::size_t dimension, int population, unsigned seed, double sigma0,
    const std::vector<std::vector<double>>& generation0,
    const std::vector<std::pair<std::vector<double>, double>>& record, int generation, double placeholder) {
  auto book = std::make_shared<Book>();
  for (const auto& [x, f] : record) book->known[x] = f;
  book->placeholder = placeholder;
  pagmo::problem problem{ReplayProblem{book, dimension}};
  pagmo::population pop{problem, 0u, seed};
  for (const auto& u : generation0) pop.push_back(u);
  const std::size_t before = book->calls;
  // ftol = xtol = 0: the generation count alone ends the search (no early stop on a flat record);
  // force_bounds: every candidate is a point of the box, run as it is.
  const pagmo::cmaes cmaes(static_cast<unsigned>(generation), -1, -1, -1, -1, sigma0, 0.0, 0.0, false, true,
                           seed);
  (void)cmaes.evolve(pop);
  const std::size_t first_call_of_generation =
      before + static_cast<std::size_t>(population) * (generation - 1);
  for (const auto call : book->asked_at_call)
    if (call < first_call_of_generation)
      throw std::logic_error("the record of the earlier generations is incomplete");
  return book->asked;
}

namespace {

struct Search {
  const SpecimenSetup& setup;
  const FitOptions& options;
  fs::path dir;
  std::ostream& report;
  int population = 0;
  FitResult result;
  bool have_noise = false;
};

void print_generation(Search& s, int g, std::size_t first) {
  std::size_t failed = 0, best = first;
  for (std::size_t k = first; k < s.result.evaluations.size(); ++k) {
    const auto& e = s.result.evaluations[k];
    if (!e.ok) ++failed;
    if (e.fitness < s.result.evaluations[best].fitness) best = k;
  }
  const auto& b = s.result.evaluations[best];
  fmt::print(s.report, "generation {:3d}: {} candidates, {} failed; best objective {:.4g} (", g,
             s.result.evaluations.size() - first, failed, b.fitness);
  for (std::size_t k = 0; k < b.x.size(); ++k)
    fmt::print(s.report, "{}{} {:.6g}{}{}", k ? ", " : "", s.setup.free[k].key, b.x[k],
               s.setup.free[k].unit.empty() ? "" : " ", s.setup.free[k].unit);
  s.report << ")\n";
  for (std::size_t k = first; k < s.result.evaluations.size(); ++k) {
    const auto& e = s.result.evaluations[k];
    if (e.ok) continue;
    s.report << "  failed candidate " << e.candidate << " (";
    for (std::size_t p = 0; p < e.x.size(); ++p)
      s.report << (p ? ", " : "") << s.setup.free[p].key << " " << e.x[p];
    s.report << "): " << e.reason << "\n";
  }
}

// A finished generation read back, if its record is there and holds these candidates.
bool read_generation(Search& s, int g, const std::vector<std::vector<double>>& units) {
  const auto gen_dir = s.dir / "generations" / generation_name(g);
  if (!fs::exists(gen_dir / "evaluations.json")) return false;
  const auto record = read_json(gen_dir / "evaluations.json");
  const auto& list = record.at("candidates");
  bool same = list.size() == units.size();
  for (std::size_t c = 0; same && c < units.size(); ++c)
    same = list[c].at("unit").get<std::vector<double>>() == units[c];
  if (!same)
    throw InputError(
        {(gen_dir / "evaluations.json").string(), 0, 0},
        "this generation was made with other candidates than the calibration asks for now (another "
        "seed, population, box or campaign file?); use another --out directory");
  if (g == 0) s.result.noise = noise_from(read_json(gen_dir / "noise.json"));
  for (std::size_t c = 0; c < units.size(); ++c) {
    const auto& j = list[c];
    Evaluation e{g,
                 c,
                 units[c],
                 j.at("x").get<std::vector<double>>(),
                 j.at("ok").get<bool>(),
                 j.at("reason").get<std::string>(),
                 j.at("fitness").get<double>(),
                 {}};
    if (e.ok) e.misfit = misfit_from(j.at("misfit"));
    s.result.evaluations.push_back(std::move(e));
  }
  return true;
}

void evaluate_generation(Search& s, int g, const std::vector<std::vector<double>>& units) {
  const std::size_t first = s.result.evaluations.size();
  if (read_generation(s, g, units)) {
    s.report << "(read back) ";
    print_generation(s, g, first);
    return;
  }
  const auto gen_dir = s.dir / "generations" / generation_name(g);
  std::vector<std::vector<double>> xs;
  for (const auto& u : units) xs.push_back(to_si(s.setup, u));
  auto settings = s.options.runs;
  if (s.options.kill_generation && *s.options.kill_generation != g) settings.kill_at_step = -1;
  fs::create_directories(gen_dir);
  std::ofstream log(gen_dir / "campaign.log", std::ios::app);  // the campaign's own report
  const auto samples_root = s.options.samples_root.empty() ? s.dir : s.options.samples_root;
  std::map<std::size_t, KnownRuns> known;
  if (g == 0 && s.options.start_runs) known.emplace(0, *s.options.start_runs);
  const auto runs = run_candidates(s.setup, xs, gen_dir, samples_root, settings, log, known);
  if (g == 0 && s.options.noise) {
    s.result.noise = *s.options.noise;
    write_json(gen_dir / "noise.json", noise_json(s.result.noise));
  } else if (g == 0) {
    const auto& start = runs.candidates.at(0);
    if (!start.ok)
      throw std::runtime_error("the start point (the box centre) failed, so there is no noise model: " +
                               start.reason + "; choose a box whose centre runs");
    s.result.noise = estimate_noise(s.setup.curves, start.curves, s.setup.residual_window);
    write_json(gen_dir / "noise.json", noise_json(s.result.noise));
  }
  json list = json::array();
  for (std::size_t c = 0; c < units.size(); ++c) {
    const auto& run = runs.candidates[c];
    Evaluation e{g, c, units[c], xs[c], run.ok, run.reason, kFailedFitness, {}};
    if (run.ok) {
      e.misfit = misfit(s.setup.curves, run.curves, s.result.noise, s.setup.residual_window);
      e.fitness = e.misfit.objective;
    }
    list.push_back({{"candidate", c},
                    {"unit", e.unit},
                    {"x", e.x},
                    {"ok", e.ok},
                    {"reason", e.reason},
                    {"fitness", e.fitness},
                    {"misfit", e.ok ? misfit_json(e.misfit) : json(nullptr)}});
    s.result.evaluations.push_back(std::move(e));
  }
  write_json(gen_dir / "evaluations.json", {{"generation", g}, {"candidates", list}});
  print_generation(s, g, first);
}

}  // namespace

FitResult run_fit(const SpecimenSetup& setup, const FitOptions& options, const fs::path& dir,
                  std::ostream& report) {
  Search s{setup, options, dir, report, 0, {}, false};
  s.population = options.population.value_or(default_population(setup.free.size()));
  if (s.population < 5) throw InputError("--population: CMA-ES needs 5 candidates or more per generation");
  s.result.population = s.population;
  const auto zero = generation_zero(setup.free.size(), s.population, options);
  evaluate_generation(s, 0, zero);
  for (int g = 1; g <= options.generations; ++g) {
    std::vector<std::pair<std::vector<double>, double>> record;
    for (const auto& e : s.result.evaluations) record.emplace_back(e.unit, e.fitness);
    const auto units =
        asked_candidates(setup.free.size(), s.population, options.seed, options.sigma0, zero, record, g, 0.0);
    if (units.empty()) {
      report << "generation " << g << ": every candidate was evaluated before; the search has converged\n";
      break;
    }
    evaluate_generation(s, g, units);
  }
  for (std::size_t k = 0; k < s.result.evaluations.size(); ++k)
    if (s.result.evaluations[k].fitness < s.result.evaluations[s.result.best].fitness) s.result.best = k;
  if (!s.result.evaluations[s.result.best].ok) throw std::runtime_error("every candidate failed");
  return s.result;
}

}  // namespace bondlab::specimen
