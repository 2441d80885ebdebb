// dem's writers and readers by content: the configuration with every key set to a value other than
// its default, compared field by field; the engine state of sample files and checkpoints and the
// protocol state of checkpoints, every field written and read back; and a biaxial run's results.h5,
// results.xdmf and series.csv read with HDF5's own API and a plain text scan (what ParaView, h5py
// and a spreadsheet see), compared with the run that wrote them.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/biaxial.hpp"
#include "bondlab/dem/config.hpp"
#include "bondlab/dem/preparation.hpp"
#include "bondlab/dem/results.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/setup.hpp"
// The checkpoint's reader and writer are private to bondlab::dem (the protocol's state is no
// public type); this test reaches them through their header.
#include "checkpoint.hpp"

namespace bondlab::dem {
namespace {

namespace fs = std::filesystem;
namespace cl = bondlab::contactlaw;

const fs::path kWork =
    fs::path(BONDLAB_BINARY_DIR) / "tests" / "dem" / ("files_work." + std::to_string(::getpid()));

class Scratch {
 public:
  explicit Scratch(const std::string& name) : path_(kWork / name) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
    fs::remove(kWork, ignored);  // only when empty
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ---- the configuration, field by field ------------------------------------------------------

// Every member of Config with the key that names it, listed here by hand (not from the key table
// under test): a key that to_toml drops, or one bound to the wrong field, is caught below.
using Member = std::variant<int Config::*, std::uint64_t Config::*, std::int64_t Config::*, double Config::*>;
struct Field {
  const char* key;
  Member member;
};
const std::vector<Field>& fields() {
  static const std::vector<Field> table{
      {"sample.n_discs", &Config::n_discs},
      {"sample.size_classes", &Config::size_classes},
      {"sample.d_min", &Config::d_min},
      {"sample.d_max", &Config::d_max},
      {"sample.d50", &Config::d50},
      {"sample.C_u", &Config::C_u},
      {"sample.density", &Config::density},
      {"sample.width", &Config::width},
      {"sample.thickness", &Config::thickness},
      {"sample.void_ratio", &Config::void_ratio},
      {"sample.seed", &Config::seed},
      {"preparation.layers", &Config::layers},
      {"preparation.under_compaction", &Config::under_compaction},
      {"preparation.compaction_rate", &Config::compaction_rate},
      {"preparation.pressure", &Config::pressure},
      {"preparation.bond_gap_tolerance", &Config::bond_gap_tolerance},
      {"preparation.friction", &Config::friction},
      {"preparation.void_ratio_tolerance", &Config::void_ratio_tolerance},
      {"preparation.fixed_rotation", &Config::fixed_rotation},
      {"contact.k_n", &Config::k_n},
      {"contact.k_s", &Config::k_s},
      {"contact.mu", &Config::mu},
      {"contact.wall_k_n", &Config::wall_k_n},
      {"dem.time_step", &Config::time_step},
      {"dem.time_step_safety", &Config::time_step_safety},
      {"dem.skin", &Config::skin},
      {"dem.local_damping", &Config::local_damping},
      {"dem.contact_damping", &Config::contact_damping},
      {"dem.damp_fluctuation", &Config::damp_fluctuation},
      {"dem.threads", &Config::threads},
      {"equilibrium.unbalanced_force_ratio", &Config::unbalanced_force_ratio},
      {"equilibrium.stress_tolerance", &Config::stress_tolerance},
      {"equilibrium.max_steps", &Config::max_steps},
      {"biaxial.sigma3", &Config::sigma3},
      {"biaxial.max_axial_strain", &Config::max_axial_strain},
      {"biaxial.inertial_number", &Config::inertial_number},
      {"biaxial.max_inertial_number", &Config::max_inertial_number},
      {"biaxial.max_unbalanced_force_ratio", &Config::max_unbalanced_force_ratio},
      {"biaxial.strain_rate", &Config::strain_rate},
      {"biaxial.servo_alpha", &Config::servo_alpha},
      {"biaxial.servo_integral", &Config::servo_integral},
      {"biaxial.servo_max_speed", &Config::servo_max_speed},
      {"biaxial.record_every", &Config::record_every},
      {"biaxial.snapshot_every", &Config::snapshot_every},
      {"biaxial.checkpoint_every", &Config::checkpoint_every},
  };
  return table;
}

// The number of members of an aggregate: the most initialisers it accepts. A member added to Config
// and not to fields() fails this test's static_assert.
struct AnyValue {
  template <class T>
  operator T() const;  // NOLINT: declared only, for the unevaluated initialisers below
};
template <class T, class... Values>
consteval std::size_t member_count() {
  if constexpr (requires { T{Values{}..., AnyValue{}}; }) {
    return member_count<T, Values..., AnyValue>();
  } else {
    return sizeof...(Values);
  }
}
static_assert(member_count<Config>() == 45, "a member was added to Config: add it to fields()");

// The field's value as text (for --set and messages) and as a comparable number.
std::string text_of(const Config& c, const Member& member) {
  return std::visit(
      [&](auto pointer) {
        std::ostringstream out;
        out.precision(17);
        out << c.*pointer;
        return out.str();
      },
      member);
}

// Sets field k to a value no default has: integers moved up by a few, reals scaled by 1 + (k+1)/7,
// which has no short decimal form (a writer that rounds to fewer than 17 digits loses it). The seed
// takes the largest integer a double holds exactly (the key table carries numbers as doubles).
void set_non_default(Config& c, std::size_t k) {
  std::visit(
      [&](auto pointer) {
        using T = std::remove_reference_t<decltype(c.*pointer)>;
        if constexpr (std::is_same_v<T, double>) {
          const double base = c.*pointer != 0.0 ? c.*pointer : 1e-3;
          c.*pointer = base * (1.0 + static_cast<double>(k + 1) / 7.0);
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
          c.*pointer = (std::uint64_t{1} << 53) - 1;
        } else {
          c.*pointer += static_cast<T>(3 + k);
        }
      },
      fields()[k].member);
}

Config non_default_config() {
  Config c = default_config();
  for (std::size_t k = 0; k < fields().size(); ++k) set_non_default(c, k);
  return c;
}

// Field-by-field equality; returns the keys that differ.
std::vector<std::string> differing_keys(const Config& a, const Config& b) {
  std::vector<std::string> out;
  for (const auto& f : fields()) {
    const bool same = std::visit([&](auto pointer) { return a.*pointer == b.*pointer; }, f.member);
    if (!same)
      out.push_back(std::string(f.key) + " (" + text_of(a, f.member) + " vs " + text_of(b, f.member) + ")");
  }
  return out;
}

TEST(DemConfig, EveryKeySetToANonDefaultValueRoundTripsFieldByField) {
  std::vector<std::string> names;
  for (const auto& f : fields()) names.emplace_back(f.key);
  EXPECT_EQ(config_keys(), names);  // every field has its key, in the order of the file

  const Config defaults = default_config();
  const Config c = non_default_config();
  for (const auto& f : fields()) {
    EXPECT_NE(text_of(c, f.member), text_of(defaults, f.member)) << f.key << " still has its default";
  }
  // What a run records (to_toml) reads back (parse_config) as the same value in every field.
  const std::string recorded = to_toml(c);
  EXPECT_EQ(differing_keys(parse_config(recorded, "recorded.toml"), c), std::vector<std::string>{});
  // Each key is written once, under its section.
  for (const auto& f : fields()) {
    const std::string key = f.key;
    const std::string section = "[" + key.substr(0, key.find('.')) + "]\n";
    const std::string line = "\n" + key.substr(key.find('.') + 1) + " = ";
    const auto at = recorded.find(line, recorded.find(section));
    EXPECT_NE(at, std::string::npos) << key;
    EXPECT_EQ(recorded.find(line, at + 1), std::string::npos) << key << " written twice";
  }
  // `--set key=value` changes that field and no other.
  for (std::size_t k = 0; k < fields().size(); ++k) {
    Config one = defaults;
    apply_override(one, std::string(fields()[k].key) + "=" + text_of(c, fields()[k].member));
    Config expected = defaults;
    set_non_default(expected, k);
    EXPECT_EQ(differing_keys(one, expected), std::vector<std::string>{}) << fields()[k].key;
  }
}

// ---- engine state: sample files and checkpoints ---------------------------------------------

// A state in which every stored number differs from its default and from its neighbours: six discs
// inside the walls with radii within `c`'s grading (a sample file is validated when read), walls,
// one contact of each bond status with every history field set, counters, time and steps.
EngineState some_state(const Config& c) {
  EngineState s;
  auto& p = s.particles;
  const double r = 0.25 * (c.d_min + c.d_max);
  for (int a = 0; a < 6; ++a) {
    p.add(0.01 + 0.005 * a + a / 3.0e7, 0.02 + 0.001 * std::sin(a), r * (1.0 + 0.01 * a), c.density,
          c.thickness);
    p.vx.back() = 0.1 * a - 0.25;
    p.vy.back() = -0.05 * a + 1.0 / 7.0;
    p.theta.back() = 0.3 * a + 1.0 / 3.0;
    p.omega.back() = -2.0 * a + 1.0 / 9.0;
  }
  p.fix(5);  // a disc held at its velocity: inverse mass and inertia 0
  s.walls.active = false;
  s.walls.pos = {-1.0e-3, 0.061, -2.0e-3, 0.043};
  s.walls.vel = {1.0e-4, -2.0e-4, 3.0e-4, -4.0e-4};
  s.walls.force = {11.5, 12.25, 13.125, 14.0625};
  s.walls.contacts = {3, 4, 5, 6};
  s.walls.damping = {0.5, 0.25, 0.125, 1.0 / 3.0};
  s.walls.servo_integral = {1.0e-5, -2.0e-5, 3.0e-5, -4.0e-5};
  const std::pair<int, int> pairs[] = {{0, 1}, {0, 2}, {1, 3}, {2, 4}, {4, 5}};
  for (int k = 0; k < 5; ++k) {
    ContactRecord record;
    record.i = pairs[k].first;
    record.j = pairs[k].second;
    record.state.u_n = 1.0e-6 * (k + 1) / 3.0;
    record.state.u_s = -2.0e-6 * (k + 1) / 7.0;
    record.state.status = static_cast<cl::BondStatus>(k);  // intact, broken ×2, crushed, unbonded
    record.state.slip = 3.0e-6 * (k + 1);
    record.state.u_n_at_event = -4.0e-7 * (k + 1);
    record.state.peak_at_break = 1000.0 + k / 3.0;
    record.gap0 = -5.0e-7 * (k + 1);
    record.f_n = 100.0 * k + 1.0 / 3.0;
    record.f_s = -50.0 * k - 1.0 / 7.0;
    s.contacts.push_back(record);
  }
  s.counts = {7, 1, 2, 3, 1};  // formed, intact, broken in tension, in shear, crushed
  s.time = 0.123456789;
  s.steps = 98765;
  return s;
}

void expect_particles_equal(const Particles& a, const Particles& b, bool with_masses = true) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.vy, b.vy);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.r, b.r);
  if (with_masses) {
    EXPECT_EQ(a.inv_mass, b.inv_mass);
    EXPECT_EQ(a.inv_inertia, b.inv_inertia);
  }
}

