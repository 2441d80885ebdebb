#include "bondlab/dem/biaxial_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/gnuplot.hpp"
#include "bondlab/dem/results.hpp"

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

// The three plots of a test, titled with sigma3, R_tb and the sample; axes end where the data end.
void write_biaxial_plots(const std::filesystem::path& dir, const std::string& title,
                         std::int64_t bonds_formed) {
  const std::string csv = gnuplot_quote(dir / "series.csv");
  const std::string head = "set title " + gnuplot_quote(title) +
                           " noenhanced\nset autoscale xfix\nset grid\n" +
                           "set xlabel 'axial strain {/Symbol e}_a [%]'\n";
  render_png(dir / "q_axial_strain.png",
             head + "set ylabel 'q = ({/Symbol s}_1 - {/Symbol s}_3)/2 [kPa]'\nplot " + csv +
                 " every ::1 using ($3*100):($8/1000) with lines lw 2 title 'q = ({/Symbol s}_1 - {/Symbol "
                 "s}_3)/2'");
  render_png(dir / "volumetric_axial_strain.png",
             head + "set ylabel 'volumetric strain {/Symbol e}_v [%] (dilation > 0)'\nplot " + csv +
                 " every ::1 using ($3*100):($4*100) with lines lw 2 title '{/Symbol e}_v'");
  const std::string formed = std::to_string(std::max<std::int64_t>(bonds_formed, 1));
  render_png(dir / "bonds_axial_strain.png",
             head + "set ylabel 'bonds broken / bonds formed (" + std::to_string(bonds_formed) +
                 ") [%]'\nset key left top\nplot " + csv + " every ::1 using ($3*100):(100.0*$12/" + formed +
                 ") with lines lw 2 title 'tension', " + csv + " every ::1 using ($3*100):(100.0*$13/" +
                 formed + ") with lines lw 2 title 'shear', " + csv +
                 " every ::1 using ($3*100):(100.0*($12+$13)/" + formed + ") with lines lw 2 title 'total'");
}

