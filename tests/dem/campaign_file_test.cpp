// campaign.h5: what write_campaign_file writes, read_campaign_file gives back.
#include "bondlab/dem/campaign_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "bondlab/common/input_error.hpp"

namespace {

using namespace bondlab::dem;

TEST(CampaignFile, RoundTripsRunsSeriesAndAttributes) {
  const auto path =
      std::filesystem::temp_directory_path() / ("bondlab_campaign_" + std::to_string(::getpid()) + ".h5");
  std::vector<CampaignRunRecord> runs(2);
  runs[0].name = "sigma3-50kPa_rtb-0kN";
  runs[0].numbers = {{"sigma3_Pa", 50e3}, {"rtb_N", 0.0}, {"peak_q_Pa", 26731.25}};
  runs[0].texts = {{"status", "done"}};
  for (int k = 0; k < 5; ++k) {
    SeriesRow row;
    row.step = 100 * k;
    row.axial_strain = 1e-3 * k;
    row.q = 1e3 * k + 0.125;
    row.bonds_broken_shear = k;
    runs[0].series.push_back(row);
  }
  runs[1].name = "sigma3-50kPa_rtb-1kN";
  runs[1].numbers = {{"sigma3_Pa", 50e3}, {"rtb_N", 1e3}};
  runs[1].texts = {{"status", "failed"}, {"reason", "consolidation did not reach equilibrium"}};
  write_campaign_file(path, "format = \"bondlab-campaign/1\"\n", runs);
  std::string toml;
  const auto back = read_campaign_file(path, &toml);
  EXPECT_EQ(toml, "format = \"bondlab-campaign/1\"\n");
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(back[k].name, runs[k].name);
    EXPECT_EQ(back[k].numbers, runs[k].numbers);
    EXPECT_EQ(back[k].texts, runs[k].texts);
    ASSERT_EQ(back[k].series.size(), runs[k].series.size());
  }
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(back[0].series[k].step, runs[0].series[k].step);
    EXPECT_EQ(back[0].series[k].q, runs[0].series[k].q);
    EXPECT_EQ(back[0].series[k].axial_strain, runs[0].series[k].axial_strain);
    EXPECT_EQ(back[0].series[k].bonds_broken_shear, runs[0].series[k].bonds_broken_shear);
  }
  std::filesystem::remove(path);
  std::ofstream(path) << "not hdf5\n";
  EXPECT_THROW((void)read_campaign_file(path), bondlab::InputError);
  std::filesystem::remove(path);
}

}  // namespace
