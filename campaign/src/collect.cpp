#include "bondlab/campaign/collect.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>

#include "bondlab/campaign/campaign_html.hpp"
#include "bondlab/campaign/measured.hpp"
#include "bondlab/campaign/results.hpp"
#include "bondlab/campaign/runner.hpp"
#include "bondlab/campaign/trends.hpp"
#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/common/html_report.hpp"
#include "bondlab/dem/analysis.hpp"
#include "bondlab/dem/campaign_file.hpp"

namespace bondlab::campaign {
namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.10g}", v);
}

std::string csv_text(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

// The per-run scalars of campaign.csv, in order, with their accessors.
struct Scalar {
  const char* column;
  double (*get)(const RunRow&);
};
const std::vector<Scalar>& scalars() {
  static const std::vector<Scalar> table{
      {"peak_q_Pa", [](const RunRow& r) { return r.scalars.peak_q; }},
      {"axial_strain_at_peak", [](const RunRow& r) { return r.scalars.axial_strain_at_peak; }},
      {"p_at_peak_Pa", [](const RunRow& r) { return r.scalars.p_at_peak; }},
      {"residual_q_Pa", [](const RunRow& r) { return r.scalars.residual_q; }},
      {"residual_p_Pa", [](const RunRow& r) { return r.scalars.residual_p; }},
      {"min_volumetric_strain", [](const RunRow& r) { return r.scalars.min_volumetric_strain; }},
      {"final_volumetric_strain", [](const RunRow& r) { return r.scalars.final_volumetric_strain; }},
      {"final_axial_strain", [](const RunRow& r) { return r.scalars.final_axial_strain; }},
      {"bonds_formed", [](const RunRow& r) { return static_cast<double>(r.scalars.bonds_formed); }},
      {"bonds_broken_fraction", [](const RunRow& r) { return r.scalars.bonds_broken_fraction; }},
      {"wall_time_s", [](const RunRow& r) { return r.wall_time_s; }},
  };
  return table;
}

std::vector<FamilyFit> fit_families(const Plan& plan, const std::vector<RunRow>& rows) {
  std::map<Family, std::vector<const RunRow*>> families;
  for (const auto& row : rows)
    if (row.ok) families[family_of(plan, *row.spec, true)].push_back(&row);
  std::vector<FamilyFit> fits;
  for (const auto& [family, members] : families) {
    std::vector<double> s_peak, t_peak, s_res, t_res;
    for (const auto* r : members) {
      s_peak.push_back(r->scalars.p_at_peak);
      t_peak.push_back(r->scalars.peak_q);
      s_res.push_back(r->scalars.residual_p);
      t_res.push_back(r->scalars.residual_q);
    }
    fits.push_back({family, dem::fit_envelope(s_peak, t_peak), dem::fit_envelope(s_res, t_res)});
  }
  return fits;
}

void write_campaign_csv(const Plan& plan, const std::filesystem::path& path,
                        const std::vector<RunRow>& rows) {
  std::ostringstream out;
  out << "index,name";
  for (const auto& axis : plan.axes) out << "," << axis.column;
  out << ",seed";
  if (!plan.law_samples.empty()) out << ",law_sample";
  for (const auto& s : scalars()) out << "," << s.column;
  out << ",status,reason\n";
  for (const auto& row : rows) {
    const auto& run = *row.spec;
    out << run.index << "," << run.name;
    for (std::size_t a = 0; a < plan.axes.size(); ++a)
      out << "," << number(plan.axes[a].values[run.values[a]].si);
    out << "," << run.seed;
    if (!plan.law_samples.empty()) out << "," << run.law_sample.value_or(0);
    for (const auto& s : scalars())
      out << "," << (row.ok || s.get == scalars().back().get ? number(s.get(row)) : "");
    out << "," << (row.ok ? "done" : "failed") << "," << csv_text(row.reason) << "\n";
  }
  write_file_atomically(path, [&](std::ostream& o) { o << out.str(); });
}

void fit_columns(std::ostream& out, const dem::EnvelopeFit& f) {
  out << "," << f.points << "," << number(f.c) << "," << number(f.c_low) << "," << number(f.c_high) << ","
      << number(f.phi_deg) << "," << number(f.phi_low_deg) << "," << number(f.phi_high_deg) << ","
      << number(f.a) << "," << number(f.b) << "," << csv_text(f.note);
}

void write_envelopes_csv(const Plan& plan, const std::filesystem::path& path,
                         const std::vector<FamilyFit>& fits) {
  std::ostringstream out;
  for (const auto& axis : plan.axes)
    if (!axis.is_sigma3()) out << axis.column << ",";
  out << "seed,";
  if (!plan.law_samples.empty()) out << "law_sample,";
  out << "strength,points,c_Pa,c_low_Pa,c_high_Pa,phi_deg,phi_low_deg,phi_high_deg,a_Pa,b,note\n";
  for (const auto& fit : fits) {
    for (const auto* kind : {"peak", "residual"}) {
      for (std::size_t a = 0; a < plan.axes.size(); ++a)
        if (!plan.axes[a].is_sigma3()) out << number(plan.axes[a].values[fit.family.values[a]].si) << ",";
      out << (plan.seeds.empty() ? 0 : plan.seeds[fit.family.seed_index]) << ",";
      if (!plan.law_samples.empty()) out << fit.family.law << ",";
      out << kind;
      fit_columns(out, std::string(kind) == "peak" ? fit.peak : fit.residual);
      out << "\n";
    }
  }
  write_file_atomically(path, [&](std::ostream& o) { o << out.str(); });
}

// Mean and standard deviation over seeds and law samples: of every scalar per axis point, and
// of c and φ per family.
void write_replicates(const Plan& plan, const std::filesystem::path& out, const std::vector<RunRow>& rows,
                      const std::vector<FamilyFit>& fits) {
  std::map<std::vector<std::size_t>, std::vector<const RunRow*>> points;
  for (const auto& row : rows)
    if (row.ok) points[row.spec->values].push_back(&row);
  std::ostringstream csv;
  for (const auto& axis : plan.axes) csv << axis.column << ",";
  csv << "replicates";
  for (const auto& s : scalars()) csv << "," << s.column << "_mean," << s.column << "_sd";
  csv << "\n";
  for (const auto& [values, members] : points) {
    for (std::size_t a = 0; a < plan.axes.size(); ++a)
      csv << number(plan.axes[a].values[values[a]].si) << ",";
    csv << members.size();
    for (const auto& s : scalars()) {
      std::vector<double> v;
      for (const auto* r : members) v.push_back(s.get(*r));
      csv << "," << number(mean(v)) << "," << number(standard_deviation(v));
    }
    csv << "\n";
  }
  write_file_atomically(out / "campaign_replicates.csv", [&](std::ostream& o) { o << csv.str(); });

  std::map<std::vector<std::size_t>, std::vector<const FamilyFit*>> families;
  for (const auto& fit : fits) families[fit.family.values].push_back(&fit);
  std::ostringstream env;
  for (const auto& axis : plan.axes)
    if (!axis.is_sigma3()) env << axis.column << ",";
  env << "strength,replicates,c_mean_Pa,c_sd_Pa,phi_mean_deg,phi_sd_deg\n";
  for (const auto& [values, members] : families) {
    for (const bool peak : {true, false}) {
      std::vector<double> c, phi;
      for (const auto* f : members) {
        const auto& e = peak ? f->peak : f->residual;
        if (e.valid) {
          c.push_back(e.c);
          phi.push_back(e.phi_deg);
        }
      }
      for (std::size_t a = 0; a < plan.axes.size(); ++a)
        if (!plan.axes[a].is_sigma3()) env << number(plan.axes[a].values[values[a]].si) << ",";
      env << (peak ? "peak" : "residual") << "," << c.size() << "," << number(mean(c)) << ","
          << number(standard_deviation(c)) << "," << number(mean(phi)) << ","
          << number(standard_deviation(phi)) << "\n";
    }
  }
  write_file_atomically(out / "envelopes_replicates.csv", [&](std::ostream& o) { o << env.str(); });
}

// ---- figures

std::string datablock(const std::string& name, const std::string& rows) {
  return "$" + name + " << EOD\n" + rows + "EOD\n";
}

const MeasuredCurve* measured_at(const std::vector<MeasuredCurve>& measured, double sigma3) {
  for (const auto& m : measured)
    if (std::fabs(m.sigma3 - sigma3) <= 1e-9 * sigma3) return &m;
  return nullptr;
}

// The plot items of one panel of a curve figure: its data blocks (written before the plots that use
// them) and the comma-separated items of its `plot` line.
struct PanelPlot {
  std::string& blocks;
  std::ostream& script;
  bool first = true;
  void item() {
    script << (first ? "" : ", ");
    first = false;
  }
};

// One line per run, read from its series.csv (no replicates).
void plot_run_curves(PanelPlot& plot, const Plan& plan, const std::filesystem::path& out,
                     const std::vector<RunRow>& rows, std::optional<std::size_t> s3_axis, std::size_t p,
                     bool volumetric) {
  for (const auto& row : rows) {
    if (!row.ok || (s3_axis && row.spec->values[*s3_axis] != p)) continue;
    plot.item();
    plot.script << gnuplot_quote(run_directory(out, *row.spec) / "series.csv")
                << " every ::1 using ($3*100):" << (volumetric ? "($4*100)" : "($8/1000)")
                << " with lines lw 2 title '" << family_label(plan, family_of(plan, *row.spec, true), true)
                << "'";
  }
}

// Replicates (seeds, law samples): mean curve and a band of ± one standard deviation, on the axial
// strains of the family's first replicate (the others interpolated linearly).
void plot_replicate_bands(PanelPlot& plot, const Plan& plan, const std::vector<RunRow>& rows,
                          std::optional<std::size_t> s3_axis, std::size_t p, bool volumetric) {
  std::map<Family, std::vector<const RunRow*>> families;
  for (const auto& row : rows)
    if (row.ok && (!s3_axis || row.spec->values[*s3_axis] == p))
      families[family_of(plan, *row.spec, false)].push_back(&row);
  std::size_t colour = 1;
  for (const auto& [family, members] : families) {
    std::ostringstream data;
    for (const auto& grid : members.front()->series) {
      std::vector<double> v;
      for (const auto* m : members) {
        if (grid.axial_strain > series_reach(m->series)) continue;
        v.push_back(series_at(m->series, grid.axial_strain, volumetric));
      }
      const double sd = v.size() > 1 ? standard_deviation(v) : 0.0;
      data << 100 * grid.axial_strain << "," << (volumetric ? 100 : 1e-3) * mean(v) << ","
           << (volumetric ? 100 : 1e-3) * (mean(v) - sd) << "," << (volumetric ? 100 : 1e-3) * (mean(v) + sd)
           << "\n";
    }
    const std::string name = "band" + std::to_string(p) + "_" + std::to_string(colour);
    plot.blocks += datablock(name, data.str());
    const std::string label = family_label(plan, family, false);
    plot.item();
    plot.script << "$" << name << " using 1:3:4 with filledcurves fs transparent solid 0.25 lc " << colour
                << " notitle, $" << name << " using 1:2 with lines lw 2 lc " << colour << " title '" << label
                << " (mean of " << members.size() << ", band: sd)'";
    ++colour;
  }
}

// The laboratory curve at the panel's σ3, as points.
void plot_measured(PanelPlot& plot, const MeasuredCurve& lab, std::size_t p, bool volumetric) {
  std::ostringstream data;
  for (std::size_t k = 0; k < lab.q.size(); ++k)
    data << 100 * lab.axial_strain[k] << "," << (volumetric ? 100 * lab.volumetric_strain[k] : lab.q[k] / 1e3)
         << "\n";
  const std::string name = "measured" + std::to_string(p);
  plot.blocks += datablock(name, data.str());
  plot.item();
  plot.script << "$" << name << " using 1:2 with points pt 6 lc rgb 'black' title 'measured'";
}

// q (or ε_v) against axial strain, one panel per σ3.
void write_curve_figure(const Plan& plan, const std::filesystem::path& out, const std::filesystem::path& dir,
                        const std::vector<RunRow>& rows, const std::vector<MeasuredCurve>& measured,
                        bool volumetric) {
  const auto s3_axis = plan.axis_index("biaxial.sigma3");
  const bool replicated = plan.seeds.size() > 1 || plan.law_samples.size() > 1;
  const std::size_t panels = s3_axis ? plan.axes[*s3_axis].values.size() : 1;
  std::string blocks;  // data blocks come before the plots that use them
  std::ostringstream script;
  script << "set multiplot layout 1," << panels << "\nset grid\nset key top left font ',9'\n";
  for (std::size_t p = 0; p < panels; ++p) {
    script << "set title '"
           << (s3_axis ? "sigma3 = " + plan.axes[*s3_axis].values[p].text : std::string("all runs"))
           << "'\nset xlabel 'axial strain {/Symbol e}_a [%]'\nset ylabel '"
           << (volumetric ? "volumetric strain {/Symbol e}_v [%] (dilation > 0)"
                          : "q = ({/Symbol s}_1 - {/Symbol s}_3)/2 [kPa]")
           << "'\nplot ";
    PanelPlot plot{blocks, script};
    if (!replicated)
      plot_run_curves(plot, plan, out, rows, s3_axis, p, volumetric);
    else
      plot_replicate_bands(plot, plan, rows, s3_axis, p, volumetric);
    const MeasuredCurve* lab = s3_axis ? measured_at(measured, plan.axes[*s3_axis].values[p].si) : nullptr;
    if (lab) plot_measured(plot, *lab, p, volumetric);
    if (plot.first) script << "NaN notitle";
    script << "\n";
  }
  script << "unset multiplot\n";
  render_png(dir / (volumetric ? "volumetric_axial_strain.png" : "q_axial_strain.png"), blocks + script.str(),
             static_cast<int>(500 * panels + 100), 600);
}

// Envelopes in s–t space (points and fitted lines), peak and residual.
void write_envelope_figure(const Plan& plan, const std::filesystem::path& dir,
                           const std::vector<RunRow>& rows, const std::vector<FamilyFit>& fits) {
  std::ostringstream script;
  script << "set multiplot layout 1,2\nset grid\nset key top left font ',9'\n"
            "set xlabel 's = ({/Symbol s}_1 + {/Symbol s}_3)/2 [kPa]'\nset ylabel 't = ({/Symbol s}_1 - "
            "{/Symbol s}_3)/2 [kPa]'\n";
  for (const bool peak : {true, false}) {
    std::string plot;
    std::size_t k = 0;
    for (const auto& fit : fits) {
      std::ostringstream data;
      for (const auto& row : rows)
        if (row.ok && family_of(plan, *row.spec, true) == fit.family)
          data << (peak ? row.scalars.p_at_peak : row.scalars.residual_p) / 1e3 << ","
               << (peak ? row.scalars.peak_q : row.scalars.residual_q) / 1e3 << "\n";
      const std::string name = (peak ? "peak" : "residual") + std::to_string(k);
      script << datablock(name, data.str());
      const auto& e = peak ? fit.peak : fit.residual;
      const std::string label = family_label(plan, fit.family, true);
      plot += (plot.empty() ? "" : ", ") + std::string("$") + name + " using 1:2 with points pt 7 lc " +
              std::to_string(k + 1) + " title '" + label + "'";
      if (e.valid) {
        fmt::format_to(
            std::back_inserter(plot),
            ", {:.10g} + {:.10g}*x with lines lc {} title 'c {:.1f} kPa, {{/Symbol f}} {:.1f} deg'",
            e.a / 1e3, e.b, k + 1, e.c / 1e3, e.phi_deg);
      }
      ++k;
    }
    script << "set title '" << (peak ? "peak" : "residual")
           << " strength envelopes'\nset xrange [0:*]\nset yrange [0:*]\n"
           << "plot " << (plot.empty() ? "NaN notitle" : plot) << "\n";
  }
  script << "unset multiplot\n";
  render_png(dir / "envelopes.png", script.str(), 1300, 600);
}

// c and φ against R_tb (peak and residual, with the regression's 95 % intervals).
void write_strength_parameter_figure(const Plan& plan, const std::filesystem::path& dir,
                                     const std::vector<FamilyFit>& fits, std::size_t rtb_axis) {
  std::ostringstream data_peak, data_residual;
  for (const auto& fit : fits) {
    const double rtb = plan.axes[rtb_axis].values[fit.family.values[rtb_axis]].si / 1e3;
    for (const bool peak : {true, false}) {
      const auto& e = peak ? fit.peak : fit.residual;
      if (!e.valid) continue;
      const auto or_value = [](double v, double fallback) { return std::isfinite(v) ? v : fallback; };
      (peak ? data_peak : data_residual)
          << rtb << "," << e.c / 1e3 << "," << or_value(e.c_low, e.c) / 1e3 << ","
          << or_value(e.c_high, e.c) / 1e3 << "," << e.phi_deg << "," << or_value(e.phi_low_deg, e.phi_deg)
          << "," << or_value(e.phi_high_deg, e.phi_deg) << "\n";
    }
  }
  std::ostringstream cphi;
  cphi << datablock("peak", data_peak.str()) << datablock("residual", data_residual.str())
       << "set multiplot layout 1,2\nset grid\nset key top left\nset xlabel 'R_{tb} [kN]'\nset offsets "
          "0.2,0.2,0,0\n"
          "set ylabel 'cohesion c [kPa]'\nplot $peak using 1:2:3:4 with yerrorlines lw 2 pt 7 title 'peak', "
          "$residual using 1:2:3:4 with yerrorlines lw 2 pt 5 title 'residual'\n"
          "set ylabel 'friction angle {/Symbol f} [deg]'\nplot $peak using 1:5:6:7 with yerrorlines lw 2 pt "
          "7 title 'peak', "
          "$residual using 1:5:6:7 with yerrorlines lw 2 pt 5 title 'residual'\nunset multiplot\n";
  render_png(dir / "strength_parameters.png", cphi.str(), 1200, 500);
}

void write_figures(const Plan& plan, const std::filesystem::path& out, const std::vector<RunRow>& rows,
                   const std::vector<FamilyFit>& fits, const std::vector<MeasuredCurve>& measured) {
  const auto dir = out / "figures";
  std::filesystem::create_directories(dir);
  for (const bool volumetric : {false, true}) write_curve_figure(plan, out, dir, rows, measured, volumetric);
  if (!plan.axis_index("biaxial.sigma3")) return;
  write_envelope_figure(plan, dir, rows, fits);
  const auto rtb_axis = plan.axis_index("rtb");
  if (!rtb_axis) return;
  write_strength_parameter_figure(plan, dir, fits, *rtb_axis);
}

// ---- collecting

// Each planned run's marker and, where it is done, its series and scalars.
std::vector<RunRow> read_rows(const Plan& plan, const std::filesystem::path& out, CollectSummary& summary) {
  std::vector<RunRow> rows;
  for (const auto& run : plan.runs) {
    RunRow row;
    row.spec = &run;
    const auto dir = run_directory(out, run);
    const auto marker = read_marker(dir);
    row.wall_time_s = marker.state == RunState::missing ? kNaN : marker.wall_time_s;
    if (marker.state == RunState::done) {
      try {
        row.series = dem::read_result_series(dir / "results.h5");
        row.scalars = dem::analyse_series(row.series, plan.residual_window);
        row.ok = true;
      } catch (const std::exception& error) {
        row.reason = error.what();
      }
    } else {
      row.reason = marker.state == RunState::failed ? marker.reason : "not run";
    }
    (row.ok ? summary.done : summary.failed) += 1;
    rows.push_back(std::move(row));
  }
  return rows;
}

// campaign.h5: every run's axis values, scalars, status and series.
void write_campaign_h5(const Plan& plan, const std::filesystem::path& out, const std::vector<RunRow>& rows) {
  std::vector<dem::CampaignRunRecord> records;
  for (const auto& row : rows) {
    dem::CampaignRunRecord record;
    record.name = row.spec->name;
    for (std::size_t a = 0; a < plan.axes.size(); ++a)
      record.numbers[plan.axes[a].column] = plan.axes[a].values[row.spec->values[a]].si;
    record.numbers["seed"] = static_cast<double>(row.spec->seed);
    record.numbers["index"] = static_cast<double>(row.spec->index);
    if (row.ok)
      for (const auto& s : scalars()) record.numbers[s.column] = s.get(row);
    record.texts["status"] = row.ok ? "done" : "failed";
    if (!row.ok) record.texts["reason"] = row.reason.empty() ? " " : row.reason;
    record.series = row.series;
    records.push_back(std::move(record));
  }
  dem::write_campaign_file(out / "campaign.h5", plan.text, records);
}

void write_trends_file(const Plan& plan, const std::filesystem::path& out, const CollectSummary& summary,
                       const nlohmann::json& trends) {
  const nlohmann::json trends_file{
      {"format", "bondlab-trends/1"},
      {"basis",
       "means over every run at each (R_tb, sigma3); residual q = mean q over the last " +
           number(plan.residual_window) +
           " of axial strain; envelopes: least squares t = c cos(phi) + s sin(phi), s = (sigma1+sigma3)/2, "
           "t = (sigma1-sigma3)/2"},
      {"runs_done", summary.done},
      {"runs_failed", summary.failed},
      {"trends", trends}};
  write_file_atomically(out / "trends.json", [&](std::ostream& o) { o << trends_file.dump(2) << "\n"; });
}

// Laboratory curves: rmse per run at a measured sigma3 and per segment of the measured curve, written
// to measured_comparison.csv; returns the lines for the printed summary.
std::string compare_measured(const Plan& plan, const std::filesystem::path& out,
                             const std::vector<RunRow>& rows, const std::vector<MeasuredCurve>& measured) {
  std::ostringstream comparison;
  if (measured.empty()) return comparison.str();
  const auto s3_axis = plan.axis_index("biaxial.sigma3");
  std::ostringstream csv;
  csv << "name,sigma3_Pa,segment,points,rmse_q_Pa,rmse_volumetric_strain\n";
  comparison << "measured curves (rmse of simulation - measurement; q in kPa, eps_v in %):\n";
  for (const auto& row : rows) {
    if (!row.ok) continue;
    const double sigma3 = s3_axis ? plan.axes[*s3_axis].values[row.spec->values[*s3_axis]].si
                                  : (row.series.empty() ? 0.0 : row.series.front().sigma3);
    const MeasuredCurve* lab = measured_at(measured, sigma3);
    if (!lab) continue;
    comparison << "  " << row.spec->name << ":";
    for (const auto& e : compare_with_measured(*lab, row.series, plan.residual_window)) {
      csv << row.spec->name << "," << number(lab->sigma3) << "," << to_string(e.segment) << "," << e.points
          << "," << number(e.rmse_q) << "," << number(e.rmse_volumetric_strain) << "\n";
      if (e.points == 0)
        fmt::print(comparison, " {} -", to_string(e.segment));
      else
        fmt::print(comparison, " {} {:.2f} / {:.3f} ({})", to_string(e.segment), e.rmse_q / 1e3,
                   100 * e.rmse_volumetric_strain, e.points);
    }
    comparison << "\n";
  }
  write_file_atomically(out / "measured_comparison.csv", [&](std::ostream& o) { o << csv.str(); });
  return comparison.str();
}

// ---- the printed summary

void print_runs(std::ostream& report, const std::vector<RunRow>& rows, const CollectSummary& summary) {
  report << "\nruns (" << summary.done << " done, " << summary.failed << " failed):\n";
  fmt::print(report, "  {:<36} {:>10} {:>9} {:>10} {:>9} {:>9} {:>8} {:>8}\n", "run", "peak q kPa",
             "eps_a pk", "resid kPa", "min eps_v", "fin eps_v", "broken", "wall s");
  for (const auto& row : rows) {
    if (!row.ok) {
      report << "  " << row.spec->name << ": FAILED: " << row.reason << "\n";
      continue;
    }
    const auto& s = row.scalars;
    fmt::print(report, "  {:<36} {:>10.2f} {:>8.3f}% {:>10.2f} {:>8.3f}% {:>8.3f}% {:>7.1f}% {:>8.1f}\n",
               row.spec->name, s.peak_q / 1e3, 100 * s.axial_strain_at_peak, s.residual_q / 1e3,
               100 * s.min_volumetric_strain, 100 * s.final_volumetric_strain, 100 * s.bonds_broken_fraction,
               row.wall_time_s);
  }
}

void print_envelopes(std::ostream& report, const Plan& plan, const std::vector<FamilyFit>& fits) {
  report << "envelopes (least squares t = c cos phi + s sin phi; 95 % intervals: Student t, n-2 dof, delta "
            "method):\n";
  for (const auto& fit : fits) {
    for (const bool peak : {true, false}) {
      const auto& e = peak ? fit.peak : fit.residual;
      if (e.valid && e.has_interval)
        fmt::print(report,
                   "  {:<28} {:<8} c {:>8.2f} kPa [{:.2f}, {:.2f}]  phi {:>6.2f} deg [{:.2f}, {:.2f}]\n",
                   family_label(plan, fit.family, true), peak ? "peak" : "residual", e.c / 1e3, e.c_low / 1e3,
                   e.c_high / 1e3, e.phi_deg, e.phi_low_deg, e.phi_high_deg);
      else if (e.valid)
        fmt::print(report, "  {:<28} {:<8} c {:>8.2f} kPa  phi {:>6.2f} deg  ({})\n",
                   family_label(plan, fit.family, true), peak ? "peak" : "residual", e.c / 1e3, e.phi_deg,
                   e.note);
      else
        fmt::print(report, "  {:<28} {:<8} {}\n", family_label(plan, fit.family, true),
                   peak ? "peak" : "residual", e.note);
    }
  }
}

void print_trends(std::ostream& report, const nlohmann::json& trends) {
  report << "paper trends (trends.json):\n";
  for (const auto& t : trends) {
    const std::string verdict = t["pass"].is_null() ? "n/a " : (t["pass"].get<bool>() ? "PASS" : "FAIL");
    report << "  " << t["id"].get<std::string>() << "  " << verdict << "  " << t["claim"].get<std::string>();
    if (t.contains("note")) report << " (" << t["note"].get<std::string>() << ")";
    report << "\n";
    const auto& failed = t["failed_checks"];
    for (std::size_t k = 0; k < failed.size() && k < 3; ++k)
      report << "          " << failed[k].get<std::string>() << "\n";
    if (failed.size() > 3) report << "          ... and " << failed.size() - 3 << " more (trends.json)\n";
    if (t.contains("within_scatter") && !t["within_scatter"].empty())
      report << "          " << t["within_scatter"].size()
             << " comparison(s) contradicted on the means within the replicate scatter (trends.json)\n";
  }
}

}  // namespace

CollectSummary collect(const Plan& plan, const std::filesystem::path& out, bool plots,
                       const std::vector<MeasuredCurve>& measured, std::ostream& report,
                       const std::filesystem::path& html) {
  CollectSummary summary;
  const auto rows = read_rows(plan, out, summary);
  const auto fits = fit_families(plan, rows);
  write_campaign_csv(plan, out / "campaign.csv", rows);
  write_envelopes_csv(plan, out / "envelopes.csv", fits);
  const bool replicated = plan.seeds.size() > 1 || plan.law_samples.size() > 1;
  if (replicated) write_replicates(plan, out, rows, fits);
  write_campaign_h5(plan, out, rows);

  auto trends = evaluate_trends(plan, rows, fits);
  write_trends_file(plan, out, summary, trends);
  if (plots) write_figures(plan, out, rows, fits, measured);
  if (!html.empty()) html::write_page(html, campaign_html(plan, rows, fits, trends, measured));
  const std::string comparison = compare_measured(plan, out, rows, measured);

  print_runs(report, rows, summary);
  print_envelopes(report, plan, fits);
  report << comparison;
  print_trends(report, trends);
  return summary;
}

}  // namespace bondlab::campaign