namespace {

// summary.json's settings of the run: sample, law, rates, time step, damping, and its cost.
nlohmann::json run_settings_json(const dem::BiaxialSummary& f, const dem::BiaxialResult& result,
                                 const dem::Config& config, const std::string& sample_name,
                                 const std::string& origin, const cl::LawFile& law, std::size_t discs) {
  const auto& info = result.info;
  return {
      {"sample", sample_name},
      {"discs", discs},
      {"law_origin", origin},
      {"contact_kernel", info.contact_kernel},
      {"law", cl::format_law(law)},
      {"sigma3_Pa", config.sigma3},
      {"R_tb_N", law.parameters.R_tb},
      {"strain_rate_per_s", info.strain_rate},
      {"inertial_number_nominal", f.inertial_number_nominal},
      {"inertial_number_measured_median", f.inertial_number_median},
      {"inertial_number_measured_max", f.inertial_number_max},
      {"unbalanced_force_ratio_median", f.unbalanced_force_ratio_median},
      {"fluctuation_ratio_median", f.fluctuation_ratio_median},
      {"quasi_static", f.quasi_static},
      {"quasi_static_violations", f.quasi_static_violations},
      {"time_step_s", info.time_step},
      {"critical_time_step_s", info.critical_time_step},
      {"local_damping", config.local_damping},
      {"contact_damping", config.contact_damping},
      {"damp_fluctuation", config.damp_fluctuation != 0},
      {"bond_gap_tolerance_m", info.bond_gap},
      {"consolidation_steps", info.consolidation_steps},
      {"wall_seconds_this_process", result.wall_seconds},
      {"particle_steps_per_second",
       static_cast<double>(result.particle_steps) / std::max(result.wall_seconds, 1e-9)},
  };
}

// summary.json's figures of the curves: peak, residual, volumetric strain, bonds, σ3 held.
nlohmann::json curve_figures_json(const dem::BiaxialSummary& f, const dem::BiaxialResult& result) {
  return {
      {"peak_q_Pa", f.peak_q},
      {"axial_strain_at_peak", f.axial_strain_at_peak},
      {"peak_is_distinct", f.peak_is_distinct},
      {"sigma1_at_peak_Pa", f.sigma1_at_peak},
      {"p_at_peak_Pa", f.p_at_peak},
      {"raw_peak_q_Pa", f.raw_peak_q},
      {"axial_strain_at_raw_peak", f.axial_strain_at_raw_peak},
      {"residual_q_Pa", f.residual_q},
      {"final_q_Pa", result.series.back().q},
      {"min_volumetric_strain", f.min_volumetric_strain},
      {"axial_strain_at_min_volumetric_strain", f.axial_strain_at_min_volumetric},
      {"max_volumetric_strain", f.max_volumetric_strain},
      {"max_dilation", f.max_dilation},
      {"final_volumetric_strain", f.final_volumetric_strain},
      {"max_axial_strain", f.max_axial_strain},
      {"bonds_formed", f.bonds_formed},
      {"bonds_broken_tension", f.bonds_broken_tension},
      {"bonds_broken_shear", f.bonds_broken_shear},
      {"bonds_crushed", f.bonds_crushed},
      {"bonds_broken_fraction", f.bonds_broken_fraction},
      {"sigma3_error_max", f.sigma3_error_max},
      {"sigma3_error_mean", f.sigma3_error_mean},
  };
}

nlohmann::json summary_definitions() {
  const std::string window = fmt::format("{:g}", dem::kPeakWindow);
  return {
      {"q",
       "q = (sigma1 - sigma3)/2 and p = (sigma1 + sigma3)/2 (paper Section 3.3); sigma1, sigma3 are wall "
       "stresses (force / (wall length x thickness)) averaged over the steps of each record interval"},
      {"peak_q_Pa", std::string("largest q of the curve smoothed by a centred moving average over ") +
                        window + " axial strain; raw_peak_q_Pa is the largest recorded q"},
      {"peak_is_distinct",
       "the smoothed curve falls by more than 5 % of its peak after it (softening); false: "
       "a hardening curve whose peak_q_Pa is only its highest smoothed value"},
      {"residual_q_Pa", "mean q over the last 0.02 of axial strain"},
      {"volumetric_strain",
       "(A - A0)/A0 of the walls' box, dilation positive; max_dilation is the largest "
       "rise of the volumetric strain above its lowest value before it"},
      {"inertial_number_measured",
       "I = (eps1_rate - eps3_rate) d50 sqrt(rho/p) from the walls' motion over "
       "each record interval, median and maximum after 0.005 axial strain"},
      {"inertial_number_nominal", "eps_rate d50 sqrt(rho/sigma3) of the imposed axial rate"},
      {"quasi_static",
       "median measured I <= biaxial.max_inertial_number and median unbalanced-force ratio <= "
       "biaxial.max_unbalanced_force_ratio after 0.005 axial strain"},
      {"fluctuation_ratio", "rms disc velocity about the walls' affine field / (shear rate x d50)"},
      {"sigma3_error", "|sigma3 - target| / target over the records after 0.005 axial strain"},
      {"bonds_broken_fraction", "(bonds broken in tension + in shear) / bonds formed"},
  };
}

}  // namespace

// summary.json: every figure with its unit in the key and its definition under "definitions".
nlohmann::json biaxial_summary_json(const dem::BiaxialSummary& f, const dem::BiaxialResult& result,
                                    const dem::Config& config, const std::string& sample_name,
                                    const std::string& origin, const cl::LawFile& law, std::size_t discs) {
  nlohmann::json j = run_settings_json(f, result, config, sample_name, origin, law, discs);
  j.update(curve_figures_json(f, result));
  j["definitions"] = summary_definitions();
  return j;
}