void expect_contacts_equal(const std::vector<ContactRecord>& a, const std::vector<ContactRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    SCOPED_TRACE("contact " + std::to_string(k));
    EXPECT_EQ(a[k].i, b[k].i);
    EXPECT_EQ(a[k].j, b[k].j);
    EXPECT_EQ(a[k].state, b[k].state);  // u_n, u_s, status, slip, u_n_at_event, peak_at_break
    EXPECT_EQ(a[k].gap0, b[k].gap0);
    EXPECT_EQ(a[k].f_n, b[k].f_n);
    EXPECT_EQ(a[k].f_s, b[k].f_s);
  }
}

// Every stored field. The intact count is not stored (the contacts' statuses give it), nor the
// walls' affine velocities (the protocol sets them before every step).
void expect_states_equal(const EngineState& a, const EngineState& b) {
  expect_particles_equal(a.particles, b.particles);
  EXPECT_EQ(a.walls.active, b.walls.active);
  EXPECT_EQ(a.walls.pos, b.walls.pos);
  EXPECT_EQ(a.walls.vel, b.walls.vel);
  EXPECT_EQ(a.walls.force, b.walls.force);
  EXPECT_EQ(a.walls.contacts, b.walls.contacts);
  EXPECT_EQ(a.walls.damping, b.walls.damping);
  EXPECT_EQ(a.walls.servo_integral, b.walls.servo_integral);
  expect_contacts_equal(a.contacts, b.contacts);
  EXPECT_EQ(a.counts.formed, b.counts.formed);
  EXPECT_EQ(a.counts.broken_tension, b.counts.broken_tension);
  EXPECT_EQ(a.counts.broken_shear, b.counts.broken_shear);
  EXPECT_EQ(a.counts.crushed, b.counts.crushed);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_FALSE(b.shear_history_is_force);
}

