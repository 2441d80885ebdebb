// bondlab prepare — a DEM sample as in the paper (Section 3.2): grading, multi-layer
// under-compaction, 1D compression; saved to HDF5 for the biaxial tests to share.
#include <iostream>
#include <memory>

#include "bondlab/common/input_error.hpp"
#include "bondlab/common/output_set.hpp"
#include "bondlab/dem/preparation.hpp"
#include "command.hpp"

namespace bondlab::app {
namespace {

struct PrepareOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
};

int run_prepare(const PrepareOptions& options) {
  const auto config = dem::load_config(options.config, options.overrides);
  const std::filesystem::path out(options.out);
  // Checked before the preparation runs (minutes), not when its result is written.
  require_writable_directory(out.has_parent_path() ? out.parent_path() : std::filesystem::path("."), "--out");
  if (std::filesystem::is_directory(out)) throw InputError({"--out", 0, 0}, out.string() + " is a directory");
  std::cout << "bondlab prepare: " << config.n_discs << " discs, " << config.size_classes << " classes "
            << config.d_min * 1e3 << "-" << config.d_max * 1e3 << " mm, width " << config.width * 1e3
            << " mm, target void ratio " << config.void_ratio << ", " << config.layers << " layers\n";
  const auto sample =
      dem::prepare_sample(config, [](const std::string& line) { std::cout << "  " << line << std::endl; });
  dem::write_sample(out, sample);
  const auto& r = sample.report;
  std::cout << "wrote " << out.string() << ": " << sample.state.particles.size() << " discs, height "
            << r.height * 1e3 << " mm, void ratio " << r.void_ratio << ", sigma_y " << r.sigma_y / 1e3
            << " kPa, " << r.steps << " steps in " << r.wall_seconds << " s\n";
  return kExitOk;
}

Command make_prepare_command(CLI::App& parent) {
  auto options = std::make_shared<PrepareOptions>();
  auto* app = parent.add_subcommand("prepare", "Prepare a 2D DEM sample (under-compaction + 1D compression)");
  app->add_option("--config", options->config, "DEM configuration (TOML), e.g. data/dem/paper.toml")
      ->check(CLI::ExistingFile);
  app->add_option("--set", options->overrides,
                  "override a configuration value: section.key=value (repeatable)");
  app->add_option("--out", options->out, "sample file to write (HDF5)")->required();
  return {app, [options] { return run_prepare(*options); }};
}

const bool registered = register_command(40, make_prepare_command);
}  // namespace
}  // namespace bondlab::app
