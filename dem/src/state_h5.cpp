#include "state_h5.hpp"

#include "h5.hpp"

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;

namespace {

constexpr const char* kHistoryNames = "contact_history_names";  // comma-separated, in slot order
constexpr const char* kHistoryCount = "contact_history_count";

// The extended part of the records: the rolling spring and moment, each history variable by name.
void write_extended(H5::Group& g, const std::vector<ContactRecord>& contacts,
                    const ContactHistoryLayout& layout) {
  std::vector<double> u_r, moment;
  for (const auto& c : contacts) {
    u_r.push_back(c.state.u_r);
    moment.push_back(c.moment);
  }
  h5::write(g, "contact_u_r", u_r);
  h5::write(g, "contact_moment", moment);
  std::string names;
  for (std::size_t v = 0; v < layout.names.size(); ++v) {
    std::vector<double> column;
    column.reserve(contacts.size());
    for (const auto& c : contacts) column.push_back(c.state.history[v]);
    h5::write(g, "contact_history." + layout.names[v], column);
    names += (v == 0 ? "" : ",") + layout.names[v];
  }
  h5::attr(g, kHistoryNames, names);
  h5::attr(g, kHistoryCount, static_cast<std::int64_t>(layout.names.size()));
}

void read_extended(const H5::Group& g, std::vector<ContactRecord>& contacts, ContactHistoryLayout& layout) {
  layout = {};
  if (!g.nameExists("contact_u_r")) return;
  layout.extended = true;
  const auto u_r = h5::read<double>(g, "contact_u_r");
  const auto moment = h5::read<double>(g, "contact_moment");
  if (u_r.size() != contacts.size() || moment.size() != contacts.size())
    throw H5::Exception("read", "contact arrays differ in length");
  const std::int64_t count = g.attrExists(kHistoryCount) ? h5::read_int(g, kHistoryCount) : 0;
  if (count < 0 || count > static_cast<std::int64_t>(contactlaw::kEffectHistoryCapacity))
    throw H5::Exception("read", "more contact history variables than a contact holds");
  const std::string names = count > 0 ? h5::read_string(g, kHistoryNames) : "";
  for (std::size_t from = 0; from < names.size();) {
    const auto comma = names.find(',', from);
    layout.names.push_back(names.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    from = comma == std::string::npos ? names.size() : comma + 1;
  }
  if (layout.names.size() != static_cast<std::size_t>(count))
    throw H5::Exception("read", "the contact history names do not match their count");
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    contacts[k].state.u_r = u_r[k];
    contacts[k].moment = moment[k];
  }
  for (std::size_t v = 0; v < layout.names.size(); ++v) {
    const auto column = h5::read<double>(g, "contact_history." + layout.names[v]);
    if (column.size() != contacts.size()) throw H5::Exception("read", "contact arrays differ in length");
    for (std::size_t k = 0; k < contacts.size(); ++k) contacts[k].state.history[v] = column[k];
  }
}

}  // namespace

void write_contacts(H5::Group& g, const std::vector<ContactRecord>& contacts,
                    const ContactHistoryLayout& layout) {
  std::vector<std::int32_t> ci, cj;
  std::vector<double> u_n, u_s, slip, u_n_at_event, peak_at_break, gap0, fn, fs;
  std::vector<std::uint8_t> status;
  for (const auto& c : contacts) {
    ci.push_back(c.i);
    cj.push_back(c.j);
    u_n.push_back(c.state.u_n);
    u_s.push_back(c.state.u_s);
    slip.push_back(c.state.slip);
    u_n_at_event.push_back(c.state.u_n_at_event);
    peak_at_break.push_back(c.state.peak_at_break);
    status.push_back(static_cast<std::uint8_t>(c.state.status));
    gap0.push_back(c.gap0);
    fn.push_back(c.f_n);
    fs.push_back(c.f_s);
  }
  h5::write(g, "contact_i", ci);
  h5::write(g, "contact_j", cj);
  h5::write(g, "contact_u_n", u_n);
  h5::write(g, "contact_u_s", u_s);
  h5::write(g, "contact_slip", slip);
  h5::write(g, "contact_u_n_at_event", u_n_at_event);
  h5::write(g, "contact_peak_at_break", peak_at_break);
  h5::write(g, "contact_status", status);
  h5::write(g, "contact_gap0", gap0);
  h5::write(g, "contact_f_n", fn);
  h5::write(g, "contact_f_s", fs);
  if (layout.extended) write_extended(g, contacts, layout);
}