TEST(DemFiles, ASampleFileGivesBackEveryFieldItWasWrittenWith) {
  const Scratch dir("sample");
  Sample sample;
  sample.config = non_default_config();
  sample.state = some_state(sample.config);
  auto& r = sample.report;
  r.grading.d10 = 6.9e-3 + 1e-9 / 3.0;
  r.grading.d50 = 7.6e-3 + 1e-9 / 7.0;
  r.grading.d60 = 7.8e-3 + 1e-9 / 9.0;
  r.grading.C_u = 1.13 + 1e-9 / 3.0;
  r.height = 0.7123;
  r.void_ratio_ucm = 0.281;
  r.void_ratio = 0.2755;
  r.sigma_y = 12.6e3;
  r.friction_1d = 0.4321;
  r.unbalanced_force_ratio = 9.87e-4;
  r.coordination = 3.456;
  r.steps = 123456;
  r.wall_seconds = 78.9;
  write_sample(dir.path() / "s.h5", sample);
  const Sample back = read_sample(dir.path() / "s.h5");
  EXPECT_EQ(differing_keys(back.config, sample.config), std::vector<std::string>{});
  expect_states_equal(sample.state, back.state);
  const auto& b = back.report;
  EXPECT_EQ(b.height, r.height);
  EXPECT_EQ(b.void_ratio_ucm, r.void_ratio_ucm);
  EXPECT_EQ(b.void_ratio, r.void_ratio);
  EXPECT_EQ(b.sigma_y, r.sigma_y);
  EXPECT_EQ(b.friction_1d, r.friction_1d);
  EXPECT_EQ(b.unbalanced_force_ratio, r.unbalanced_force_ratio);
  EXPECT_EQ(b.coordination, r.coordination);
  EXPECT_EQ(b.steps, r.steps);
  EXPECT_EQ(b.wall_seconds, r.wall_seconds);
  // The grading figures a sample file records: d10, d50, d60 and C_u.
  EXPECT_EQ(b.grading.d10, r.grading.d10);
  EXPECT_EQ(b.grading.d50, r.grading.d50);
  EXPECT_EQ(b.grading.d60, r.grading.d60);
  EXPECT_EQ(b.grading.C_u, r.grading.C_u);
}

