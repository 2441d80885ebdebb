#pragma once
// HDF5 files of a campaign of biaxial tests: reading the time series back from one test's
// results.h5, and writing campaign.h5 (attribute format = "bondlab-campaign/1"), which holds every
// test's series under /runs/<name>/series/<column> (the columns of series.csv) with the test's
// axis values and scalars as attributes of /runs/<name>. Written atomically.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::dem {

// The /series of a results.h5 written by write_results. std::runtime_error naming the file when
// it cannot be read.
[[nodiscard]] std::vector<SeriesRow> read_result_series(const std::filesystem::path& results_h5);

struct CampaignRunRecord {
  std::string name;
  std::map<std::string, double> numbers;     // axis values (SI, unit in the name) and scalars
  std::map<std::string, std::string> texts;  // status, failure reason, law origin, ...
  std::vector<SeriesRow> series;             // empty for a failed run
};

void write_campaign_file(const std::filesystem::path& path, const std::string& campaign_toml,
                         const std::vector<CampaignRunRecord>& runs);

// Reads campaign.h5 back (runs in name order). InputError naming the file when it is not one.
[[nodiscard]] std::vector<CampaignRunRecord> read_campaign_file(const std::filesystem::path& path,
                                                                std::string* campaign_toml = nullptr);

}  // namespace bondlab::dem
