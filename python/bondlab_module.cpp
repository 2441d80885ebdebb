// The `bondlab` Python module (docs/python.md): laws, rod tests, calibration and diagnosis of rod
// data, the DEM (prepare, biaxial, campaign) and readers of its HDF5 files, with numpy arrays for
// curves and series. Long calls release the GIL and take a progress callable, called with the GIL
// held; one that raises stops the run as a signal would (checkpoints kept, resumable) and its
// exception is raised by the call. bondlab's input errors become ValueError (with file:line:column),
// failed runs RuntimeError.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <csignal>
#include <sstream>
#include <stdexcept>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/dataset.hpp"
#include "bondlab/campaign/campaign.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/interrupt.hpp"
#include "bondlab/common/output_lock.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/contactlaw/rod_test.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/biaxial_output.hpp"
#include "bondlab/dem/campaign_file.hpp"
#include "bondlab/dem/config.hpp"
#include "bondlab/dem/law_choice.hpp"
#include "bondlab/dem/preparation.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/validate.hpp"
#include "bondlab/diagnosis/diagnose.hpp"
#include "bondlab/diagnosis/diagnosis_html.hpp"

namespace py = pybind11;
namespace cl = bondlab::contactlaw;
namespace cal = bondlab::calibration;
namespace dg = bondlab::diagnosis;
namespace dem = bondlab::dem;
namespace cp = bondlab::campaign;