SeriesRow some_row(int k) {
  SeriesRow r;
  r.step = 1000 + 17 * k;
  const double x = 1.0 + k / 7.0;  // every field its own non-round value
  r.time = 0.01 * x;
  r.axial_strain = 0.002 * x;
  r.volumetric_strain = -0.0003 * x;
  r.sigma1 = 150e3 * x;
  r.sigma3 = 100e3 + x;
  r.p = 125e3 * x;
  r.q = 25e3 * x;
  r.void_ratio = 0.25 + 0.001 * x;
  r.coordination = 3.5 + 0.01 * x;
  r.bonds_intact = 400 - k;
  r.bonds_broken_tension = 3 + k;
  r.bonds_broken_shear = 5 + 2 * k;
  r.bonds_crushed = 7 + 3 * k;
  r.kinetic_energy = 1e-6 * x;
  r.unbalanced_force_ratio = 1e-3 * x;
  r.inertial_number = 1e-5 * x;
  r.velocity_fluctuation = 1e-4 * x;
  r.fluctuation_ratio = 2.0 * x;
  r.sigma3_error = 1e-3 / x;
  return r;
}

// Every column of series.csv and of /series, with the field of SeriesRow it holds (listed here, not
// taken from the writer's table).
const std::vector<std::pair<std::string, std::function<double(const SeriesRow&)>>>& series_fields() {
  static const std::vector<std::pair<std::string, std::function<double(const SeriesRow&)>>> table{
      {"step", [](const SeriesRow& r) { return static_cast<double>(r.step); }},
      {"time_s", [](const SeriesRow& r) { return r.time; }},
      {"axial_strain", [](const SeriesRow& r) { return r.axial_strain; }},
      {"volumetric_strain", [](const SeriesRow& r) { return r.volumetric_strain; }},
      {"sigma1_Pa", [](const SeriesRow& r) { return r.sigma1; }},
      {"sigma3_Pa", [](const SeriesRow& r) { return r.sigma3; }},
      {"p_Pa", [](const SeriesRow& r) { return r.p; }},
      {"q_Pa", [](const SeriesRow& r) { return r.q; }},
      {"void_ratio", [](const SeriesRow& r) { return r.void_ratio; }},
      {"coordination_number", [](const SeriesRow& r) { return r.coordination; }},
      {"bonds_intact", [](const SeriesRow& r) { return static_cast<double>(r.bonds_intact); }},
      {"bonds_broken_tension",
       [](const SeriesRow& r) { return static_cast<double>(r.bonds_broken_tension); }},
      {"bonds_broken_shear", [](const SeriesRow& r) { return static_cast<double>(r.bonds_broken_shear); }},
      {"bonds_crushed", [](const SeriesRow& r) { return static_cast<double>(r.bonds_crushed); }},
      {"kinetic_energy_J", [](const SeriesRow& r) { return r.kinetic_energy; }},
      {"unbalanced_force_ratio", [](const SeriesRow& r) { return r.unbalanced_force_ratio; }},
      {"inertial_number", [](const SeriesRow& r) { return r.inertial_number; }},
      {"velocity_fluctuation_m_per_s", [](const SeriesRow& r) { return r.velocity_fluctuation; }},
      {"fluctuation_ratio", [](const SeriesRow& r) { return r.fluctuation_ratio; }},
      {"sigma3_error", [](const SeriesRow& r) { return r.sigma3_error; }},
  };
  return table;
}
static_assert(member_count<SeriesRow>() == 20, "a member was added to SeriesRow: add it to series_fields()");

void expect_series_equal(const std::vector<SeriesRow>& a, const std::vector<SeriesRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    for (const auto& [name, get] : series_fields()) EXPECT_EQ(get(a[k]), get(b[k])) << name << " row " << k;
  }
}

