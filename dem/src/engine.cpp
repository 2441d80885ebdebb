// The engine's construction and what it answers between steps: the law (and a change of it),
// bond formation, energies, counts and records of the contacts, and a restore from them. The step
// itself and the list, partition and wall code live in files of their own (engine_internal.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "effect_laws.hpp"
#include "engine_internal.hpp"

namespace bondlab::dem {

namespace cl = bondlab::contactlaw;
using engine_detail::bytes;
using engine_detail::from_record;
using engine_detail::pair_key;
using engine_detail::to_record;

bool Engine::simd_contacts_active() const noexcept {
#ifdef BONDLAB_DEM_AVX2
  static const bool has_avx2 = __builtin_cpu_supports("avx2");  // the CPU does not change under a run
  return s_.simd_contacts && has_avx2;
#else
  return false;
#endif
}

std::string Engine::contact_kernel() const {
  const auto lanes = [&] {
    return "AVX2 lanes while intact bonds are at most " +
           std::to_string(static_cast<int>(100.0 * s_.simd_max_intact_share + 0.5)) +
           " % of the pairs, the scalar walk above";
  };
  const auto* extended = std::get_if<cl::ExtendedLaw>(&law_);
  if (extended != nullptr && s_.effect_fast_paths) {
    const unsigned bits = engine_detail::fast_effects_of(*extended);
    if (bits != 0) {
      std::string names;
      for (const auto& e : extended->effects())
        names += (names.empty() ? "" : ", ") + std::string(e.effect->name());
      const std::string law = "the base law with " + names + ", statically typed: ";
      const bool lanes_run_it =
          bits == engine_detail::kScatterBit || bits == engine_detail::kRollingFrictionBit;
      if (!simd_contacts_active() || !lanes_run_it) return law + "scalar walk";
      return law + lanes();
    }
  }
  if (extended != nullptr) {
    std::string names;
    for (const auto& e : extended->effects())
      names += (names.empty() ? "" : ", ") + std::string(e.effect->name());
    return "scalar walk: the AVX2 lanes run the base law only, and this law has effects (" +
           (names.empty() ? std::string("an empty list") : names) + ")";
  }
  if (!s_.simd_contacts) return "scalar walk (the SIMD kernel is switched off)";
  if (!simd_contacts_active()) return "scalar walk (this processor has no AVX2)";
  return "the base law: " + lanes();
}

ContactHistoryLayout history_layout(const cl::AnyLaw& law) {
  const auto* extended = std::get_if<cl::ExtendedLaw>(&law);
  if (extended == nullptr) return {};
  return {true, extended->effects().history_names()};
}

double critical_time_step_rolling(double min_inertia, double k_r) {
  if (!(k_r > 0.0) || !(min_inertia > 0.0)) return std::numeric_limits<double>::infinity();
  return 2.0 / std::sqrt(2.0 * k_r / min_inertia);
}

double critical_time_step(double min_mass, double k_n, double k_s, double k_wall) {
  const double omega2 = std::max({2.0 * k_n, 6.0 * k_s, k_wall}) / min_mass;
  return 2.0 / std::sqrt(omega2);
}

Engine::Engine(Particles particles, Walls walls, const cl::AnyLaw& law, EngineSettings settings)
    : p_(std::move(particles)), walls_(walls), law_(law), s_(settings) {
  if (std::holds_alternative<cl::ExtendedLaw>(law_)) history_ = History<cl::ExtendedState>{};
  if (!(s_.skin > 0.0)) throw std::invalid_argument("the Verlet skin must be positive");
  if (!(s_.local_damping >= 0.0 && s_.local_damping < 1.0)) {
    throw std::invalid_argument("local damping must lie in [0, 1)");
  }
  if (!(s_.contact_damping >= 0.0)) throw std::invalid_argument("contact damping must be >= 0");
  if (!(s_.thickness > 0.0)) throw std::invalid_argument("the disc thickness must be positive");
  const auto& lp = law_parameters();
  k_wall_ = s_.wall_k_n > 0.0 ? s_.wall_k_n : lp.k_c;
  const double k_n = std::visit([](const auto& l) { return l.normal_stiffness(); }, law_);
  const double k_s = std::visit([](const auto& l) { return l.shear_stiffness(); }, law_);
  double min_mass = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] > 0.0) min_mass = std::min(min_mass, 1.0 / p_.inv_mass[a]);
  }
  if (!std::isfinite(min_mass)) min_mass = 1.0;  // nothing moves freely: any step is stable
  dt_crit_ = dem::critical_time_step(min_mass, k_n, k_s, k_wall_);
  // A rolling spring (effects with a moment) has its own mode; the base law has none.
  const double k_r = std::visit([](const auto& l) { return l.rolling_stiffness(); }, law_);
  if (k_r > 0.0) {
    double min_inertia = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < p_.size(); ++a) {
      if (p_.inv_inertia[a] > 0.0) min_inertia = std::min(min_inertia, 1.0 / p_.inv_inertia[a]);
    }
    if (std::isfinite(min_inertia))
      dt_crit_ = std::min(dt_crit_, dem::critical_time_step_rolling(min_inertia, k_r));
  }
  if (s_.time_step > 0.0) {
    if (s_.time_step > dt_crit_) {
      std::ostringstream message;
      message << "time step " << s_.time_step << " s exceeds the critical time step " << dt_crit_
              << " s (2/omega_max of the smallest disc, k_n " << k_n << " N/m, k_s " << k_s << " N/m"
              << (k_r > 0.0 ? ", k_r " + std::to_string(k_r) + " N*m/rad" : std::string())
              << "); use at most " << s_.time_step_safety * dt_crit_ << " s";
      throw std::invalid_argument(message.str());
    }
    dt_ = s_.time_step;
  } else {
    if (!(s_.time_step_safety > 0.0 && s_.time_step_safety <= 1.0)) {
      throw std::invalid_argument("time step safety factor must lie in (0, 1]");
    }
    dt_ = s_.time_step_safety * dt_crit_;
  }
  const std::size_t n = p_.size();
  fx_.assign(n, 0.0);
  fy_.assign(n, 0.0);
  tq_.assign(n, 0.0);
  build_list();
}