namespace {

py::array_t<double> array(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

// ---- progress callables

// A Python callable told of a long call's progress with one dict per event. It is called with the
// GIL held, from the thread that reports (a campaign's run threads too, one call at a time). The
// first exception it raises (KeyboardInterrupt from Ctrl-C included: the signals Python received
// are checked at each call) is kept, the callable is not called again, and a stop is requested as
// a signal would (common/interrupt.hpp): the loops stop at their next step boundary, writing their
// checkpoints. finish() then raises that exception, with a note saying where the run stopped.
class PythonProgress {
 public:
  PythonProgress(const py::object& callable, const char* function) {
    if (callable.is_none()) return;
    if (!PyCallable_Check(callable.ptr()))
      throw py::type_error(std::string(function) + "(): progress must be a callable (or None), not " +
                           py::cast<std::string>(py::str(py::type::of(callable).attr("__name__"))));
    callable_ = callable;
  }
  PythonProgress(const PythonProgress&) = delete;
  PythonProgress& operator=(const PythonProgress&) = delete;
  ~PythonProgress() {
    py::gil_scoped_acquire acquire;
    error_.reset();
    callable_ = py::object();
  }

  [[nodiscard]] bool active() const noexcept { return static_cast<bool>(callable_); }

  // Calls the callable with make() (which builds the dict, under the GIL); never throws.
  template <class Make>
  void operator()(const Make& make) noexcept {
    py::gil_scoped_acquire acquire;
    if (error_) return;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      callable_(make());
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
      bondlab::request_interrupt(SIGINT);
    } catch (const std::exception& e) {  // a cast that failed building the dict
      PyErr_SetString(PyExc_RuntimeError, e.what());
      error_.emplace();
      bondlab::request_interrupt(SIGINT);
    }
  }

  // After the call (the GIL held): raises the callable's exception, if it raised one, with `where`
  // (the Interrupted's account of what was kept) as a note; the stop it requested is cleared.
  void finish(const std::string& where) {
    if (!error_) return;
    bondlab::clear_interrupt();
    auto error = std::move(*error_);
    error_.reset();
    const auto value = error.value();
    if (!where.empty() && py::hasattr(value, "add_note"))
      value.attr("add_note")("bondlab: stopped " + where);
    throw error;
  }

 private:
  py::object callable_;
  std::optional<py::error_already_set> error_;
};

// Runs work() without the GIL; a stop the progress callable caused comes back as its exception.
template <class Work>
auto run_with_progress(PythonProgress& progress, const Work& work) {
  using Result = decltype(work());
  std::optional<std::conditional_t<std::is_void_v<Result>, int, Result>> result;
  try {
    py::gil_scoped_release release;
    if constexpr (std::is_void_v<Result>) {
      work();
      result.emplace(0);
    } else {
      result.emplace(work());
    }
  } catch (const bondlab::Interrupted& stop) {
    progress.finish(stop.where());
    throw;
  } catch (...) {
    progress.finish("");
    throw;
  }
  progress.finish("");  // the callable raised at the run's last report: the run is whole
  if constexpr (!std::is_void_v<Result>) return std::move(*result);
}

// ---- laws

cl::LawFile law_from_parameters(const py::kwargs& kwargs, const std::string& name) {
  cl::LawFile law;
  law.name = name;
  for (const auto& [key, value] : kwargs) {
    const auto parameter = py::cast<std::string>(key);
    if (std::find(cl::kParameterNames.begin(), cl::kParameterNames.end(), parameter) ==
        cl::kParameterNames.end())
      throw py::value_error("Law(): unknown parameter '" + parameter +
                            "'; known: k_t, k_c, k_s, R_tb, R_cb, R_s0, m, n, mu");
    cl::set_parameter(law.parameters, parameter, py::cast<double>(value));
  }
  if (const auto problem = cl::check(law.parameters)) throw py::value_error("Law(): " + *problem);
  if (const auto problem = cl::implausible_parameters(law.parameters))
    throw py::value_error("Law(): " + *problem);
  return law;
}

py::dict law_parameters(const cl::LawFile& law) {
  py::dict out;
  for (const auto name : cl::kParameterNames)
    out[py::str(std::string(name))] = cl::get_parameter(law.parameters, name);
  return out;
}

// A copy of `law` with effect `name` switched on: its typical values, with `values` on top.
cl::LawFile with_effect(const cl::LawFile& law, const std::string& name, const py::kwargs& values) {
  const auto* effect = cl::EffectRegistry::instance().find(name);
  if (effect == nullptr)
    throw py::value_error("with_effect(): unknown effect '" + name +
                          "'; known: " + cl::EffectRegistry::instance().names());
  cl::LawFile out = law;
  auto& table = out.effects[name];
  for (const auto& p : effect->parameters()) table.try_emplace(p.name, p.typical);
  for (const auto& [key, value] : values) {
    const auto parameter = py::cast<std::string>(key);
    if (!table.contains(parameter))
      throw py::value_error("with_effect(): " + name + " has no parameter '" + parameter + "'");
    table[parameter] = py::cast<double>(value);
  }
  (void)cl::make_law(out, "with_effect()");  // bounds and consistency, as a law file's
  return out;
}

py::list effect_list() {
  py::list out;
  for (const auto* effect : cl::EffectRegistry::instance().all()) {
    py::list parameters;
    for (const auto& p : effect->parameters()) {
      parameters.append(py::dict(py::arg("name") = p.name, py::arg("unit") = p.unit,
                                 py::arg("lower") = p.lower, py::arg("upper") = p.upper,
                                 py::arg("zero") = p.zero, py::arg("typical") = p.typical,
                                 py::arg("description") = p.description));
    }
    out.append(py::dict(py::arg("name") = std::string(effect->name()),
                        py::arg("description") = std::string(effect->description()),
                        py::arg("parameters") = parameters));
  }
  return out;
}

// ---- rod tests

py::dict curve_dict(const cl::RodTestRun& run) {
  const auto summary = cl::summarize(run);
  return py::dict(
      py::arg("test_id") = run.curve.test_id, py::arg("type") = std::string(cl::to_string(run.curve.type)),
      py::arg("normal_force") = run.curve.normal_force,
      py::arg("displacement") = array(run.curve.displacement), py::arg("force") = array(run.curve.force),
      py::arg("peak_force") = summary.peak_force, py::arg("peak_displacement") = summary.peak_displacement,
      py::arg("residual_force") = summary.residual_force,
      py::arg("failure") = summary.failure ? py::object(py::str(std::string(cl::to_string(*summary.failure))))
                                           : py::object(py::none()));
}

std::vector<cl::RodTestRun> run_specs(const cl::LawFile& law, const std::vector<cl::RodTestSpec>& specs) {
  const auto typed = cl::make_law(law, law.name.empty() ? "law" : law.name);
  std::vector<cl::RodTestRun> runs;
  py::gil_scoped_release release;
  std::visit(
      [&](const auto& l) {
        for (const auto& spec : specs) runs.push_back(cl::run_rod_test(l, spec));
      },
      typed);
  return runs;
}

py::list rod_suite(const cl::LawFile& law, int samples) {
  if (samples < 10) throw py::value_error("rod_suite(): samples must be at least 10");
  py::list out;
  for (const auto& run : run_specs(law, cl::paper_suite(law.parameters, samples)))
    out.append(curve_dict(run));
  return out;
}

py::dict rod_test(const cl::LawFile& law, const std::string& type, double max_displacement,
                  double normal_force, int samples) {
  const auto parsed = cl::parse_test_type(type);
  if (!parsed)
    throw py::value_error("rod_test(): type must be tension, compression or shear, not '" + type + "'");
  if (!(max_displacement > 0.0) || !std::isfinite(max_displacement))
    throw py::value_error("rod_test(): max_displacement must be a positive length [m]");
  if (samples < 2) throw py::value_error("rod_test(): samples must be at least 2");
  cl::RodTestSpec spec{type, *parsed, normal_force, max_displacement, max_displacement / samples};
  cl::detail::check_spec(spec);
  return curve_dict(run_specs(law, {spec}).front());
}

py::dict rod_path(const cl::LawFile& law, const std::filesystem::path& file) {
  const auto path = cl::read_path_file(file);
  const auto typed = cl::make_law(law, law.name.empty() ? "law" : law.name);
  cl::PathRun run;
  {
    py::gil_scoped_release release;
    run = std::visit([&](const auto& l) { return cl::run_path(l, path); }, typed);
  }
  std::vector<double> columns[6];
  std::vector<std::string> status;
  for (const auto& s : run.samples) {
    const double values[6] = {s.u_n, s.u_s, s.theta, s.f_n, s.f_s, s.moment};
    for (int k = 0; k < 6; ++k) columns[k].push_back(values[k]);
    status.emplace_back(cl::to_string(s.status));
  }
  return py::dict(
      py::arg("name") = run.name, py::arg("u_n") = array(columns[0]), py::arg("u_s") = array(columns[1]),
      py::arg("theta") = array(columns[2]), py::arg("f_n") = array(columns[3]),
      py::arg("f_s") = array(columns[4]), py::arg("moment") = array(columns[5]), py::arg("status") = status,
      py::arg("stopped") = run.stopped ? py::object(py::str(*run.stopped)) : py::object(py::none()));
}

// ---- rod data: a CSV path, or columns (dict of sequences / numpy arrays) in the rod CSV contract

cal::Dataset dataset_from(const py::object& data) {
  if (py::isinstance<py::str>(data) || py::hasattr(data, "__fspath__"))
    return cal::load_rod_csv(py::cast<std::filesystem::path>(data));
  if (!py::isinstance<py::dict>(data))
    throw py::type_error(
        "data: expected a CSV path or a dict of columns (test_id, test_type, normal_force_N, "
        "displacement_m, force_N)");
  const auto columns = py::cast<py::dict>(data);
  const char* required[] = {"test_id", "test_type", "normal_force_N", "displacement_m", "force_N"};
  std::vector<std::vector<std::string>> cells;
  for (const char* name : required) {
    if (!columns.contains(name)) throw py::value_error(std::string("data: missing column '") + name + "'");
    const py::object column = columns[name];
    if (py::isinstance<py::array>(column) && py::cast<py::array>(column).ndim() != 1)
      throw py::value_error(std::string("data['") + name + "']: expected a one-dimensional array");
    std::vector<std::string> text;
    for (const auto& v : column) {
      if (py::isinstance<py::str>(v))
        text.push_back(py::cast<std::string>(v));
      else {
        std::ostringstream number;
        number.precision(17);
        number << py::cast<double>(v);
        text.push_back(number.str());
      }
    }
    if (!cells.empty() && text.size() != cells.front().size())
      throw py::value_error(std::string("data['") + name + "']: " + std::to_string(text.size()) +
                            " values, but test_id has " + std::to_string(cells.front().size()));
    cells.push_back(std::move(text));
  }
  std::ostringstream csv;
  csv << "test_id,test_type,normal_force_N,displacement_m,force_N\n";
  for (std::size_t r = 0; r < cells.front().size(); ++r)
    csv << cells[0][r] << "," << cells[1][r] << "," << cells[2][r] << "," << cells[3][r] << "," << cells[4][r]
        << "\n";
  return cal::parse_rod_csv(csv.str(), "<arrays>");
}

py::dict parameter_estimates(const cal::Uncertainty& u) {
  py::dict out;
  for (const auto& p : u.parameters) {
    out[py::str(p.name)] = py::dict(
        py::arg("value") = p.value, py::arg("unit") = p.unit,
        py::arg("standard_error") =
            p.standard_error ? py::object(py::float_(*p.standard_error)) : py::object(py::none()),
        py::arg("ci95") = p.ci95_low && p.ci95_high ? py::object(py::make_tuple(*p.ci95_low, *p.ci95_high))
                                                    : py::object(py::none()),
        py::arg("fixed") = p.fixed, py::arg("identified") = p.identified, py::arg("note") = p.note);
  }
  return out;
}

py::dict calibrate(const py::object& data) {
  const auto dataset = dataset_from(data);
  cal::CalibrationResult result;
  {
    py::gil_scoped_release release;
    result = cal::calibrate(dataset);
  }
  cl::LawFile law;
  law.name = "calibrated";
  law.parameters = result.parameters;
  return py::dict(py::arg("law") = law, py::arg("parameters") = parameter_estimates(result.uncertainty),
                  py::arg("rmse") = result.joint.rmse, py::arg("degenerate") = result.degenerate,
                  py::arg("seconds") = result.seconds);
}

py::list candidates(const dg::Diagnosis& d, const dg::SelectionStep& step) {
  py::list out;
  for (std::size_t i = 0; i < step.candidates.size(); ++i) {
    const auto& c = step.candidates[i];
    out.append(py::dict(py::arg("effect") = std::string(c.effect->name()), py::arg("delta_bic") = c.delta_bic,
                        py::arg("delta_aic") = c.delta_aic, py::arg("rmse") = c.model.rmse,
                        py::arg("rmse_in_noise") = d.noise_rms > 0 ? c.model.rmse / d.noise_rms : 0.0,
                        py::arg("explained") = c.explained, py::arg("supported") = c.supported,
                        py::arg("selected") = step.chosen && *step.chosen == i));
  }
  return out;
}

py::dict diagnose(const py::object& data, const std::optional<std::vector<std::string>>& effects,
                  int max_effects, const std::optional<std::filesystem::path>& html) {
  const auto dataset = dataset_from(data);
  if (html) bondlab::html::check_page_path(*html, "html");
  dg::DiagnoseOptions options;
  if (effects) options.effects = *effects;
  options.max_effects = max_effects;
  dg::Diagnosis d;
  {
    py::gil_scoped_release release;
    d = dg::diagnose(dataset, options);
    if (html) bondlab::html::write_page(*html, dg::diagnosis_html(dataset, d));
  }
  py::list segments;
  for (const auto& s : d.base.segments)
    segments.append(py::dict(py::arg("label") = dg::segment_label(s), py::arg("rmse") = s.rmse,
                             py::arg("rmse_in_noise") = s.rmse_in_noise(), py::arg("bias") = s.bias,
                             py::arg("systematic") = s.systematic,
                             py::arg("description") = s.systematic ? dg::describe(s) : std::string()));
  py::list steps;
  for (const auto& step : d.steps) steps.append(candidates(d, step));
  std::vector<std::string> outliers;
  for (const auto& o : d.outliers) outliers.push_back(o.test_id);
  return py::dict(py::arg("verdict") = d.verdict, py::arg("missing_effects") = d.missing_effects,
                  py::arg("ranking") = d.steps.empty() ? py::list() : candidates(d, d.steps.front()),
                  py::arg("steps") = steps, py::arg("segments") = segments,
                  py::arg("parameters") = parameter_estimates(d.calibrated), py::arg("noise") = d.noise_rms,
                  py::arg("rmse_before") = d.base.rmse, py::arg("rmse_after") = d.final_model.rmse,
                  py::arg("outlier_tests") = outliers);
}

// ---- DEM

py::dict series_dict(const std::vector<dem::SeriesRow>& series) {
  std::vector<double> c[12];
  for (const auto& r : series) {
    const double v[12] = {
        static_cast<double>(r.step),
        r.time,
        r.axial_strain,
        r.volumetric_strain,
        r.sigma1,
        r.sigma3,
        r.p,
        r.q,
        r.void_ratio,
        r.coordination,
        static_cast<double>(r.bonds_intact),
        static_cast<double>(r.bonds_broken_tension + r.bonds_broken_shear + r.bonds_crushed)};
    for (int k = 0; k < 12; ++k) c[k].push_back(v[k]);
  }
  const char* names[12] = {
      "step", "time", "axial_strain", "volumetric_strain", "sigma1",       "sigma3",
      "p",    "q",    "void_ratio",   "coordination",      "bonds_intact", "bonds_broken"};
  py::dict out;
  for (int k = 0; k < 12; ++k) out[names[k]] = array(c[k]);
  return out;
}

std::size_t prepare(const std::filesystem::path& out, const std::optional<std::filesystem::path>& config,
                    const std::vector<std::string>& set, const py::object& progress_callable) {
  PythonProgress progress(progress_callable, "prepare");
  const auto cfg = dem::load_config(config.value_or(std::filesystem::path()), set);
  bondlab::html::check_page_path(out, "out");  // the directory that is to hold the sample
  dem::LogFunction log;
  if (progress.active())
    log = [&](const std::string& line) {
      progress([&] { return py::dict(py::arg("stage") = "prepare", py::arg("message") = line); });
    };
  return run_with_progress(progress, [&] {
    const auto sample = dem::prepare_sample(cfg, log);
    dem::write_sample(out, sample);
    return sample.state.particles.size();
  });
}

py::dict biaxial_state(const dem::BiaxialProgress& p) {
  return py::dict(py::arg("consolidating") = p.consolidating, py::arg("axial_strain") = p.axial_strain,
                  py::arg("target_strain") = p.target_strain, py::arg("q") = p.q,
                  py::arg("sigma3_error") = p.sigma3_error, py::arg("broken") = p.broken,
                  py::arg("steps") = p.steps);
}

py::dict biaxial(const std::filesystem::path& sample_file, const std::filesystem::path& out,
                 std::optional<double> sigma3, std::optional<double> rtb, const std::string& law_file,
                 const std::vector<std::string>& set, const py::object& progress_callable, bool resume) {
  PythonProgress progress(progress_callable, "biaxial");
  const auto sample = dem::read_sample(sample_file);
  auto config = dem::load_config(dem::test_config(sample.config), {}, set);
  if (sigma3) config.sigma3 = *sigma3;
  dem::validate_stresses(config);
  dem::LawChoice choice;
  choice.law_file = law_file;
  choice.R_tb = rtb;
  const auto [law, origin] = dem::choose_law(choice, config);
  bondlab::create_output_directory(out, "out");
  const bondlab::OutputLock lock(out, "out");  // one writer per directory, as `bondlab biaxial`
  dem::BiaxialRun run;
  run.config = config;
  run.law = law;
  run.law_origin = origin;
  run.sample_name = sample_file.filename().string();
  // As `bondlab biaxial`: a checkpoint in `out` while it runs (kept when it stops), resume=True
  // goes on from it, and it is removed once the results are committed.
  run.checkpoint = out / "checkpoint.h5";
  run.resume = resume && std::filesystem::exists(run.checkpoint);
  if (progress.active())
    run.progress = [&](const dem::BiaxialProgress& p) { progress([&] { return biaxial_state(p); }); };
  const auto result = run_with_progress(progress, [&] {
    bondlab::OutputSet outputs(out, "out");
    auto r = dem::run_biaxial(sample, run);
    dem::check_series_is_physical(r.series);
    // run.law_origin and run.law, not the structured bindings: clang 14 cannot capture those.
    (void)dem::write_biaxial_outputs(outputs.staging(), r, config, run.sample_name, run.law_origin, run.law,
                                     sample.state.particles.size(), false, {});
    outputs.commit();
    std::error_code ignored;
    std::filesystem::remove(run.checkpoint, ignored);  // the results hold everything
    return r;
  });
  auto series = series_dict(result.series);
  series["wall_seconds"] = result.wall_seconds;
  return series;
}

py::dict campaign_event(const cp::ProgressEvent& e) {
  py::dict out(py::arg("event") = e.event, py::arg("run") = e.run, py::arg("index") = e.index,
               py::arg("done") = e.done, py::arg("failed") = e.failed, py::arg("stopped") = e.stopped,
               py::arg("running") = e.running, py::arg("to_run") = e.to_run,
               py::arg("finished_before") = e.finished_before);
  if (e.event == "step") {
    out["consolidating"] = e.consolidating;
    out["axial_strain"] = e.axial_strain;
    out["target_strain"] = e.target_strain;
    out["q"] = e.q;
    out["steps"] = e.steps;
  } else if (e.event != "started") {
    out["reason"] = e.reason;
    out["seconds"] = e.seconds;
  }
  return out;
}

py::dict campaign(const std::filesystem::path& config, const std::filesystem::path& out, int jobs,
                  const std::vector<std::string>& set, const std::optional<std::filesystem::path>& html,
                  const py::object& progress_argument) {
  // progress: False/None (quiet), True (the command's display on stderr) or a callable.
  const bool display = py::isinstance<py::bool_>(progress_argument) && py::cast<bool>(progress_argument);
  PythonProgress progress(py::isinstance<py::bool_>(progress_argument) ? py::none() : progress_argument,
                          "campaign");
  if (jobs < 1) throw py::value_error("campaign(): jobs must be at least 1");
  cp::CampaignOptions o;
  o.config = config;
  o.out = out;
  o.jobs = jobs;
  o.overrides = set;
  o.html = html.value_or(std::filesystem::path());
  o.plots = false;
  o.progress = display;
  if (progress.active())
    o.observer = [&](const cp::ProgressEvent& e) { progress([&] { return campaign_event(e); }); };
  std::ostringstream report;
  const auto outcome = run_with_progress(progress, [&] { return cp::run_campaign(o, report); });
  if (outcome.status == cp::CampaignStatus::runs_failed)
    throw std::runtime_error("campaign: " + std::to_string(outcome.failed) + " of " +
                             std::to_string(outcome.runs) + " runs failed (runs/<name>/campaign_run.json)\n" +
                             report.str());
  return py::dict(py::arg("runs") = outcome.runs, py::arg("ran") = outcome.ran,
                  py::arg("finished_before") = outcome.finished_before, py::arg("failed") = outcome.failed,
                  py::arg("report") = report.str());
}

py::dict read_campaign(const std::filesystem::path& path) {
  py::dict out;
  for (const auto& run : dem::read_campaign_file(path)) {
    auto series = series_dict(run.series);
    out[py::str(run.name)] =
        py::dict(py::arg("numbers") = run.numbers, py::arg("texts") = run.texts, py::arg("series") = series);
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(bondlab, m) {
  m.doc() =
      "bondlab: the bond contact law of cemented granular contacts, rod tests, calibration, "
      "diagnosis and a 2D DEM (docs/python.md)";
  // Input errors name file:line:column (or the key) and what was expected: ValueError. A run that failed
  // is a RuntimeError with its cause (pybind11's default for std::runtime_error and std::exception).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const bondlab::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const bondlab::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });

  py::class_<cl::LawFile>(m, "Law", "A bond law: the parameters of Eq. 1 (SI) and the effects that extend it")
      .def(py::init([](const std::string& name, const py::kwargs& kwargs) {
             return law_from_parameters(kwargs, name);
           }),
           py::arg("name") = "law",
           "Law(k_t=..., k_c=..., k_s=..., R_tb=..., R_cb=..., R_s0=..., m=..., n=..., mu=...)")
      .def_static(
          "paper_rod", [] { return cl::resolve_law("paper-rod", std::nullopt); }, "Eq. 1 with the rod values")
      .def_static(
          "paper_dem", [](double R_tb) { return cl::resolve_law("paper-dem", R_tb); }, py::arg("R_tb"),
          "Eq. 2 with Table 1's DEM values and this R_tb [N]")
      .def_static(
          "load", [](const std::filesystem::path& path) { return cl::read_law_file(path); }, py::arg("path"))
      .def(
          "save",
          [](const cl::LawFile& law, const std::filesystem::path& path) { cl::write_law_file(path, law); },
          py::arg("path"))
      .def("with_effect", &with_effect, py::arg("effect"),
           "a copy with the effect on (typical values, kwargs on top)")
      .def_property_readonly("parameters", &law_parameters)
      .def_property_readonly("effects", [](const cl::LawFile& law) { return law.effects; })
      .def_readonly("name", &cl::LawFile::name)
      .def("__str__", [](const cl::LawFile& law) { return cl::format_law(law); })
      .def("__repr__", [](const cl::LawFile& law) { return "<bondlab.Law " + law.name + ">"; });
  m.def("effects", &effect_list, "the registered effects, with their parameters");

  m.def("rod_suite", &rod_suite, py::arg("law"), py::arg("samples") = 500,
        "the paper's rod-test suite: a list of dicts with numpy arrays displacement [m], force [N]");
  m.def("rod_test", &rod_test, py::arg("law"), py::arg("type"), py::arg("max_displacement"),
        py::arg("normal_force") = 0.0, py::arg("samples") = 500, "one rod test");
  m.def("rod_path", &rod_path, py::arg("law"), py::arg("path"), "a loading path file (bondlab-path/1)");

  m.def("calibrate", &calibrate, py::arg("data"),
        "calibrate the base law on rod data (a CSV path or columns)");
  m.def("diagnose", &diagnose, py::arg("data"), py::arg("effects") = py::none(), py::arg("max_effects") = 6,
        py::arg("html") = py::none(), "how far, where and which effect: verdict, ranking, segments");

  m.def("prepare", &prepare, py::arg("out"), py::arg("config") = py::none(),
        py::arg("set") = std::vector<std::string>{}, py::arg("progress") = py::none(),
        "prepare a DEM sample into the file `out`; progress({'stage', 'message'}) after each stage; returns "
        "the number of discs");
  m.def("biaxial", &biaxial, py::arg("sample"), py::arg("out"), py::arg("sigma3") = py::none(),
        py::arg("rtb") = py::none(), py::arg("law") = "", py::arg("set") = std::vector<std::string>{},
        py::arg("progress") = py::none(), py::arg("resume") = false,
        "a drained biaxial test into `out`; progress(dict) at each record (axial_strain, q, steps, ...); "
        "resume=True goes on from out/checkpoint.h5; returns the series");
  m.def("campaign", &campaign, py::arg("config"), py::arg("out"), py::arg("jobs") = 1,
        py::arg("set") = std::vector<std::string>{}, py::arg("html") = py::none(),
        py::arg("progress") = false,
        "a campaign of biaxial tests (resumes in `out`); progress: True (display on stderr) or a callable "
        "given a dict per event (run started, a record, run finished/failed/interrupted, with the tally)");
  m.def(
      "read_results", [](const std::filesystem::path& p) { return series_dict(dem::read_result_series(p)); },
      py::arg("path"), "the series of a results.h5 as numpy arrays");
  m.def("read_campaign", &read_campaign, py::arg("path"),
        "campaign.h5: per run its numbers, texts and series");
}
