#include "bondlab/dem/campaign_file.hpp"

#include <stdexcept>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "h5.hpp"
#include "h5_seal.hpp"
#include "results_h5.hpp"

namespace bondlab::dem {

std::vector<SeriesRow> read_result_series(const std::filesystem::path& results_h5) {
  H5::Exception::dontPrint();
  try {
    h5::verify_seal(results_h5, "results");
  } catch (const InputError& error) {
    throw std::runtime_error(error.what());
  }
  try {
    const H5::H5File file(results_h5.string(), H5F_ACC_RDONLY);
    return read_series(file.openGroup("series"));
  } catch (const H5::Exception& error) {
    throw std::runtime_error(results_h5.string() + ": cannot read the series: " + error.getDetailMsg());
  }
}

void write_campaign_file(const std::filesystem::path& path, const std::string& campaign_toml,
                         const std::vector<CampaignRunRecord>& runs) {
  try {
    h5::write_sealed_file(path, [&](H5::H5File& file) {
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
    });
  } catch (const H5::Exception& error) {
    throw std::runtime_error(path.string() + ": cannot write: " + error.getDetailMsg());
  }
}

std::vector<CampaignRunRecord> read_campaign_file(const std::filesystem::path& path,
                                                  std::string* campaign_toml) {
  const SourceLocation where{path.string(), 0, 0};
  H5::Exception::dontPrint();
  if (!std::filesystem::exists(path)) throw InputError(where, "does not exist");
  h5::verify_seal(path, "campaign");
  try {
    const H5::H5File file(path.string(), H5F_ACC_RDONLY);
    const auto root = file.openGroup("/");
    if (!root.attrExists("format") || h5::read_string(root, "format") != "bondlab-campaign/1")
      throw InputError(where, "not a bondlab campaign file");
    if (campaign_toml != nullptr) *campaign_toml = h5::read_string(root, "campaign");
    std::vector<CampaignRunRecord> runs;
    const auto group = file.openGroup("runs");
    for (hsize_t k = 0; k < group.getNumObjs(); ++k) {
      CampaignRunRecord run;
      run.name = group.getObjnameByIdx(k);
      const auto g = group.openGroup(run.name);
      for (int a = 0; a < g.getNumAttrs(); ++a) {
        const auto attribute = g.openAttribute(static_cast<unsigned>(a));
        const std::string name = attribute.getName();
        if (attribute.getTypeClass() == H5T_STRING)
          run.texts[name] = h5::read_string(g, name);
        else
          run.numbers[name] = h5::read_double(g, name);
      }
      if (g.nameExists("series")) run.series = read_series(g.openGroup("series"));
      runs.push_back(std::move(run));
    }
    return runs;
  } catch (const H5::Exception& error) {
    throw InputError(where, "unreadable campaign file: " + error.getDetailMsg());
  }
}

}  // namespace bondlab::dem