void Engine::set_law(const cl::AnyLaw& law) {
  // Carry the states over to the new law's State type through the record form (a superset).
  AnyHistory next;
  if (std::holds_alternative<cl::ExtendedLaw>(law)) next = History<cl::ExtendedState>{};
  std::visit(
      [&](auto& to) {
        using To = typename std::decay_t<decltype(to.state)>::value_type;
        with_law([&](const auto&, const auto& from) {
          to.state.reserve(from.state.size());
          for (const auto& s : from.state) to.state.push_back(from_record<To>(to_record(s)));
        });
      },
      next);
  // From the base law to one with effects: the effects' history starts at its declared values.
  if (const auto* extended = std::get_if<cl::ExtendedLaw>(&law);
      extended && std::holds_alternative<cl::BondLaw>(law_)) {
    for (auto& s : std::get<History<cl::ExtendedState>>(next).state) extended->effects().initialise(s);
  }
  law_ = law;
  history_ = std::move(next);
  build_list();  // the damping coefficients depend on the law's k_n
}

std::int64_t Engine::count_intact_bonds() const {
  return with_law([](const auto&, const auto& h) {
    std::int64_t intact = 0;
    for (const auto& s : h.state) intact += s.status == cl::BondStatus::intact;
    return intact;
  });
}

