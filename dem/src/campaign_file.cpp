#include "bondlab/dem/campaign_file.hpp"

#include <stdexcept>

#include "bondlab/common/atomic_file.hpp"
#include "h5.hpp"
#include "results_h5.hpp"

namespace bondlab::dem {

std::vector<SeriesRow> read_result_series(const std::filesystem::path& results_h5) {
  H5::Exception::dontPrint();
  try {
    const H5::H5File file(results_h5.string(), H5F_ACC_RDONLY);
    return read_series(file.openGroup("series"));
  } catch (const H5::Exception& error) {
    throw std::runtime_error(results_h5.string() + ": cannot read the series: " + error.getDetailMsg());
  }
}

void write_campaign_file(const std::filesystem::path& path, const std::string& campaign_toml,
                         const std::vector<CampaignRunRecord>& runs) {
  AtomicOutputFile out(path);
  try {
    H5::H5File file(out.temporary_path().string(), H5F_ACC_TRUNC);
    auto root = file.openGroup("/");
    h5::attr(root, "format", std::string("bondlab-campaign/1"));
    h5::attr(root, "campaign", campaign_toml);
    auto group = file.createGroup("runs");
    for (const auto& run : runs) {
      auto g = group.createGroup(run.name);
      for (const auto& [key, value] : run.numbers) h5::attr(g, key, value);
      for (const auto& [key, value] : run.texts) h5::attr(g, key, value);
      if (!run.series.empty()) {
        auto series = g.createGroup("series");
        write_series(series, run.series);
      }
    }
  } catch (const H5::Exception& error) {
    throw std::runtime_error(path.string() + ": cannot write: " + error.getDetailMsg());
  }
  out.commit();
}

}  // namespace bondlab::dem
