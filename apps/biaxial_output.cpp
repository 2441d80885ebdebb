#include "biaxial_output.hpp"

#include <algorithm>
#include <cmath>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/results.hpp"
#include "gnuplot.hpp"

namespace bondlab::app {

namespace cl = bondlab::contactlaw;

void write_biaxial_plots(const std::filesystem::path& dir) {
  const std::string csv = gnuplot_quote(dir / "series.csv");
  render_png(dir / "q_axial_strain.png",
             "set xlabel 'axial strain {/Symbol e}_a [%]'\nset ylabel 'q = ({/Symbol s}_1 - {/Symbol s}_3)/2 "
             "[kPa]'\n"
             "set grid\nplot " +
                 csv + " every ::1 using ($3*100):($8/1000) with lines lw 2 title 'q'");
  render_png(dir / "volumetric_axial_strain.png",
             "set xlabel 'axial strain {/Symbol e}_a [%]'\nset ylabel 'volumetric strain {/Symbol e}_v [%] "
             "(dilation > 0)'\nset grid\nplot " +
                 csv + " every ::1 using ($3*100):($4*100) with lines lw 2 title '{/Symbol e}_v'");
  render_png(dir / "bonds_axial_strain.png",
             "set xlabel 'axial strain {/Symbol e}_a [%]'\nset ylabel 'bonds broken'\nset grid\nset key left "
             "top\nplot " +
                 csv + " every ::1 using ($3*100):12 with lines lw 2 title 'tension', " + csv +
                 " every ::1 using ($3*100):13 with lines lw 2 title 'shear', " + csv +
                 " every ::1 using ($3*100):($12+$13) with lines lw 2 title 'total'");
}

nlohmann::json biaxial_summary(const dem::BiaxialResult& result, const dem::Config& config,
                               const std::string& sample_name, std::size_t discs) {
  const auto [q_peak, strain_peak] = dem::peak_q(result.series);
  double max_error = 0.0, mean_error = 0.0;
  for (const auto& row : result.series) {
    max_error = std::max(max_error, std::fabs(row.sigma3_error));
    mean_error += std::fabs(row.sigma3_error);
  }
  mean_error /= static_cast<double>(std::max<std::size_t>(result.series.size(), 1));
  const auto& info = result.info;
  const auto& last = result.series.back();
  return nlohmann::json{
      {"sample", sample_name},
      {"discs", discs},
      {"law_origin", info.law_origin},
      {"law", cl::format_law(info.law)},
      {"sigma3_Pa", config.sigma3},
      {"strain_rate_per_s", info.strain_rate},
      {"inertial_number", info.inertial_number},
      {"time_step_s", info.time_step},
      {"critical_time_step_s", info.critical_time_step},
      {"bond_gap_tolerance_m", info.bond_gap},
      {"bonds_formed", info.bonds_formed},
      {"consolidation_steps", info.consolidation_steps},
      {"peak_q_Pa", q_peak},
      {"axial_strain_at_peak", strain_peak},
      {"final_q_Pa", last.q},
      {"final_volumetric_strain", last.volumetric_strain},
      {"bonds_broken_tension", last.bonds_broken_tension},
      {"bonds_broken_shear", last.bonds_broken_shear},
      {"sigma3_error_max", max_error},
      {"sigma3_error_mean", mean_error},
      {"wall_seconds_this_process", result.wall_seconds},
      {"particle_steps_per_second",
       static_cast<double>(result.particle_steps) / std::max(result.wall_seconds, 1e-9)},
  };
}

nlohmann::json write_biaxial_outputs(const std::filesystem::path& dir, const dem::BiaxialResult& result,
                                     const dem::Config& config, const std::string& sample_name,
                                     std::size_t discs, bool plots, const std::filesystem::path& checkpoint) {
  dem::write_results(dir, result, config, sample_name);
  if (plots) write_biaxial_plots(dir);
  auto summary = biaxial_summary(result, config, sample_name, discs);
  write_file_atomically(dir / "summary.json", [&](std::ostream& out) { out << summary.dump(2) << "\n"; });
  if (!checkpoint.empty()) {
    std::error_code ignored;
    std::filesystem::remove(checkpoint, ignored);
  }
  return summary;
}

}  // namespace bondlab::app