Snapshot some_snapshot(const EngineState& state, int k) {
  Snapshot s;
  s.step = 2000 + k;
  s.time = 0.02 + k / 3.0e3;
  s.axial_strain = 0.005 * (k + 1) + 1e-9 / 7.0;
  s.particles = state.particles;
  for (double& x : s.particles.x) x += 1e-6 * k;
  s.particles.inv_mass.clear();  // a snapshot holds the kinematics and radii only
  s.particles.inv_inertia.clear();
  s.contacts = state.contacts;
  s.contacts.resize(s.contacts.size() - static_cast<std::size_t>(k));  // another network
  return s;
}

TEST(DemFiles, ACheckpointGivesBackTheEngineAndEveryStoredFieldOfTheProtocol) {
  const Scratch dir("checkpoint");
  const Config c = default_config();
  const EngineState state = some_state(c);
  ProtocolState ps;
  ps.stage = 1;
  ps.next_record = 0.0125 + 1e-9 / 3.0;
  ps.next_snapshot = 0.02 + 1e-9 / 7.0;
  ps.lateral_mean_velocity = {-1.5e-5 / 3.0, 2.5e-5 / 7.0};
  ps.interval = {1.5e6 / 7.0, 2.5e6 / 3.0, 42, 0.03125 / 3.0, 0.7125, 0.4003};
  ps.info.H0 = 0.7012;
  ps.info.W0 = 0.4001;
  ps.info.A0 = 0.7012 * 0.4001;
  ps.info.bonds_formed = 9876;
  ps.info.consolidation_steps = 54321;
  ps.info.shear_start_step = 54322;
  ps.series = {some_row(0), some_row(1), some_row(2)};
  ps.snapshots = {some_snapshot(state, 0), some_snapshot(state, 1)};
  const std::string signature = "sample.h5\n[biaxial]\n...";
  write_checkpoint(dir.path() / "checkpoint.h5", signature, state, ps);

  ProtocolState back;
  const EngineState engine = read_checkpoint(dir.path() / "checkpoint.h5", signature, back);
  expect_states_equal(state, engine);
  EXPECT_EQ(back.stage, ps.stage);
  EXPECT_EQ(back.next_record, ps.next_record);
  EXPECT_EQ(back.next_snapshot, ps.next_snapshot);
  EXPECT_EQ(back.lateral_mean_velocity, ps.lateral_mean_velocity);
  EXPECT_EQ(back.interval.sum_sigma_x, ps.interval.sum_sigma_x);
  EXPECT_EQ(back.interval.sum_sigma_y, ps.interval.sum_sigma_y);
  EXPECT_EQ(back.interval.steps, ps.interval.steps);
  EXPECT_EQ(back.interval.start_time, ps.interval.start_time);
  EXPECT_EQ(back.interval.start_height, ps.interval.start_height);
  EXPECT_EQ(back.interval.start_width, ps.interval.start_width);
  EXPECT_EQ(back.info.H0, ps.info.H0);
  EXPECT_EQ(back.info.W0, ps.info.W0);
  EXPECT_EQ(back.info.A0, ps.info.A0);
  EXPECT_EQ(back.info.bonds_formed, ps.info.bonds_formed);
  EXPECT_EQ(back.info.consolidation_steps, ps.info.consolidation_steps);
  EXPECT_EQ(back.info.shear_start_step, ps.info.shear_start_step);
  expect_series_equal(ps.series, back.series);
  ASSERT_EQ(back.snapshots.size(), ps.snapshots.size());
  for (std::size_t k = 0; k < ps.snapshots.size(); ++k) {
    SCOPED_TRACE("snapshot " + std::to_string(k));
    EXPECT_EQ(back.snapshots[k].step, ps.snapshots[k].step);
    EXPECT_EQ(back.snapshots[k].time, ps.snapshots[k].time);
    EXPECT_EQ(back.snapshots[k].axial_strain, ps.snapshots[k].axial_strain);
    expect_particles_equal(ps.snapshots[k].particles, back.snapshots[k].particles, false);
    expect_contacts_equal(ps.snapshots[k].contacts, back.snapshots[k].contacts);
  }
  // A checkpoint of another run (its signature differs) is refused, naming the file.
  ProtocolState other;
  try {
    (void)read_checkpoint(dir.path() / "checkpoint.h5", signature + " changed", other);
    ADD_FAILURE() << "a checkpoint of another run was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("belongs to another test"), std::string::npos) << e.what();
  }
}

// ---- a biaxial run's results.h5, results.xdmf and series.csv --------------------------------

