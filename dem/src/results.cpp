#include "bondlab/dem/results.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "bondlab/common/atomic_file.hpp"
#include "h5.hpp"
#include "h5_seal.hpp"
#include "results_h5.hpp"
#include "state_h5.hpp"

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

namespace {
// One accessor per column keeps the CSV, the HDF5 datasets and the checkpoint in step.
struct Column {
  const char* name;
  double (*get)(const SeriesRow&);
  void (*set)(SeriesRow&, double);
};
#define COLUMN(NAME, FIELD, TYPE)                                          \
  Column {                                                                 \
    NAME, [](const SeriesRow& r) { return static_cast<double>(r.FIELD); }, \
        [](SeriesRow& r, double v) { r.FIELD = static_cast<TYPE>(v); }     \
  }
const std::vector<Column>& columns() {
  static const std::vector<Column> table{
      COLUMN("step", step, std::int64_t),
      COLUMN("time_s", time, double),
      COLUMN("axial_strain", axial_strain, double),
      COLUMN("volumetric_strain", volumetric_strain, double),
      COLUMN("sigma1_Pa", sigma1, double),
      COLUMN("sigma3_Pa", sigma3, double),
      COLUMN("p_Pa", p, double),
      COLUMN("q_Pa", q, double),
      COLUMN("void_ratio", void_ratio, double),
      COLUMN("coordination_number", coordination, double),
      COLUMN("bonds_intact", bonds_intact, std::int64_t),
      COLUMN("bonds_broken_tension", bonds_broken_tension, std::int64_t),
      COLUMN("bonds_broken_shear", bonds_broken_shear, std::int64_t),
      COLUMN("bonds_crushed", bonds_crushed, std::int64_t),
      COLUMN("kinetic_energy_J", kinetic_energy, double),
      COLUMN("unbalanced_force_ratio", unbalanced_force_ratio, double),
      COLUMN("inertial_number", inertial_number, double),
      COLUMN("velocity_fluctuation_m_per_s", velocity_fluctuation, double),
      COLUMN("fluctuation_ratio", fluctuation_ratio, double),
      COLUMN("sigma3_error", sigma3_error, double),
  };
  return table;
}
#undef COLUMN

std::string number(double v) { return fmt::format("{:.10g}", v); }
}  // namespace

const std::vector<std::string>& series_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& c : columns()) out.emplace_back(c.name);
    return out;
  }();
  return names;
}

std::string series_csv(const std::vector<SeriesRow>& series) {
  std::ostringstream out;
  for (std::size_t c = 0; c < columns().size(); ++c) out << (c ? "," : "") << columns()[c].name;
  out << "\n";
  for (const auto& row : series) {
    for (std::size_t c = 0; c < columns().size(); ++c) out << (c ? "," : "") << number(columns()[c].get(row));
    out << "\n";
  }
  return out.str();
}

void write_series(H5::Group& g, const std::vector<SeriesRow>& series) {
  for (const auto& c : columns()) {
    std::vector<double> v;
    v.reserve(series.size());
    for (const auto& row : series) v.push_back(c.get(row));
    h5::write(g, c.name, v);
  }
}

std::vector<SeriesRow> read_series(const H5::Group& g) {
  std::vector<SeriesRow> out;
  for (const auto& c : columns()) {
    const auto v = h5::read<double>(g, c.name);
    if (out.empty()) out.resize(v.size());
    if (v.size() != out.size()) throw H5::Exception("read", "series columns differ in length");
    for (std::size_t k = 0; k < v.size(); ++k) c.set(out[k], v[k]);
  }
  return out;
}

void write_snapshot(H5::Group& g, const Snapshot& s, bool with_xdmf_arrays) {
  const auto& p = s.particles;
  h5::attr(g, "step", s.step);
  h5::attr(g, "time", s.time);
  h5::attr(g, "axial_strain", s.axial_strain);
  h5::write(g, "x", p.x);
  h5::write(g, "y", p.y);
  h5::write(g, "r", p.r);
  h5::write(g, "vx", p.vx);
  h5::write(g, "vy", p.vy);
  h5::write(g, "theta", p.theta);
  h5::write(g, "omega", p.omega);
  if (with_xdmf_arrays) {  // interleaved vectors, as XDMF wants them
    std::vector<double> xyz, v3;
    xyz.reserve(3 * p.size());
    v3.reserve(3 * p.size());
    for (std::size_t a = 0; a < p.size(); ++a) {
      xyz.insert(xyz.end(), {p.x[a], p.y[a], 0.0});
      v3.insert(v3.end(), {p.vx[a], p.vy[a], 0.0});
    }
    h5::write(g, "xyz", xyz, 3);
    h5::write(g, "velocity", v3, 3);
    // The contact network as line cells joining disc centres, with the bond status as an integer
    // (0 intact, 1 broken in tension, 2 broken in shear, 3 crushed, 4 unbonded).
    std::vector<std::int32_t> pairs;
    std::vector<std::int32_t> status;
    pairs.reserve(2 * s.contacts.size());
    status.reserve(s.contacts.size());
    for (const auto& c : s.contacts) {
      pairs.insert(pairs.end(), {c.i, c.j});
      status.push_back(static_cast<std::int32_t>(c.state.status));
    }
    h5::write(g, "contact_pairs", pairs, 2);
    h5::write(g, "contact_bond_status", status);
  }
  write_contacts(g, s.contacts, s.layout);
}

