// End to end: bondlab campaign — every collected output, rerun skips finished runs, resume after
// a killed run (with --jobs 2), a failed run reported and skipped, bad input, and mpirun -n 2
// giving the same campaign.csv as one process.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_logged.hpp"
#include "bondlab/dem/campaign_file.hpp"

namespace {

namespace fs = std::filesystem;

// One directory per test process (CTest runs the cases as separate processes, several at once).
const fs::path kWork =
    fs::path(BONDLAB_BINARY_DIR) / "tests" / "dem" / ("campaign_work." + std::to_string(::getpid()));

using bondlab::testing::Outcome;

Outcome shell(const std::string& command_line) {
  return bondlab::testing::run_logged("OMP_NUM_THREADS=1 " + command_line, kWork / "log.txt");
}

Outcome bondlab(const std::string& arguments) {
  return shell(std::string(BONDLAB_EXECUTABLE) + " " + arguments);
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

using Table = std::vector<std::vector<std::string>>;  // header row first

Table read_csv(const fs::path& p) {
  Table table;
  std::istringstream in(read(p));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted) {
        cells.push_back(cell);
        cell.clear();
      } else
        cell += c;
    }
    cells.push_back(cell);
    table.push_back(cells);
  }
  return table;
}

std::size_t column(const Table& t, const std::string& name) {
  for (std::size_t k = 0; k < t.front().size(); ++k)
    if (t.front()[k] == name) return k;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// campaign.csv without the wall time (the only column that depends on how the runs were scheduled).
std::string without_wall_time(const fs::path& p) {
  const auto t = read_csv(p);
  const auto wall = column(t, "wall_time_s");
  std::string out;
  for (const auto& row : t) {
    for (std::size_t k = 0; k < row.size(); ++k)
      if (k != wall) out += row[k] + "|";
    out += "\n";
  }
  return out;
}

// 200 discs prepared by the campaign itself, 2 x 2 (sigma3 x R_tb), 2 % axial strain.
std::string campaign_file(const std::string& name, const std::string& extra = "") {
  const fs::path path = kWork / (name + ".toml");
  std::ofstream(path)
      << "format = \"bondlab-campaign/1\"\n"
         "[sample]\nconfig = \""
      << BONDLAB_SOURCE_DIR
      << "/data/dem/paper.toml\"\n"
         "set = [\"sample.n_discs=200\", \"sample.width=0.08\", \"preparation.layers=2\"]\n"
         "seeds = [3]\n"
         "[run]\nset = [\"biaxial.max_axial_strain=0.02\", \"biaxial.checkpoint_every=1000\", "
         "\"biaxial.snapshot_every=0.01\"]\n"
         "[analysis]\nresidual_strain_window = 0.005\n"
      << extra;
  return path.string();
}

const std::string kAxes =
    "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"100kPa\"]\n[[axis]]\nkey = \"rtb\"\nvalues = "
    "[\"0kN\", "
    "\"1kN\"]\n";

class CampaignCli : public bondlab::testing::WorkDirectorySuite<kWork> {};

TEST_F(CampaignCli, CollectsEveryOutputResumesAfterAKillAndMatchesUnderMpi) {
  const std::string config = campaign_file("paper_small", kAxes);
  const fs::path ref = kWork / "reference";
  auto o = bondlab("campaign --config " + config + " --out " + ref.string() + " --no-progress");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("4 runs (biaxial.sigma3 2 x rtb 2); 0 finished before, 4 to run"), std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("T1"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("T6"), std::string::npos) << o.out;
  // The campaign directory is marked complete last, listing what it collected.
  const auto marker = read(ref / ".bondlab-complete");
  for (const char* file : {"\"campaign.csv\"", "\"trends.json\"", "\"campaign.h5\"", "\"runs\""})
    EXPECT_NE(marker.find(file), std::string::npos) << marker;

  // campaign.csv: one row per run, axis values in SI with units in the names, the scalars.
  const auto table = read_csv(ref / "campaign.csv");
  ASSERT_EQ(table.size(), 5u);
  for (const char* name :
       {"sigma3_Pa", "rtb_N", "seed", "peak_q_Pa", "axial_strain_at_peak", "residual_q_Pa",
        "min_volumetric_strain", "final_volumetric_strain", "bonds_broken_fraction", "wall_time_s", "status"})
    (void)column(table, name);
  const std::vector<std::pair<std::string, std::string>> expected{
      {"50000", "0"}, {"50000", "1000"}, {"100000", "0"}, {"100000", "1000"}};
  for (std::size_t r = 1; r < table.size(); ++r) {
    const auto& row = table[r];
    EXPECT_EQ(row[column(table, "sigma3_Pa")], expected[r - 1].first);
    EXPECT_EQ(row[column(table, "rtb_N")], expected[r - 1].second);
    EXPECT_EQ(row[column(table, "seed")], "3");
    EXPECT_EQ(row[column(table, "status")], "done");
    const double peak = std::stod(row[column(table, "peak_q_Pa")]);
    const double residual = std::stod(row[column(table, "residual_q_Pa")]);
    const double broken = std::stod(row[column(table, "bonds_broken_fraction")]);
    EXPECT_GT(peak, 0.0);
    EXPECT_LE(residual, peak * (1 + 1e-12));
    EXPECT_GE(broken, 0.0);
    EXPECT_LE(broken, 1.0);
    if (expected[r - 1].second == "0") {
      EXPECT_EQ(broken, 0.0);
    }
    // The peak is that of the run's own summary.json (the smoothed curve's, docs/dem.md), below or at
    // the largest q of its series.csv, which is an ordinary biaxial output.
    const fs::path dir = ref / "runs" / row[column(table, "name")];
    for (const char* file : {"results.h5", "results.xdmf", "series.csv", "summary.json", "campaign_run.json"})
      EXPECT_TRUE(fs::exists(dir / file)) << dir / file;
    EXPECT_FALSE(fs::exists(dir / "checkpoint.h5"));
    const auto series = read_csv(dir / "series.csv");
    double series_peak = 0.0;
    for (std::size_t k = 1; k < series.size(); ++k)
      series_peak = std::max(series_peak, std::stod(series[k][column(series, "q_Pa")]));
    EXPECT_LE(peak, series_peak * (1 + 1e-8));
    EXPECT_GT(peak, 0.8 * series_peak);
    const auto summary = nlohmann::json::parse(read(dir / "summary.json"));
    EXPECT_NEAR(summary.at("peak_q_Pa").get<double>(), peak, 1e-8 * peak);
    EXPECT_NEAR(summary.at("raw_peak_q_Pa").get<double>(), series_peak, 1e-8 * series_peak);
  }
  // Bonds make the sample stronger at both confining stresses.
  EXPECT_GT(std::stod(table[2][column(table, "peak_q_Pa")]), std::stod(table[1][column(table, "peak_q_Pa")]));
  EXPECT_GT(std::stod(table[4][column(table, "peak_q_Pa")]), std::stod(table[3][column(table, "peak_q_Pa")]));

  // envelopes.csv: per R_tb, peak and residual; two sigma3 values: a line, no interval.
  const auto envelopes = read_csv(ref / "envelopes.csv");
  ASSERT_EQ(envelopes.size(), 5u);
  for (std::size_t r = 1; r < envelopes.size(); ++r) {
    const auto& row = envelopes[r];
    EXPECT_EQ(row[column(envelopes, "points")], "2");
    const double phi = std::stod(row[column(envelopes, "phi_deg")]);
    EXPECT_GT(phi, 0.0);
    EXPECT_LT(phi, 90.0);
    EXPECT_FALSE(row[column(envelopes, "c_Pa")].empty());
    EXPECT_TRUE(row[column(envelopes, "c_low_Pa")].empty());
    EXPECT_NE(row[column(envelopes, "note")].find("no interval"), std::string::npos);
  }
  EXPECT_EQ(envelopes[1][column(envelopes, "strength")], "peak");
  EXPECT_EQ(envelopes[2][column(envelopes, "strength")], "residual");

  // trends.json: the six findings, each with its numbers, tolerance and a verdict.
  const auto trends = nlohmann::json::parse(read(ref / "trends.json"));
  ASSERT_EQ(trends.at("trends").size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const auto& t = trends["trends"][k];
    EXPECT_EQ(t.at("id"), "T" + std::to_string(k + 1));
    EXPECT_FALSE(t.at("tolerance").get<std::string>().empty());
    EXPECT_TRUE(t.at("pass").is_boolean()) << t.dump();
    EXPECT_FALSE(t.at("numbers").empty()) << t.dump();
    // A failed trend says which comparisons failed; a passed one lists none.
    EXPECT_EQ(t.at("failed_checks").empty(), t.at("pass").get<bool>()) << t.dump();
  }
  // T3 rests on the peak strengths of campaign.csv.
  const auto& t3 = trends["trends"][2]["numbers"];
  EXPECT_NEAR(t3[0]["peak_q_Pa"].get<double>(), std::stod(table[1][column(table, "peak_q_Pa")]), 1e-3);

  // campaign.h5 holds every series; figures.
  std::string recorded_toml;
  const auto h5 = bondlab::dem::read_campaign_file(ref / "campaign.h5", &recorded_toml);
  EXPECT_EQ(recorded_toml, read(config));
  ASSERT_EQ(h5.size(), 4u);
  for (const auto& run : h5) {
    std::size_t r = 1;
    while (r < table.size() && table[r][1] != run.name) ++r;
    ASSERT_LT(r, table.size()) << run.name;
    EXPECT_EQ(run.texts.at("status"), "done");
    const double peak = std::stod(table[r][column(table, "peak_q_Pa")]);  // 10 significant digits
    EXPECT_NEAR(run.numbers.at("peak_q_Pa"), peak, 1e-9 * peak);
    EXPECT_EQ(run.numbers.at("sigma3_Pa"), std::stod(table[r][column(table, "sigma3_Pa")]));
    EXPECT_EQ(run.series.size() + 1, read_csv(ref / "runs" / run.name / "series.csv").size());
  }
  if (shell("command -v gnuplot").status == 0) {
    for (const char* figure :
         {"q_axial_strain.png", "volumetric_axial_strain.png", "envelopes.png", "strength_parameters.png"})
      EXPECT_GT(fs::file_size(ref / "figures" / figure), 1000u) << figure;
  }

  // Rerunning into the same directory skips every finished run and writes the same table.
  const std::string reference_csv = read(ref / "campaign.csv");
  o = bondlab("campaign --config " + config + " --out " + ref.string() + " --no-progress --no-plots");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("4 finished before, 0 to run"), std::string::npos) << o.out;
  EXPECT_EQ(read(ref / "campaign.csv"), reference_csv);

  // Laboratory curves: here the 50 kPa unbonded run's own series (q in kPa), so that its rmse is
  // rounding only while the bonded run's is not; a malformed file is bad input.
  {
    const auto own = read_csv(ref / "runs" / table[1][1] / "series.csv");
    const fs::path lab = kWork / "lab.csv";
    std::ofstream csv(lab);
    csv << "sigma3_kPa,axial_strain,q_kPa,volumetric_strain\n";
    for (std::size_t k = 1; k < own.size(); ++k)
      csv << "50," << own[k][column(own, "axial_strain")] << ","
          << std::stod(own[k][column(own, "q_Pa")]) / 1e3 << "," << own[k][column(own, "volumetric_strain")]
          << "\n";
    csv.close();
    o = bondlab("campaign --config " + config + " --out " + ref.string() + " --no-progress --measured " +
                lab.string());
    ASSERT_EQ(o.status, 0) << o.out;
    const auto comparison = read_csv(ref / "measured_comparison.csv");
    ASSERT_EQ(comparison.size(), 1u + 2 * 5);  // two runs at 50 kPa x (4 segments + all)
    for (std::size_t r = 1; r < comparison.size(); ++r) {
      const auto& row = comparison[r];
      if (row[column(comparison, "segment")] != "all") continue;
      EXPECT_EQ(row[column(comparison, "points")], std::to_string(own.size() - 1));
      const double rmse = std::stod(row[column(comparison, "rmse_q_Pa")]);
      if (row[0] == table[1][1])
        EXPECT_LT(rmse, 1.0) << "its own curve";
      else
        EXPECT_GT(rmse, 1000.0);
    }
    std::ofstream(kWork / "bad_lab.csv")
        << "sigma3_Pa,axial_strain,q_Pa,volumetric_strain\n50000,0.01,abc,0\n";
    o = bondlab("campaign --config " + config + " --out " + ref.string() + " --no-progress --measured " +
                (kWork / "bad_lab.csv").string());
    EXPECT_EQ(o.status, 2) << o.out;
    EXPECT_NE(o.out.find("bad_lab.csv:2:12"), std::string::npos) << o.out;
  }

  // Killed during run 1 (between two checkpoints, while shearing): run 0 is finished, run 1 has a
  // checkpoint; the rerun (two jobs) resumes it and gives the same campaign.
  const auto series1 = read_csv(ref / "runs" / table[2][1] / "series.csv");
  const long long first = std::stoll(series1[1][0]), last = std::stoll(series1.back()[0]);
  long long kill = (first + last) / 2;
  if (kill % 1000 == 0) ++kill;
  ASSERT_GT(kill - first, 1000) << "the kill must come after a checkpoint";
  const fs::path killed = kWork / "killed";
  o = bondlab("campaign --config " + config + " --out " + killed.string() +
              " --no-progress --no-plots --kill-run 1 --kill-at-step " + std::to_string(kill));
  EXPECT_EQ(o.status, 128 + SIGKILL) << o.out;
  EXPECT_TRUE(fs::exists(killed / "runs" / table[1][1] / "campaign_run.json"));
  EXPECT_TRUE(fs::exists(killed / "runs" / table[2][1] / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(killed / "runs" / table[2][1] / "campaign_run.json"));
  EXPECT_FALSE(fs::exists(killed / "campaign.csv"));
  o = bondlab("campaign --config " + config + " --out " + killed.string() +
              " --no-progress --no-plots --resume --jobs 2");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("1 finished before, 3 to run with 2 jobs, 1 thread(s) per run"), std::string::npos)
      << o.out;
  EXPECT_EQ(without_wall_time(killed / "campaign.csv"), without_wall_time(ref / "campaign.csv"));
  EXPECT_EQ(read(killed / "runs" / table[2][1] / "series.csv"),
            read(ref / "runs" / table[2][1] / "series.csv"));
  EXPECT_TRUE(nlohmann::json::parse(read(killed / "runs" / table[2][1] / "campaign_run.json")).at("resumed"));

  // A campaign whose settings changed is refused instead of mixing old and new runs.
  o = bondlab("campaign --config " + config + " --out " + killed.string() +
              " --no-progress --no-plots --set biaxial.servo_alpha=0.4");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("other settings"), std::string::npos) << o.out;