// HDF5 read independently of bondlab's reader: the dataset's shape, its stored type, its values.
struct Dataset {
  std::vector<hsize_t> dims;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  std::vector<double> values;  // converted by libhdf5
};
Dataset read_dataset(const H5::H5File& file, const std::string& path) {
  Dataset out;
  const auto ds = file.openDataSet(path);
  const auto space = ds.getSpace();
  out.dims.resize(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(out.dims.data());
  out.type_class = ds.getTypeClass();
  out.type_size = ds.getDataType().getSize();
  hsize_t count = 1;
  for (const auto d : out.dims) count *= d;
  out.values.resize(count);
  if (count > 0) ds.read(out.values.data(), H5::PredType::NATIVE_DOUBLE);
  return out;
}
std::string read_attribute_string(const H5::H5Object& object, const std::string& name) {
  const auto attribute = object.openAttribute(name);
  std::string value;
  attribute.read(attribute.getStrType(), value);
  return value;
}
double read_attribute_double(const H5::H5Object& object, const std::string& name) {
  double value = 0.0;
  object.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &value);
  return value;
}

struct RunFiles {
  Config config;
  BiaxialResult result;
  fs::path dir;
};

// The run xdmf_paraview_test.sh gives ParaView: 120 discs, R_tb = 1 kN, σ3 = 100 kPa, to 1 % axial
// strain with a snapshot every 0.5 %: snapshots at 0 (consolidated), 0.5 % and 1 %.
constexpr int kDiscs = 120;
constexpr double kStrain = 0.01, kSnapshotEvery = 0.005;
const RunFiles& biaxial_run(const fs::path& dir) {
  static const RunFiles run = [&] {
    RunFiles r;
    Config c = default_config();
    c.n_discs = kDiscs;
    c.width = 0.06;
    c.layers = 2;
    c.threads = 1;
    const Sample sample = prepare_sample(c);
    c = test_config(sample.config);
    c.threads = 1;
    c.max_axial_strain = kStrain;
    c.snapshot_every = kSnapshotEvery;
    c.checkpoint_every = 0;
    BiaxialRun spec;
    spec.config = c;
    spec.law = {"paper-dem", "", dem_parameters(c, 1000.0), {}, {}};
    spec.law_origin = "test";
    spec.sample_name = "s.h5";
    r.config = c;
    r.result = run_biaxial(sample, spec);
    r.dir = dir;
    write_results(dir, r.result, c, "s.h5");
    return r;
  }();
  return run;
}

class DemResults : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch = std::make_unique<Scratch>("results");
    (void)biaxial_run(scratch->path());
  }
  static void TearDownTestSuite() { scratch.reset(); }
  static const RunFiles& files() { return biaxial_run(scratch->path()); }
  static inline std::unique_ptr<Scratch> scratch;
};