std::vector<ContactRecord> read_contacts(const H5::Group& g, std::size_t discs, bool* shear_is_force,
                                         ContactHistoryLayout* layout) {
  const auto ci = h5::read<std::int32_t>(g, "contact_i");
  const auto cj = h5::read<std::int32_t>(g, "contact_j");
  const auto u_n = h5::read<double>(g, "contact_u_n");
  const bool legacy = !g.nameExists("contact_u_s") && g.nameExists("contact_spring_f_s");
  if (legacy && shear_is_force == nullptr) {
    throw H5::Exception("read", "contacts written by an earlier bondlab (shear force, not u_s)");
  }
  if (shear_is_force != nullptr) *shear_is_force = legacy;
  const auto spring = h5::read<double>(g, legacy ? "contact_spring_f_s" : "contact_u_s");
  const std::size_t m0 = ci.size();
  const auto optional = [&](const char* name) {
    return legacy ? std::vector<double>(m0, 0.0) : h5::read<double>(g, name);
  };
  const auto slip = optional("contact_slip");
  const auto u_n_at_event = optional("contact_u_n_at_event");
  const auto peak_at_break = optional("contact_peak_at_break");
  const auto status = h5::read<std::uint8_t>(g, "contact_status");
  const auto gap0 = h5::read<double>(g, "contact_gap0");
  const auto fn = h5::read<double>(g, "contact_f_n");
  const auto fs = h5::read<double>(g, "contact_f_s");
  const std::size_t m = ci.size();
  if (cj.size() != m || u_n.size() != m || spring.size() != m || status.size() != m || gap0.size() != m ||
      fn.size() != m || fs.size() != m || slip.size() != m || u_n_at_event.size() != m ||
      peak_at_break.size() != m) {
    throw H5::Exception("read", "contact arrays differ in length");
  }
  std::vector<ContactRecord> out;
  out.reserve(m);
  for (std::size_t k = 0; k < m; ++k) {
    if (ci[k] < 0 || cj[k] <= ci[k] || static_cast<std::size_t>(cj[k]) >= discs || status[k] > 4) {
      throw H5::Exception("read", "contact " + std::to_string(k) + " is not a valid pair");
    }
    cl::ExtendedState state;
    state.u_n = u_n[k];
    state.u_s = spring[k];
    state.status = static_cast<cl::BondStatus>(status[k]);
    state.slip = slip[k];
    state.u_n_at_event = u_n_at_event[k];
    state.peak_at_break = peak_at_break[k];
    out.push_back({ci[k], cj[k], state, gap0[k], fn[k], fs[k]});
  }
  ContactHistoryLayout found;
  read_extended(g, out, found);
  if (layout != nullptr) *layout = found;
  return out;
}

