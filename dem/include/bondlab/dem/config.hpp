#pragma once
// The DEM configuration (TOML): sample, preparation, contact, engine, equilibrium and biaxial
// sections. Every key has a default taken from the paper (bondlab::paper) or documented in
// docs/dem.md; a value is a number in SI or a string with its unit ("7.6mm", "12.5kPa").
// `--set section.key=value` overrides any key. Unknown keys, wrong types and bad units are
// InputErrors naming the file, line and key.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace bondlab::dem {

struct Config {
  // [sample] — paper Section 3.2
  int n_discs = 0;
  int size_classes = 0;
  double d_min = 0, d_max = 0, d50 = 0, C_u = 0;  // [m], [-]
  double density = 0;                             // ρ [kg/m³]
  double width = 0;                               // [m]; the height follows from n, grading, e
  double thickness = 0;                           // [m]
  double void_ratio = 0;                          // planar void ratio after under-compaction
  std::uint64_t seed = 0;
  // [preparation]
  int layers = 0;
  double under_compaction = 0;      // U of the bottom layer (Jiang et al. 2003), linear to 0 at the top
  double compaction_rate = 0;       // wall strain rate while compacting a layer [1/s]
  double pressure = 0;              // 1D compression pressure [Pa]
  double bond_gap_tolerance = 0;    // a gap <= tolerance·d_min counts as a contact when bonding
  double friction = 0;              // μ between discs during preparation (negative: contact.mu)
  double void_ratio_tolerance = 0;  // calibrate the 1D-compression friction to e ± this (0: off)
  // Discs held from rotating while the sample is made (docs/dem.md, preparation): 0 never, 1 during
  // the 1D compression, 2 during the under-compaction and the 1D compression. The tests always rotate.
  int fixed_rotation = 0;
  // [contact] — Table 1
  double k_n = 0, k_s = 0, mu = 0;  // [N/m], [N/m], [-]
  double wall_k_n = 0;              // [N/m]; 0: k_n
  // [dem]
  double time_step = 0;  // [s]; 0: safety · critical
  double time_step_safety = 0;
  double skin = 0;  // [m]
  double local_damping = 0, contact_damping = 0;
  int damp_fluctuation = 1;  // 1: local damping on the velocity about the walls' affine field; 0: absolute
  int threads = 0;           // 0: OpenMP default
  // [equilibrium]
  double unbalanced_force_ratio = 0;  // equilibrium when below this ...
  double stress_tolerance = 0;        // ... and every servo-held wall within this relative error
  std::int64_t max_steps = 0;         // per stage
  // [biaxial] — paper Section 3.3
  double sigma3 = 0;  // [Pa]
  double max_axial_strain = 0;
  double inertial_number = 0;      // target I = ε̇ d50 √(ρ/σ3) when strain_rate is 0
  double max_inertial_number = 0;  // refused above (nominal); quasi-static limit of the measured median
  double max_unbalanced_force_ratio = 0;  // quasi-static limit of the median while shearing
  double strain_rate = 0;                 // [1/s]; 0: from inertial_number
  double servo_alpha = 0;
  double servo_integral = 0;          // κ (0: proportional servo as PFC/YADE)
  double servo_max_speed = 0;         // [m/s]
  double record_every = 0;            // axial strain between time-series records
  double snapshot_every = 0;          // axial strain between snapshots
  std::int64_t checkpoint_every = 0;  // steps between checkpoints (0: none)
};

// The defaults (the paper's sample and Table 1).
[[nodiscard]] Config default_config();
// Reads a TOML file (empty path: defaults only), then applies `overrides` ("key=value").
[[nodiscard]] Config load_config(const std::filesystem::path& path,
                                 const std::vector<std::string>& overrides);
// The same on top of `base` instead of the defaults (a test's settings over its sample's).
[[nodiscard]] Config load_config(const Config& base, const std::filesystem::path& path,
                                 const std::vector<std::string>& overrides);
// The configuration of a test on a prepared sample: the sample's [sample], [preparation] and [contact]
// sections (what the sample is made of) with today's defaults of [dem], [equilibrium] and [biaxial]
// (how it is tested), so that a sample prepared by an older version is tested with the current,
// converged protocol. --config and --set go on top.
[[nodiscard]] Config test_config(const Config& sample_config);
// Applies one "section.key=value" override.
void apply_override(Config& config, const std::string& assignment);
// A key or value of an override as apply_override reads it: without surrounding blanks.
[[nodiscard]] std::string without_blanks(std::string_view text);
// All keys with their SI values as TOML (recorded in every output file).
[[nodiscard]] std::string to_toml(const Config& config);
// Key names, for documentation and error messages.
[[nodiscard]] std::vector<std::string> config_keys();
// Parses TOML text produced by to_toml (or any config) into a Config, starting from defaults.
[[nodiscard]] Config parse_config(const std::string& text, const std::string& source_name);

}  // namespace bondlab::dem