TEST_F(DemResults, ResultsH5HoldsTheSeriesAndEverySnapshotWithItsDiscsAndContacts) {
  const auto& [config, result, dir] = files();
  const auto expected_snapshots = 1 + static_cast<std::size_t>(std::ceil(kStrain / kSnapshotEvery - 1e-9));
  ASSERT_EQ(result.snapshots.size(), expected_snapshots);
  const H5::H5File file((dir / "results.h5").string(), H5F_ACC_RDONLY);
  const auto root = file.openGroup("/");
  EXPECT_EQ(read_attribute_string(root, "format"), "bondlab-biaxial/1");
  EXPECT_EQ(read_attribute_string(root, "sample"), "s.h5");
  EXPECT_EQ(differing_keys(parse_config(read_attribute_string(root, "config"), "results.h5:config"), config),
            std::vector<std::string>{});
  EXPECT_EQ(read_attribute_string(root, "law_origin"), "test");
  EXPECT_EQ(cl::parse_law(read_attribute_string(root, "law"), "results.h5:law").parameters,
            result.info.law.parameters);
  EXPECT_EQ(read_attribute_double(root, "sigma3_target_Pa"), config.sigma3);
  EXPECT_EQ(read_attribute_double(root, "strain_rate_per_s"), result.info.strain_rate);
  EXPECT_EQ(read_attribute_double(root, "time_step_s"), result.info.time_step);
  EXPECT_EQ(read_attribute_double(root, "bonds_formed"), static_cast<double>(result.info.bonds_formed));
  EXPECT_EQ(read_attribute_double(root, "H0_m"), result.info.H0);
  EXPECT_EQ(read_attribute_double(root, "W0_m"), result.info.W0);

  // /series: one dataset per column, one value per record.
  const auto& series = result.series;
  ASSERT_GT(series.size(), 5u);
  for (const auto& [name, get] : series_fields()) {
    const auto d = read_dataset(file, "/series/" + name);
    ASSERT_EQ(d.dims, std::vector<hsize_t>{static_cast<hsize_t>(series.size())}) << name;
    for (std::size_t k = 0; k < series.size(); ++k)
      EXPECT_EQ(d.values[k], get(series[k])) << name << " " << k;
  }

  // /snapshots/NNNN: the discs (n) and the contact network (m) of each.
  const auto snapshots = file.openGroup("/snapshots");
  EXPECT_EQ(snapshots.getNumObjs(), expected_snapshots);
  for (std::size_t k = 0; k < expected_snapshots; ++k) {
    SCOPED_TRACE("snapshot " + std::to_string(k));
    char name[32];
    std::snprintf(name, sizeof name, "/snapshots/%04zu/", k);
    const std::string g = name;
    const auto& s = result.snapshots[k];
    const auto group = file.openGroup(g);
    EXPECT_EQ(read_attribute_double(group, "axial_strain"), s.axial_strain);
    EXPECT_EQ(read_attribute_double(group, "step"), static_cast<double>(s.step));
    const std::size_t n = kDiscs, m = s.contacts.size();
    ASSERT_GT(m, n);  // a consolidated packing: more contacts than discs
    const auto x = read_dataset(file, g + "x"), y = read_dataset(file, g + "y");
    const auto xyz = read_dataset(file, g + "xyz"), velocity = read_dataset(file, g + "velocity");
    ASSERT_EQ(x.dims, std::vector<hsize_t>{static_cast<hsize_t>(n)});
    ASSERT_EQ(xyz.dims, (std::vector<hsize_t>{static_cast<hsize_t>(n), 3}));
    ASSERT_EQ(velocity.dims, (std::vector<hsize_t>{static_cast<hsize_t>(n), 3}));
    const auto vx = read_dataset(file, g + "vx"), vy = read_dataset(file, g + "vy");
    for (std::size_t a = 0; a < n; ++a) {
      EXPECT_EQ(x.values[a], s.particles.x[a]);
      EXPECT_EQ(y.values[a], s.particles.y[a]);
      EXPECT_EQ(xyz.values[3 * a], x.values[a]);
      EXPECT_EQ(xyz.values[3 * a + 1], y.values[a]);
      EXPECT_EQ(xyz.values[3 * a + 2], 0.0);
      EXPECT_EQ(velocity.values[3 * a], vx.values[a]);
      EXPECT_EQ(velocity.values[3 * a + 1], vy.values[a]);
      EXPECT_EQ(velocity.values[3 * a + 2], 0.0);
    }
    for (const char* scalar : {"r", "theta", "omega"}) {
      EXPECT_EQ(read_dataset(file, g + scalar).dims, std::vector<hsize_t>{static_cast<hsize_t>(n)}) << scalar;
    }
    EXPECT_EQ(read_dataset(file, g + "r").values, s.particles.r);
    const auto pairs = read_dataset(file, g + "contact_pairs");
    const auto status = read_dataset(file, g + "contact_bond_status");
    const auto stored_status = read_dataset(file, g + "contact_status");
    ASSERT_EQ(pairs.dims, (std::vector<hsize_t>{static_cast<hsize_t>(m), 2}));
    ASSERT_EQ(status.dims, std::vector<hsize_t>{static_cast<hsize_t>(m)});
    EXPECT_EQ(status.values, stored_status.values);
    const auto ci = read_dataset(file, g + "contact_i"), cj = read_dataset(file, g + "contact_j");
    std::int64_t intact = 0;
    for (std::size_t c = 0; c < m; ++c) {
      EXPECT_EQ(pairs.values[2 * c], ci.values[c]);
      EXPECT_EQ(pairs.values[2 * c + 1], cj.values[c]);
      EXPECT_GE(pairs.values[2 * c], 0.0);
      EXPECT_LT(pairs.values[2 * c], pairs.values[2 * c + 1]);
      EXPECT_LT(pairs.values[2 * c + 1], static_cast<double>(n));
      EXPECT_GE(status.values[c], 0.0);  // 0 intact ... 4 unbonded
      EXPECT_LE(status.values[c], 4.0);
      EXPECT_EQ(status.values[c], static_cast<double>(static_cast<int>(s.contacts[c].state.status)));
      intact += status.values[c] == 0.0;
    }
    for (const char* array : {"contact_f_n", "contact_f_s"}) {
      EXPECT_EQ(read_dataset(file, g + array).dims, std::vector<hsize_t>{static_cast<hsize_t>(m)}) << array;
    }
    // The snapshots at the start and at the end of the shearing share their step with a record:
    // the bonds intact in the network are the series' count.
    for (const auto& row : series) {
      if (row.step == s.step) {
        EXPECT_EQ(intact, row.bonds_intact);
      }
    }
    if (k == 0 || k + 1 == expected_snapshots) {
      EXPECT_TRUE(
          std::any_of(series.begin(), series.end(), [&](const SeriesRow& r) { return r.step == s.step; }));
    }
  }
  // The first network is the freshly bonded one: every bond of the sample intact.
  EXPECT_EQ(std::count_if(result.snapshots[0].contacts.begin(), result.snapshots[0].contacts.end(),
                          [](const ContactRecord& c) { return c.state.status == cl::BondStatus::intact; }),
            result.info.bonds_formed);
}