std::int64_t Engine::bond_contacts(double gap_tolerance, std::uint64_t identity_offset) {
  return with_law([&](const auto& law, auto& h) {
    std::int64_t formed = 0;
    auto& state = h.state;
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      const std::int32_t i = ci_[k], j = cj_[k];
      const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i];
      const double overlap = p_.r[i] + p_.r[j] - std::sqrt(dx * dx + dy * dy);
      if (overlap < -gap_tolerance) continue;
      // The bond keeps the contact's shear force and its compression; across a gap it starts
      // stress-free (reference gap gap0), so bonding itself applies no force.
      // The pair identifies the bond for effects that draw a property per bond (strength scatter).
      auto bonded = law.bonded_state(std::max(overlap, 0.0),
                                     static_cast<std::uint64_t>(pair_key(i, j)) + identity_offset);
      if (bonded.status != cl::BondStatus::intact) {
        state[k].status = bonded.status;
        continue;
      }
      bonded.u_s = overlap > 0.0 ? state[k].u_s : 0.0;
      if constexpr (requires { bonded.u_r; }) bonded.u_r = overlap > 0.0 ? state[k].u_r : 0.0;
      state[k] = bonded;
      gap0_[k] = std::min(overlap, 0.0);
      ++formed;
    }
    formed_ += formed;
    intact_in_list_ = count_intact_bonds();
    return formed;
  });
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] > 0.0) e += 0.5 * (p_.vx[a] * p_.vx[a] + p_.vy[a] * p_.vy[a]) / p_.inv_mass[a];
    if (p_.inv_inertia[a] > 0.0) e += 0.5 * p_.omega[a] * p_.omega[a] / p_.inv_inertia[a];
  }
  return e;
}

double Engine::unbalanced_force_ratio() const {
  double net = 0.0, contact = 0.0;
  std::int64_t free = 0, touching = 0;
  for (std::size_t a = 0; a < p_.size(); ++a) {
    if (p_.inv_mass[a] <= 0.0) continue;
    net += std::hypot(fx_[a], fy_[a]);
    ++free;
  }
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    if (cfn_[k] == 0.0 && cfs_[k] == 0.0) continue;
    contact += std::hypot(cfn_[k], cfs_[k]);
    ++touching;
  }
  for (int w = 0; w < 4; ++w) {
    contact += walls_.force[w];
    touching += walls_.contacts[w];
  }
  if (touching == 0 || contact <= 0.0) return net > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  return (net / static_cast<double>(std::max<std::int64_t>(free, 1))) /
         (contact / static_cast<double>(touching));
}

std::int64_t Engine::disc_contacts() const {
  return with_law([&](const auto&, const auto& h) {
    std::int64_t count = 0;
    const auto& state = h.state;
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      const std::int32_t i = ci_[k], j = cj_[k];
      const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i], rs = p_.r[i] + p_.r[j];
      count += (dx * dx + dy * dy < rs * rs) || state[k].status == cl::BondStatus::intact;
    }
    return count;
  });
}

double Engine::coordination_number() const {
  return p_.size() == 0 ? 0.0 : 2.0 * static_cast<double>(disc_contacts()) / static_cast<double>(p_.size());
}

BondCounts Engine::bond_counts() const {
  BondCounts c;
  c.formed = formed_;
  c.broken_tension = broken_tension_;
  c.broken_shear = broken_shear_;
  c.crushed = crushed_;
  c.intact = count_intact_bonds();
  return c;
}

double Engine::elastic_energy() const {
  double e = with_law([&](const auto& law, const auto& h) {
    double sum = 0.0;
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      if (cfn_[k] == 0.0 && cfs_[k] == 0.0) continue;  // open, or at rest
      sum += law.elastic_energy(h.state[k]);
    }
    return sum;
  });
  if (walls_.active) {
    for (int w = 0; w < 4; ++w) {
      const bool vertical = w <= kRight;
      for (const std::int32_t a : near_wall_[w]) {
        const double c = vertical ? p_.x[a] : p_.y[a];
        const double pen = outward(w) * (c - walls_.pos[w]) + p_.r[a];
        if (pen > 0.0) e += 0.5 * k_wall_ * pen * pen;
      }
    }
  }
  return e;
}