nlohmann::json convergence_json(const std::vector<dem::ConvergenceChange>& changes) {
  nlohmann::json halvings = nlohmann::json::object();
  bool converged = true;
  // Half the time step changes no physics: its changes are the scatter of the test, and a change of
  // another halving counts as resolved only beyond both the tolerance and that scatter.
  const auto scatter = std::find_if(changes.begin(), changes.end(),
                                    [](const auto& c) { return c.halving == dem::Halving::time_step; });
  for (const auto& c : changes) {
    const auto violations = dem::convergence_violations(c);
    converged &= c.within_tolerance;
    nlohmann::json& entry = halvings[std::string("half_") + std::string(dem::halving_name(c.halving))];
    if (scatter != changes.end() && c.halving != dem::Halving::time_step) {
      std::vector<std::string> beyond;
      const auto resolved = [](double change, double floor, double tolerance) {
        return std::abs(change) > std::max(std::abs(floor), tolerance);
      };
      if (resolved(c.peak_q_change, scatter->peak_q_change, dem::kConvergenceToleranceQ))
        beyond.push_back("peak_q");
      if (resolved(c.residual_q_change, scatter->residual_q_change, dem::kConvergenceToleranceQ))
        beyond.push_back("residual_q");
      if (resolved(c.max_dilation_change, scatter->max_dilation_change, dem::kConvergenceToleranceDilation))
        beyond.push_back("max_dilation");
      entry["beyond_tolerance_and_scatter"] = beyond;
    }
    entry.update({
        {"settings", c.settings},
        {"peak_q_Pa", c.figures.peak_q},
        {"peak_is_distinct", c.figures.peak_is_distinct},
        {"axial_strain_at_peak", c.figures.axial_strain_at_peak},
        {"residual_q_Pa", c.figures.residual_q},
        {"max_dilation", c.figures.max_dilation},
        {"peak_q_change", c.peak_q_change},
        {"residual_q_change", c.residual_q_change},
        {"max_dilation_change", c.max_dilation_change},
        {"within_tolerance", c.within_tolerance},
        {"violations", violations},
        {"quasi_static", c.figures.quasi_static},
        {"sigma3_error_max", c.figures.sigma3_error_max},
    });
  }
  const std::string definition = fmt::format(
      "the test run again from the same sample with one numerical setting halved (settings); "
      "peak_q_change and residual_q_change are relative (halved / this run - 1), "
      "max_dilation_change absolute (strain); within_tolerance: |q changes| < {:g} and |dilation "
      "change| < {:g}. One sample is one realisation: half the time step changes no physics, so "
      "its changes are the scatter between two runs of the same test, the floor of the others "
      "(beyond_tolerance_and_scatter: the figures whose change exceeds both the tolerance and "
      "that scatter)",
      dem::kConvergenceToleranceQ, dem::kConvergenceToleranceDilation);
  return {{"convergence",
           {{"tolerance_q", dem::kConvergenceToleranceQ},
            {"tolerance_dilation", dem::kConvergenceToleranceDilation},
            {"halvings", halvings},
            {"converged", converged}}},
          {"definitions", {{"convergence", definition}}}};
}

dem::BiaxialSummary write_biaxial_outputs(const std::filesystem::path& dir, const dem::BiaxialResult& result,
                                          const dem::Config& config, const std::string& sample_name,
                                          const std::string& origin, const cl::LawFile& law,
                                          std::size_t discs, bool plots,
                                          const std::filesystem::path& checkpoint,
                                          const nlohmann::json& extra) {
  dem::write_results(dir, result, config, sample_name);
  const auto figures = dem::summarize(result, config.max_inertial_number, config.max_unbalanced_force_ratio);
  nlohmann::json summary = biaxial_summary_json(figures, result, config, sample_name, origin, law, discs);
  for (const auto& [key, value] : extra.items()) {
    if (key == "definitions") {
      summary["definitions"].update(value);
    } else {
      summary[key] = value;
    }
  }
  write_file_atomically(dir / "summary.json", [&](std::ostream& out) { out << summary.dump(2) << "\n"; });
  if (plots) {
    const std::string title =
        fmt::format("drained biaxial: sigma3 = {:g} kPa, R_tb = {:g} kN, sample {} ({} discs)",
                    config.sigma3 / 1e3, law.parameters.R_tb / 1e3, sample_name, discs);
    write_biaxial_plots(dir, title, figures.bonds_formed);
  }
  if (!checkpoint.empty()) {
    std::error_code ignored;
    std::filesystem::remove(checkpoint, ignored);  // the test is complete; results hold everything
  }
  return figures;
}

}  // namespace bondlab::dem
