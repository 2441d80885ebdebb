#include "checkpoint.hpp"

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "h5.hpp"
#include "h5_seal.hpp"
#include "results_h5.hpp"
#include "state_h5.hpp"

namespace bondlab::dem {

namespace {
constexpr const char* kCheckpointFormat = "bondlab-checkpoint/1";
}  // namespace

void write_checkpoint(const std::filesystem::path& path, const std::string& sig, const EngineState& state,
                      const ProtocolState& ps) {
  // Built in memory and written sealed in one go: a full disk fails once, with its cause.
  h5::write_sealed_file(path, [&](H5::H5File& file) {
    auto root = file.openGroup("/");
    h5::attr(root, "format", std::string(kCheckpointFormat));
    h5::attr(root, "signature", sig);
    h5::attr(root, "stage", static_cast<std::int64_t>(ps.stage));
    h5::attr(root, "next_record", ps.next_record);
    h5::attr(root, "next_snapshot", ps.next_snapshot);
    h5::attr(root, "lateral_mean_velocity_left", ps.lateral_mean_velocity[0]);
    h5::attr(root, "lateral_mean_velocity_right", ps.lateral_mean_velocity[1]);
    h5::attr(root, "interval_sum_sigma_x", ps.interval.sum_sigma_x);
    h5::attr(root, "interval_sum_sigma_y", ps.interval.sum_sigma_y);
    h5::attr(root, "interval_steps", ps.interval.steps);
    h5::attr(root, "interval_start_time", ps.interval.start_time);
    h5::attr(root, "interval_start_height", ps.interval.start_height);
    h5::attr(root, "interval_start_width", ps.interval.start_width);
    const auto& i = ps.info;
    h5::attr(root, "H0", i.H0);
    h5::attr(root, "W0", i.W0);
    h5::attr(root, "A0", i.A0);
    h5::attr(root, "bonds_formed", i.bonds_formed);
    h5::attr(root, "consolidation_steps", i.consolidation_steps);
    h5::attr(root, "shear_start_step", i.shear_start_step);
    auto group = file.createGroup("state");
    write_state(group, state);
    auto series = file.createGroup("series");
    write_series(series, ps.series);
    auto snaps = file.createGroup("snapshots");
    h5::attr(snaps, "count", static_cast<std::int64_t>(ps.snapshots.size()));
    for (std::size_t k = 0; k < ps.snapshots.size(); ++k) {
      auto g = snaps.createGroup(std::to_string(k));
      write_snapshot(g, ps.snapshots[k], false);
    }
  });
}

EngineState read_checkpoint(const std::filesystem::path& path, const std::string& sig, ProtocolState& ps) {
  const SourceLocation where{path.string(), 0, 0};
  h5::verify_seal(path, "checkpoint");
  H5::Exception::dontPrint();
  try {
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    const auto root = file.openGroup("/");
    if (h5::read_string(root, "format") != kCheckpointFormat)
      throw InputError(where, "not a bondlab checkpoint");
    if (h5::read_string(root, "signature") != sig) {
      throw InputError(where,
                       "checkpoint belongs to another test (sample, configuration or law differ); "
                       "remove it or run without --resume");
    }
    ps.stage = static_cast<int>(h5::read_int(root, "stage"));
    ps.next_record = h5::read_double(root, "next_record");
    ps.next_snapshot = h5::read_double(root, "next_snapshot");
    ps.lateral_mean_velocity[0] = h5::read_double(root, "lateral_mean_velocity_left");
    ps.lateral_mean_velocity[1] = h5::read_double(root, "lateral_mean_velocity_right");
    ps.interval.sum_sigma_x = h5::read_double(root, "interval_sum_sigma_x");
    ps.interval.sum_sigma_y = h5::read_double(root, "interval_sum_sigma_y");
    ps.interval.steps = h5::read_int(root, "interval_steps");
    ps.interval.start_time = h5::read_double(root, "interval_start_time");
    ps.interval.start_height = h5::read_double(root, "interval_start_height");
    ps.interval.start_width = h5::read_double(root, "interval_start_width");
    ps.info.H0 = h5::read_double(root, "H0");
    ps.info.W0 = h5::read_double(root, "W0");
    ps.info.A0 = h5::read_double(root, "A0");
    ps.info.bonds_formed = h5::read_int(root, "bonds_formed");
    ps.info.consolidation_steps = h5::read_int(root, "consolidation_steps");
    ps.info.shear_start_step = h5::read_int(root, "shear_start_step");
    ps.series = read_series(file.openGroup("series"));
    const auto snaps = file.openGroup("snapshots");
    const auto count = h5::read_int(snaps, "count");
    for (std::int64_t k = 0; k < count; ++k)
      ps.snapshots.push_back(read_snapshot(snaps.openGroup(std::to_string(k))));
    return read_state(file.openGroup("state"));
  } catch (const H5::Exception& error) {
    throw InputError(where, "unreadable checkpoint: " + error.getDetailMsg());
  }
}

}  // namespace bondlab::dem