std::size_t Engine::memory_bytes() const {
  std::size_t b = bytes(p_.x) + bytes(p_.y) + bytes(p_.vx) + bytes(p_.vy) + bytes(p_.theta) +
                  bytes(p_.omega) + bytes(p_.r) + bytes(p_.inv_mass) + bytes(p_.inv_inertia);
  with_law(
      [&](const auto&, const auto& h) { b += bytes(h.state) + bytes(h.cross_state) + bytes(h.new_state); });
  b += bytes(ci_) + bytes(cj_) + bytes(gap0_) + bytes(damping_) + bytes(cfs_) + bytes(cfn_) + bytes(cfm_) +
       bytes(mq_) + bytes(cross_m_) + bytes(i_begin_) + bytes(range_begin_) + bytes(cross_) +
       bytes(cross_begin_) + bytes(cross_by_j_) + bytes(cross_in_begin_) + bytes(cross_fx_) +
       bytes(cross_fy_) + bytes(cross_fs_) + bytes(cross_active_) + bytes(range_share_) +
       bytes(range_clock_) + bytes(range_tally_) + bytes(cross_ready_) + bytes(cross_owner_) +
       bytes(cross_fn_) + bytes(cross_gap0_) + bytes(candidate_count_);
  for (const auto& v : candidates_) b += bytes(v);
  for (const auto& v : near_wall_) b += bytes(v);
  for (int w = 0; w < 4; ++w) b += bytes(near_wall_begin_[w]) + bytes(wall_f_[w]) + bytes(wall_touch_[w]);
  b += bytes(fx_) + bytes(fy_) + bytes(tq_) + bytes(lanes_) + bytes(x_ref_) + bytes(y_ref_);
  b += bytes(cell_start_) + bytes(cell_items_) + bytes(scratch_) + bytes(new_i_) + bytes(new_j_) +
       bytes(new_gap0_);
  return b + sizeof(*this);
}

std::vector<ContactRecord> Engine::contact_records() const {
  std::vector<ContactRecord> out;
  with_law([&](const auto&, const auto& h) {
    for (std::size_t k = 0; k < ci_.size(); ++k) {
      const auto& s = h.state[k];
      const bool history = s.status != cl::BondStatus::unbonded;
      if (!history && cfn_[k] == 0.0 && cfs_[k] == 0.0 && s.u_n <= 0.0) continue;
      out.push_back({ci_[k], cj_[k], to_record(s), gap0_[k], cfn_[k], cfs_[k], cfm_.empty() ? 0.0 : cfm_[k]});
    }
  });
  return out;
}

void Engine::restore(const std::vector<ContactRecord>& records, const BondCounts& counts, double time,
                     std::int64_t steps) {
  ci_.clear();
  cj_.clear();
  gap0_.clear();
  with_law([&](const auto&, auto& h) {
    using State = typename std::decay_t<decltype(h.state)>::value_type;
    h.state.clear();
    for (const auto& c : records) h.state.push_back(from_record<State>(c.state));
  });
  for (const auto& c : records) {
    ci_.push_back(c.i);
    cj_.push_back(c.j);
    gap0_.push_back(c.gap0);
  }
  // Records come in list order and the build merges them as the previous list, so they must be
  // strictly increasing in (i, j). Unbonded records touch, hence lie within the cutoff, and the
  // build finds them again; bond histories are kept whatever the distance.
  const auto n = static_cast<std::int32_t>(p_.size());
  for (std::size_t k = 0; k < ci_.size(); ++k) {
    if (!(0 <= ci_[k] && ci_[k] < cj_[k] && cj_[k] < n)) {
      throw std::invalid_argument("a saved contact does not join two discs i < j of the state");
    }
  }
  for (std::size_t k = 1; k < ci_.size(); ++k) {
    if (pair_key(ci_[k - 1], cj_[k - 1]) >= pair_key(ci_[k], cj_[k])) {
      throw std::invalid_argument("saved contacts are not in strictly increasing (i, j) order");
    }
  }
  formed_ = counts.formed;
  broken_tension_ = counts.broken_tension;
  broken_shear_ = counts.broken_shear;
  crushed_ = counts.crushed;
  time_ = time;
  steps_ = steps;
  build_list();
  // Last forces are part of the record so that diagnostics before the first step are right.
  std::size_t r = 0;
  for (std::size_t k = 0; k < ci_.size() && r < records.size(); ++k) {
    if (ci_[k] == records[r].i && cj_[k] == records[r].j) {
      cfn_[k] = records[r].f_n;
      cfs_[k] = records[r].f_s;
      if (!cfm_.empty()) cfm_[k] = records[r].moment;
      ++r;
    }
  }
}

}  // namespace bondlab::dem