#ifdef BONDLAB_MPIEXEC
  const fs::path mpi = kWork / "mpi";
  o = shell(std::string("OMPI_MCA_rmaps_base_oversubscribe=1 ") + BONDLAB_MPIEXEC +
            " --allow-run-as-root --oversubscribe -n 2 " + BONDLAB_EXECUTABLE + " campaign --config " +
            config + " --out " + mpi.string() + " --no-progress --no-plots");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("on 2 MPI ranks"), std::string::npos) << o.out;
  EXPECT_EQ(without_wall_time(mpi / "campaign.csv"), without_wall_time(ref / "campaign.csv"));
  EXPECT_EQ(read(mpi / "envelopes.csv"), read(ref / "envelopes.csv"));
#else
  GTEST_SKIP() << "bondlab was built without MPI (install libopenmpi-dev openmpi-bin): the mpirun -n 2 "
                  "comparison was not run";
#endif
}

TEST_F(CampaignCli, AFailedRunIsReportedAndTheOthersAreCollected) {
  // The 50 kPa run may not take the steps it needs to consolidate: it fails, the 100 kPa run goes on.
  const std::string config =
      campaign_file("failing",
                    "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"100kPa\"]\n"
                    "[[override]]\nwhen = { sigma3 = \"50kPa\" }\nset = [\"equilibrium.max_steps=100\"]\n");
  std::ofstream(config, std::ios::app) << "";
  {  // R_tb for every run from [run]
    std::string text = read(config);
    text.replace(text.find("[run]\n"), 6, "[run]\nrtb = \"1kN\"\n");
    std::ofstream(config) << text;
  }
  const fs::path out = kWork / "failing";
  auto o = bondlab("campaign --config " + config + " --out " + out.string() + " --no-plots --no-progress");
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_NE(o.out.find("FAILED"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("consolidation did not reach equilibrium"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("1 of 2 runs failed"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(out / ".bondlab-complete"));  // a campaign with a failed run is not complete
  const auto table = read_csv(out / "campaign.csv");
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[1][column(table, "status")], "failed");
  EXPECT_NE(table[1][column(table, "reason")].find("equilibrium"), std::string::npos);
  EXPECT_TRUE(table[1][column(table, "peak_q_Pa")].empty());
  EXPECT_EQ(table[2][column(table, "status")], "done");
  EXPECT_GT(std::stod(table[2][column(table, "peak_q_Pa")]), 0.0);
  const auto envelopes = read_csv(out / "envelopes.csv");
  ASSERT_EQ(envelopes.size(), 3u);
  EXPECT_NE(envelopes[1][column(envelopes, "note")].find("fewer than two"), std::string::npos);
  const auto trends = nlohmann::json::parse(read(out / "trends.json"));
  EXPECT_TRUE(trends["trends"][0]["pass"].is_null());
  // --only runs one run and collects nothing; a failed run is retried.
  o = bondlab("campaign --config " + config + " --out " + out.string() +
              " --no-plots --no-progress --only 0");
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_NE(o.out.find("run 0 (sigma3-50kPa): failed"), std::string::npos) << o.out;

  // A campaign on a prepared sample file (here the one this campaign prepared); the seed recorded is
  // the sample's.
  const fs::path on_file = kWork / "on_file.toml";
  std::ofstream(on_file)
      << "format = \"bondlab-campaign/1\"\n[sample]\nfile = \"failing/samples/seed-3.h5\"\n"
         "[run]\nrtb = \"1kN\"\nset = [\"biaxial.max_axial_strain=0.005\"]\n"
         "[[axis]]\nkey = \"sigma3\"\nvalues = [\"100kPa\"]\n";
  o = bondlab("campaign --config " + on_file.string() + " --out " + (kWork / "on_file").string() +
              " --no-plots --no-progress");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto one = read_csv(kWork / "on_file" / "campaign.csv");
  ASSERT_EQ(one.size(), 2u);
  EXPECT_EQ(one[1][column(one, "seed")], "3");
  EXPECT_EQ(one[1][column(one, "status")], "done");
  EXPECT_FALSE(fs::exists(kWork / "on_file" / "samples"));
}

double number_at(const Table& t, std::size_t row, const std::string& name) {
  return std::stod(t[row][column(t, name)]);
}

TEST_F(CampaignCli, ReplicateSamplesAndLawSamplesGiveMeansAndSpreads) {
  const std::string sigma3 = "[[axis]]\nkey = \"sigma3\"\nvalues = [\"50kPa\", \"100kPa\"]\n";
  // Two replicate samples (seeds 3 and 4), R_tb = 1 kN for every run.
  std::string config = campaign_file("replicates", sigma3);
  {
    std::string text = read(config);
    text.replace(text.find("seeds = [3]"), 11, "seeds = [3, 4]");
    text.replace(text.find("[run]\n"), 6, "[run]\nrtb = \"1kN\"\n");
    std::ofstream(config) << text;
  }
  const fs::path out = kWork / "replicates";
  auto o = bondlab("campaign --config " + config + " --out " + out.string() +
                   " --no-progress --no-plots --jobs 2");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_TRUE(fs::exists(out / "samples" / "seed-3.h5"));
  EXPECT_TRUE(fs::exists(out / "samples" / "seed-4.h5"));
  const auto runs = read_csv(out / "campaign.csv");
  ASSERT_EQ(runs.size(), 5u);
  EXPECT_EQ(runs[1][column(runs, "name")], "sigma3-50kPa_seed-3");
  EXPECT_EQ(runs[3][column(runs, "name")], "sigma3-50kPa_seed-4");
  EXPECT_NE(runs[1][column(runs, "peak_q_Pa")], runs[3][column(runs, "peak_q_Pa")]);  // other samples
  const auto replicates = read_csv(out / "campaign_replicates.csv");
  ASSERT_EQ(replicates.size(), 3u);
  EXPECT_EQ(replicates[1][column(replicates, "replicates")], "2");
  const double a = number_at(runs, 1, "peak_q_Pa"), b = number_at(runs, 3, "peak_q_Pa");
  EXPECT_NEAR(number_at(replicates, 1, "peak_q_Pa_mean"), 0.5 * (a + b), 1e-6 * a);
  EXPECT_NEAR(number_at(replicates, 1, "peak_q_Pa_sd"), std::fabs(a - b) / std::sqrt(2.0), 1e-6 * a);
  const auto envelopes = read_csv(out / "envelopes.csv");
  ASSERT_EQ(envelopes.size(), 5u);  // 2 seeds x (peak, residual)
  const auto spread = read_csv(out / "envelopes_replicates.csv");
  ASSERT_EQ(spread.size(), 3u);
  EXPECT_EQ(spread[1][column(spread, "strength")], "peak");
  EXPECT_NEAR(number_at(spread, 1, "c_mean_Pa"),
              0.5 * (number_at(envelopes, 1, "c_Pa") + number_at(envelopes, 3, "c_Pa")),
              1e-6 * std::fabs(number_at(envelopes, 1, "c_Pa")) + 1e-9);

  // Two law samples (bootstrap laws of a rod calibration): each runs every test.
  const fs::path laws = kWork / "laws.toml";
  std::ofstream(laws) << "format = \"bondlab-law-samples/1\"\n";
  for (const char* R_s0 : {"3500.0", "2600.0"})
    std::ofstream(laws, std::ios::app)
        << "[[law]]\nname = \"bootstrap\"\n[law.parameters]\nk_t_N_per_m = 8.0e7\n"
           "k_c_N_per_m = 2.1e8\nk_s_N_per_m = 6.0e7\nR_tb_N = 2100.0\nR_cb_N = inf\n"
           "R_s0_N = "
        << R_s0 << "\nm = 1.0\nn = 0.216\nmu = 0.2\n";
  config = campaign_file("law_samples", sigma3);
  {
    std::string text = read(config);
    text.replace(text.find("[run]\n"), 6, "[run]\nrtb = \"1kN\"\n");
    std::ofstream(config) << text;
  }
  const fs::path out_laws = kWork / "law_samples";
  o = bondlab("campaign --config " + config + " --out " + out_laws.string() + " --law-samples " +
              laws.string() + " --no-progress --no-plots");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("2 law samples"), std::string::npos) << o.out;
  const auto law_runs = read_csv(out_laws / "campaign.csv");
  ASSERT_EQ(law_runs.size(), 5u);
  EXPECT_EQ(law_runs[3][column(law_runs, "law_sample")], "1");
  const auto summary = nlohmann::json::parse(read(out_laws / "runs" / law_runs[3][1] / "summary.json"));
  EXPECT_NE(summary.at("law_origin").get<std::string>().find("law sample 1"), std::string::npos);
  EXPECT_NE(summary.at("law").get<std::string>().find("R_s0_N = 1238.09"), std::string::npos)  // 2600/2100 kN
      << summary.at("law");
  const auto law_spread = read_csv(out_laws / "envelopes_replicates.csv");
  ASSERT_EQ(law_spread.size(), 3u);
  EXPECT_EQ(law_spread[1][column(law_spread, "replicates")], "2");
  EXPECT_GT(number_at(law_spread, 1, "c_sd_Pa"), 0.0);  // a weaker shear envelope, another cohesion
}

TEST_F(CampaignCli, BadInputIsNamedWithExitCodeTwo) {
  const fs::path out = kWork / "never";
  auto o = bondlab("campaign --config " + campaign_file("unknown_key", "colour = \"red\"\n" + kAxes) +
                   " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("unknown_key.toml:10"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("colour"), std::string::npos) << o.out;
  o = bondlab("campaign --config " +
              campaign_file("bad_axis2", "[[axis]]\nkey = \"dem.colour\"\nvalues = [1]\n") + " --out " +
              out.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("dem.colour"), std::string::npos) << o.out;
  o = bondlab("campaign --config " +
              campaign_file("bad_unit",
                            "[[axis]]\nkey = \"sigma3\"\nvalues = [\"5kN\"]\n"
                            "[[axis]]\nkey = \"rtb\"\nvalues = [0]\n") +
              " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("bad_unit.toml:12"), std::string::npos) << o.out;
  o = bondlab("campaign --config " +
              campaign_file("no_rtb", "[[axis]]\nkey = \"sigma3\"\nvalues = [\"5kPa\"]\n") + " --out " +
              out.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("no R_tb"), std::string::npos) << o.out;
  o = bondlab("campaign --config " + campaign_file("only", kAxes) + " --out " + out.string() + " --only 4");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("runs 0..3"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(out / "campaign.csv"));
}

}  // namespace
