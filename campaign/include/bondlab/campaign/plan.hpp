#pragma once
// A campaign of biaxial tests (`bondlab campaign`): the campaign file (TOML, format
// "bondlab-campaign/1"; docs/campaign.md) turned into the list of runs, each an ordinary biaxial
// test with its sample, configuration overrides and law.
//
//   format = "bondlab-campaign/1"
//   [sample]                 # either a prepared sample ...
//   file = "sample.h5"
//   [sample]                 # ... or a preparation configuration and the seeds of replicate samples
//   config = "paper.toml"
//   set = ["sample.n_discs=600"]
//   seeds = [1, 2, 3]
//   [run]                    # applied to every run
//   config = "test.toml"     # optional TOML over the sample's configuration
//   set = ["biaxial.max_axial_strain=0.15"]
//   rtb = "1kN"              # R_tb when no axis sets it
//   threads = 1              # OpenMP threads per run (default: 1 with --jobs > 1 or under MPI)
//   effects = { rolling_friction = { k_r = 500, mu_r = 0.05 } }  # effects of the runs' law
//   [analysis]
//   residual_strain_window = 0.02
//   [[axis]]                 # axes, outermost first; key "rtb" or any configuration key
//   key = "sigma3"           # short for biaxial.sigma3; "effects.NAME.PARAM" for an effect's parameter
//   values = ["50kPa", "100kPa", "200kPa"]
//   [[axis]]                 # an axis of points: several keys set together per value
//   name = "candidate"       # its label in run names and its column (value: the point's index)
//   keys = ["rtb", "contact.mu"]
//   values = [["1kN", 0.5], ["1.5kN", 0.45]]
//   [[override]]             # per-run settings where the axis values match
//   when = { rtb = "0kN" }
//   set = ["equilibrium.max_steps=4000000"]
// Relative paths are relative to the campaign file.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bondlab/common/units.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::campaign {

inline constexpr const char* kCampaignFormat = "bondlab-campaign/1";
inline constexpr const char* kLawSamplesFormat = "bondlab-law-samples/1";

struct AxisValue {
  std::string text;  // as written ("50kPa"); for an axis of points, the point's index
  double si = 0.0;   // in SI; for an axis of points, the point's index
  // An axis of points: the value of each of the axis's keys, as written and in SI.
  std::vector<std::string> member_texts;
  std::vector<double> member_si;
};

struct Axis {
  std::string key;     // "rtb" or a configuration key ("biaxial.sigma3")
  std::string label;   // short name used in run names ("sigma3", "rtb", "local_damping")
  std::string column;  // column in campaign.csv, unit in the name ("sigma3_Pa", "rtb_N")
  std::vector<AxisValue> values;
  std::vector<std::string> members;  // an axis of points: the keys each value sets (else empty)
  [[nodiscard]] bool is_points() const { return !members.empty(); }
  [[nodiscard]] bool is_rtb() const { return key == "rtb"; }
  [[nodiscard]] bool is_sigma3() const { return key == "biaxial.sigma3"; }
  // An effect parameter of the runs' law: "effects.NAME.PARAM" (a number in SI, or a choice's name).
  [[nodiscard]] bool is_effect() const { return key.rfind("effects.", 0) == 0; }
};

struct Override {
  std::vector<std::pair<std::size_t, std::size_t>> when;  // (axis, value index) that must all match
  std::vector<std::string> set;
};

struct RunSpec {
  std::size_t index = 0;
  std::string name;                 // directory under DIR/runs
  std::vector<std::size_t> values;  // value index per axis
  std::size_t seed_index = 0;
  std::uint64_t seed = 0;
  std::optional<std::size_t> law_sample;  // index into Plan::law_samples
  std::vector<std::string> overrides;     // [run].set, axis values, matching [[override]]s, --set
  std::optional<double> R_tb;             // from the rtb axis or [run].rtb
  // The effects of the run's law ([run].effects with the effect axes' values): effect -> parameter.
  std::map<std::string, std::map<std::string, double>> effects;
};

struct Plan {
  std::filesystem::path source;
  std::string text;  // the campaign file's content (recorded in campaign.h5)
  // [sample]
  std::filesystem::path sample_file;    // a prepared sample, or empty
  std::filesystem::path sample_config;  // preparation configuration (empty: defaults)
  std::vector<std::string> sample_set;
  std::vector<std::uint64_t> seeds;  // one entry per sample
  // [run]
  std::filesystem::path run_config;
  std::vector<std::string> run_set;
  std::optional<double> run_rtb;
  std::optional<int> threads_per_run;
  std::map<std::string, std::map<std::string, double>> run_effects;  // [run].effects
  double residual_window = 0.02;
  std::vector<Axis> axes;
  std::vector<Override> overrides;
  std::filesystem::path law_samples_file;
  std::vector<contactlaw::LawFile> law_samples;
  std::vector<RunSpec> runs;

  [[nodiscard]] bool prepares_samples() const { return sample_file.empty(); }
  [[nodiscard]] const Axis* axis(const std::string& key) const;
  [[nodiscard]] std::optional<std::size_t> axis_index(const std::string& key) const;
};

// Reads the campaign file; `cli_set` (--set) applies to every run and, but for [biaxial] keys, to the
// preparation of the samples;
// `law_samples` (--law-samples, may be empty) adds one run per law sample. InputError for
// anything malformed, naming the file, line and key.
[[nodiscard]] Plan load_plan(const std::filesystem::path& file, const std::vector<std::string>& cli_set,
                             const std::filesystem::path& law_samples);

// As load_plan, with the campaign file's text given: read as though it were `file`'s (relative
// paths and the locations in error messages are `file`'s).
[[nodiscard]] Plan load_plan_text(const std::filesystem::path& file, std::string text,
                                  const std::vector<std::string>& cli_set,
                                  const std::filesystem::path& law_samples);

// The SI value of configuration key `key` after `key=text` is applied to the defaults (InputError
// for an unknown key or a bad value).
[[nodiscard]] double config_value_si(const std::string& key, const std::string& text);

// The laws of a law-samples file (format "bondlab-law-samples/1": an array of [[law]] tables,
// each a bondlab-law/1 law without its format line).
[[nodiscard]] std::vector<contactlaw::LawFile> read_law_samples(const std::filesystem::path& file);

}  // namespace bondlab::campaign