Snapshot read_snapshot(const H5::Group& g) {
  Snapshot s;
  s.step = h5::read_int(g, "step");
  s.time = h5::read_double(g, "time");
  s.axial_strain = h5::read_double(g, "axial_strain");
  auto& p = s.particles;
  s.contacts = read_contacts(g, read_kinematics(g, p), nullptr, &s.layout);
  return s;
}

namespace {
// results.xdmf: per snapshot, the discs as points (r, theta, omega, velocity) and the contact
// network as line cells between disc centres (f_n, f_s, bond status), both on the same points.
void write_xdmf(std::ostream& x, const std::vector<Snapshot>& snapshots) {
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"sample\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const auto& s = snapshots[k];
    const std::size_t n = s.particles.size(), m = s.contacts.size();
    const std::string group = fmt::format("results.h5:/snapshots/{:04d}/", k);
    const auto item = [&](const char* dataset, std::size_t rows, int columns, const char* type, int bytes) {
      std::ostringstream d;
      d << "<DataItem Dimensions=\"" << rows;
      if (columns > 1) d << " " << columns;
      d << "\" NumberType=\"" << type << "\" Precision=\"" << bytes << "\" Format=\"HDF\">" << group
        << dataset << "</DataItem>";
      return d.str();
    };
    const std::string geometry =
        "<Geometry GeometryType=\"XYZ\">" + item("xyz", n, 3, "Float", 8) + "</Geometry>";
    x << "   <Grid Name=\"snapshot " << k << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "    <Time Value=\"" << s.axial_strain << "\"/>\n"
      << "    <Grid Name=\"discs\" GridType=\"Uniform\">\n"
      << "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "     " << geometry << "\n";
    for (const char* scalar : {"r", "theta", "omega"}) {
      x << "     <Attribute Name=\"" << scalar << "\" AttributeType=\"Scalar\" Center=\"Node\">"
        << item(scalar, n, 1, "Float", 8) << "</Attribute>\n";
    }
    x << "     <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"
      << item("velocity", n, 3, "Float", 8) << "</Attribute>\n    </Grid>\n";
    if (m > 0) {
      x << "    <Grid Name=\"contacts\" GridType=\"Uniform\">\n"
        << "     <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" << m << "\">"
        << item("contact_pairs", m, 2, "Int", 4) << "</Topology>\n"
        << "     " << geometry << "\n";
      std::vector<std::string> scalars{"contact_f_n", "contact_f_s"};
      // A law with effects: the moment and each effect's history variable (a bond's strength factor).
      if (s.layout.extended) scalars.emplace_back("contact_moment");
      for (const auto& name : s.layout.names) scalars.push_back("contact_history." + name);
      for (const auto& scalar : scalars) {
        x << "     <Attribute Name=\"" << scalar.substr(8) << "\" AttributeType=\"Scalar\" Center=\"Cell\">"
          << item(scalar.c_str(), m, 1, "Float", 8) << "</Attribute>\n";
      }
      x << "     <Attribute Name=\"bond_status\" AttributeType=\"Scalar\" Center=\"Cell\">"
        << item("contact_bond_status", m, 1, "Int", 4) << "</Attribute>\n    </Grid>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
}
}  // namespace

void write_results(const std::filesystem::path& dir, const BiaxialResult& result, const Config& config,
                   const std::string& sample_name) {
  std::filesystem::create_directories(dir);
  const auto& info = result.info;
  h5::write_sealed_file(dir / "results.h5", [&](H5::H5File& file) {
    auto root = file.openGroup("/");
    h5::attr(root, "format", std::string("bondlab-biaxial/1"));
    h5::attr(root, "sample", sample_name);
    h5::attr(root, "config", to_toml(config));
    h5::attr(root, "law_origin", info.law_origin);
    h5::attr(root, "law", cl::format_law(info.law));
    h5::attr(root, "sigma3_target_Pa", info.sigma3);
    h5::attr(root, "strain_rate_per_s", info.strain_rate);
    h5::attr(root, "inertial_number", info.inertial_number);
    h5::attr(root, "time_step_s", info.time_step);
    h5::attr(root, "critical_time_step_s", info.critical_time_step);
    h5::attr(root, "bonds_formed", info.bonds_formed);
    h5::attr(root, "bond_gap_tolerance_m", info.bond_gap);
    h5::attr(root, "consolidation_steps", info.consolidation_steps);
    h5::attr(root, "H0_m", info.H0);
    h5::attr(root, "W0_m", info.W0);
    auto series = file.createGroup("series");
    write_series(series, result.series);
    auto snaps = file.createGroup("snapshots");
    for (std::size_t k = 0; k < result.snapshots.size(); ++k) {
      auto g = snaps.createGroup(fmt::format("{:04d}", k));
      write_snapshot(g, result.snapshots[k], true);
    }
  });
  write_file_atomically(dir / "results.xdmf", [&](std::ostream& x) { write_xdmf(x, result.snapshots); });
  write_file_atomically(dir / "series.csv", [&](std::ostream& out) { out << series_csv(result.series); });
}

}  // namespace bondlab::dem