// results.xdmf, scanned as text: a temporal collection of one grid per snapshot, each a disc grid
// (n points, r, theta, omega, velocity) and a contact grid (m two-node lines, f_n, f_s,
// bond_status), every DataItem pointing at a dataset of results.h5 of the declared shape and type.
TEST_F(DemResults, ResultsXdmfPointsAtDatasetsOfTheDeclaredShapeAndType) {
  const auto& [config, result, dir] = files();
  std::ifstream in(dir / "results.xdmf");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string xdmf = buffer.str();
  ASSERT_NE(xdmf.find("CollectionType=\"Temporal\""), std::string::npos);
  const H5::H5File file((dir / "results.h5").string(), H5F_ACC_RDONLY);
  std::vector<std::size_t> starts;
  for (auto at = xdmf.find("<Grid Name=\"snapshot "); at != std::string::npos;
       at = xdmf.find("<Grid Name=\"snapshot ", at + 1)) {
    starts.push_back(at);
  }
  ASSERT_EQ(starts.size(), result.snapshots.size());
  starts.push_back(xdmf.size());
  const std::regex item(
      R"re(<DataItem Dimensions="([0-9 ]+)" NumberType="(\w+)" Precision="(\d+)" Format="HDF">([^:<]+):([^<]+)</DataItem>)re");
  const std::regex attribute(R"re(<Attribute Name="(\w+)" AttributeType="(\w+)" Center="(\w+)">)re");
  for (std::size_t k = 0; k + 1 < starts.size(); ++k) {
    SCOPED_TRACE("snapshot " + std::to_string(k));
    const std::string grid = xdmf.substr(starts[k], starts[k + 1] - starts[k]);
    const auto& s = result.snapshots[k];
    std::smatch time;
    ASSERT_TRUE(std::regex_search(grid, time, std::regex(R"re(<Time Value="([^"]+)"/>)re")));
    // Written with the stream's six significant digits: within half a unit of the sixth.
    EXPECT_NEAR(std::stod(time[1]), s.axial_strain, 5e-6 * s.axial_strain);
    const std::string discs =
        "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(kDiscs);
    EXPECT_NE(grid.find(discs), std::string::npos);
    const std::string lines =
        "<Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" +
        std::to_string(s.contacts.size()) + "\"";
    EXPECT_NE(grid.find(lines), std::string::npos);
    std::set<std::string> node_arrays, cell_arrays;
    for (std::sregex_iterator a(grid.begin(), grid.end(), attribute), end; a != end; ++a) {
      ((*a)[3] == "Node" ? node_arrays : cell_arrays).insert((*a)[1]);
    }
    EXPECT_EQ(node_arrays, (std::set<std::string>{"omega", "r", "theta", "velocity"}));
    EXPECT_EQ(cell_arrays, (std::set<std::string>{"bond_status", "f_n", "f_s"}));
    int items = 0;
    for (std::sregex_iterator i(grid.begin(), grid.end(), item), end; i != end; ++i, ++items) {
      const auto& match = *i;
      const std::string path = match[5];
      SCOPED_TRACE(path);
      EXPECT_EQ(match[4], "results.h5");
      const auto d = read_dataset(file, path);
      std::vector<hsize_t> declared;
      std::istringstream dims(match[1]);
      for (hsize_t v; dims >> v;) declared.push_back(v);
      EXPECT_EQ(d.dims, declared);
      EXPECT_EQ(d.type_class, match[2] == "Float" ? H5T_FLOAT : H5T_INTEGER);
      EXPECT_EQ(d.type_size, std::stoul(match[3]));
    }
    // Geometry twice (discs, contacts), topology of the lines, 4 disc and 3 contact arrays.
    EXPECT_EQ(items, 2 + 1 + 4 + 3);
  }
}

// series.csv: the header names the columns of /series in order, and every row holds the record to
// the ten significant digits it is written with.
TEST_F(DemResults, SeriesCsvHoldsEveryRecordInTheColumnsOfResultsH5) {
  const auto& [config, result, dir] = files();
  std::ifstream in(dir / "series.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  std::string header;
  for (const auto& [name, get] : series_fields()) header += (header.empty() ? "" : ",") + name;
  EXPECT_EQ(line, header);
  EXPECT_EQ(series_columns().size(), series_fields().size());
  std::size_t row = 0;
  for (; std::getline(in, line); ++row) {
    ASSERT_LT(row, result.series.size());
    std::istringstream cells(line);
    std::string cell;
    for (const auto& [name, get] : series_fields()) {
      ASSERT_TRUE(std::getline(cells, cell, ',')) << name;
      const double truth = get(result.series[row]);
      EXPECT_NEAR(std::stod(cell), truth, 5e-10 * std::fabs(truth)) << name << " row " << row;
    }
  }
  EXPECT_EQ(row, result.series.size());
}

}  // namespace
}  // namespace bondlab::dem