void write_state(H5::Group& g, const EngineState& s) {
  const auto& p = s.particles;
  h5::write(g, "x", p.x);
  h5::write(g, "y", p.y);
  h5::write(g, "vx", p.vx);
  h5::write(g, "vy", p.vy);
  h5::write(g, "theta", p.theta);
  h5::write(g, "omega", p.omega);
  h5::write(g, "r", p.r);
  h5::write(g, "inv_mass", p.inv_mass);
  h5::write(g, "inv_inertia", p.inv_inertia);
  const std::vector<double> wall_pos(s.walls.pos.begin(), s.walls.pos.end());
  const std::vector<double> wall_vel(s.walls.vel.begin(), s.walls.vel.end());
  const std::vector<double> wall_force(s.walls.force.begin(), s.walls.force.end());
  const std::vector<std::int32_t> wall_contacts(s.walls.contacts.begin(), s.walls.contacts.end());
  const std::vector<double> wall_integral(s.walls.servo_integral.begin(), s.walls.servo_integral.end());
  h5::write(g, "wall_servo_integral", wall_integral);
  h5::write(g, "wall_position", wall_pos);
  h5::write(g, "wall_velocity", wall_vel);
  h5::write(g, "wall_force", wall_force);
  h5::write(g, "wall_contacts", wall_contacts);
  const std::vector<double> wall_damping(s.walls.damping.begin(), s.walls.damping.end());
  h5::write(g, "wall_damping", wall_damping);
  write_contacts(g, s.contacts, s.layout);
  h5::attr(g, "walls_active", static_cast<std::int64_t>(s.walls.active));
  h5::attr(g, "bonds_formed", s.counts.formed);
  h5::attr(g, "bonds_broken_tension", s.counts.broken_tension);
  h5::attr(g, "bonds_broken_shear", s.counts.broken_shear);
  h5::attr(g, "bonds_crushed", s.counts.crushed);
  h5::attr(g, "time", s.time);
  h5::attr(g, "steps", s.steps);
}

std::size_t read_kinematics(const H5::Group& g, Particles& p) {
  p.x = h5::read<double>(g, "x");
  p.y = h5::read<double>(g, "y");
  p.vx = h5::read<double>(g, "vx");
  p.vy = h5::read<double>(g, "vy");
  p.theta = h5::read<double>(g, "theta");
  p.omega = h5::read<double>(g, "omega");
  p.r = h5::read<double>(g, "r");
  const std::size_t n = p.x.size();
  for (const auto* v : {&p.y, &p.vx, &p.vy, &p.theta, &p.omega, &p.r}) {
    if (v->size() != n) throw H5::Exception("read", "particle arrays differ in length");
  }
  return n;
}

EngineState read_state(const H5::Group& g) {
  EngineState s;
  auto& p = s.particles;
  const std::size_t n = read_kinematics(g, p);
  p.inv_mass = h5::read<double>(g, "inv_mass");
  p.inv_inertia = h5::read<double>(g, "inv_inertia");
  if (p.inv_mass.size() != n || p.inv_inertia.size() != n) {
    throw H5::Exception("read", "particle arrays differ in length");
  }
  const auto pos = h5::read<double>(g, "wall_position");
  const auto vel = h5::read<double>(g, "wall_velocity");
  const auto force = h5::read<double>(g, "wall_force");
  const auto contacts = h5::read<std::int32_t>(g, "wall_contacts");
  const auto integral = h5::read<double>(g, "wall_servo_integral");
  if (pos.size() != 4 || vel.size() != 4 || force.size() != 4 || contacts.size() != 4 ||
      integral.size() != 4) {
    throw H5::Exception("read", "wall arrays must have 4 entries");
  }
  // Files written before the servo counted the wall dashpots have none: zero, as without damping.
  std::vector<double> damping(4, 0.0);
  if (g.nameExists("wall_damping")) damping = h5::read<double>(g, "wall_damping");
  if (damping.size() != 4) throw H5::Exception("read", "wall arrays must have 4 entries");
  for (int w = 0; w < 4; ++w) {
    s.walls.damping[w] = damping[w];
    s.walls.pos[w] = pos[w];
    s.walls.vel[w] = vel[w];
    s.walls.force[w] = force[w];
    s.walls.contacts[w] = contacts[w];
    s.walls.servo_integral[w] = integral[w];
  }
  s.walls.active = h5::read_int(g, "walls_active") != 0;
  s.contacts = read_contacts(g, n, &s.shear_history_is_force, &s.layout);
  s.counts.formed = h5::read_int(g, "bonds_formed");
  s.counts.broken_tension = h5::read_int(g, "bonds_broken_tension");
  s.counts.broken_shear = h5::read_int(g, "bonds_broken_shear");
  s.counts.crushed = h5::read_int(g, "bonds_crushed");
  s.time = h5::read_double(g, "time");
  s.steps = h5::read_int(g, "steps");
  return s;
}

}  // namespace bondlab::dem
