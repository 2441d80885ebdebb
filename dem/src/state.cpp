#include "bondlab/dem/state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace bondlab::dem {

EngineState capture(const Engine& engine) {
  EngineState s{
      engine.particles(),  engine.walls(), engine.contact_records(),    engine.bond_counts(), engine.time(),
      engine.steps_done(), false,          history_layout(engine.law())};
  return s;
}

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

// The contacts as the law reads them: the effects' history from the state when it has the same
// layout, from the declared initial values when the state has none.
std::vector<ContactRecord> contacts_for(const EngineState& state, const contactlaw::AnyLaw& law) {
  auto contacts = state.contacts;
  if (state.shear_history_is_force) {
    const double k_s = contactlaw::parameters_of(law).k_s;
    for (auto& c : contacts) c.state.u_s = k_s > 0.0 ? c.state.u_s / k_s : 0.0;
  }
  const auto layout = history_layout(law);
  if (!layout.extended) return contacts;
  if (!state.layout.extended) {
    const auto& effects = std::get<contactlaw::ExtendedLaw>(law).effects();
    for (auto& c : contacts) {
      c.state.u_r = 0.0;
      effects.initialise(c.state);
    }
    return contacts;
  }
  if (state.layout.names != layout.names) {
    throw std::invalid_argument("the saved contacts keep the history of the effects' variables " +
                                joined(state.layout.names) + ", the law's effects keep " +
                                joined(layout.names) + ": resume with the law the state was saved with");
  }
  return contacts;
}

}  // namespace

Engine restore_engine(const EngineState& state, const contactlaw::AnyLaw& law,
                      const EngineSettings& settings) {
  Engine engine(state.particles, state.walls, law, settings);
  engine.restore(contacts_for(state, law), state.counts, state.time, state.steps);
  return engine;
}

EngineState spatially_ordered(const EngineState& state) {
  // The nine per-disc arrays are permuted below; a field added to Particles must be added there.
  static_assert(sizeof(Particles) == 9 * sizeof(std::vector<double>), "permute every field of Particles");
  const Particles& p = state.particles;
  const std::size_t n = p.size();
  if (n == 0) return state;
  const double ymin = *std::min_element(p.y.begin(), p.y.end());
  const double strip = 2.0 * *std::max_element(p.r.begin(), p.r.end());
  std::vector<std::int64_t> band(n);
  for (std::size_t a = 0; a < n; ++a) {
    band[a] = strip > 0.0 ? static_cast<std::int64_t>(std::floor((p.y[a] - ymin) / strip)) : 0;
  }
  std::vector<std::int32_t> order(n);  // order[new] = old
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return band[a] != band[b] ? band[a] < band[b] : p.x[a] < p.x[b];
  });
  std::vector<std::int32_t> renamed(n);  // renamed[old] = new
  for (std::size_t k = 0; k < n; ++k) renamed[order[k]] = static_cast<std::int32_t>(k);

  EngineState out = state;
  const auto permute = [&](std::vector<double> Particles::*field) {
    const auto& from = p.*field;
    auto& to = out.particles.*field;
    for (std::size_t k = 0; k < n; ++k) to[k] = from[order[k]];
  };
  for (auto field : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy, &Particles::theta,
                     &Particles::omega, &Particles::r, &Particles::inv_mass, &Particles::inv_inertia}) {
    permute(field);
  }
  // A pair keeps its state when i and j trade places: the normal and the tangent both flip, and so
  // do the relative velocity and the force on j, so u_n, f_s and the reference gap are unchanged.
  // The rolling spring and moment resist θ_j − θ_i, which changes sign with the pair's order. (The
  // effects' history variables are taken to be symmetric in i and j, as every built-in one is.)
  for (auto& c : out.contacts) {
    c.i = renamed[c.i];
    c.j = renamed[c.j];
    if (c.i > c.j) {
      std::swap(c.i, c.j);
      c.state.u_r = -c.state.u_r;
      c.moment = -c.moment;
    }
  }
  std::sort(out.contacts.begin(), out.contacts.end(), [](const ContactRecord& a, const ContactRecord& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  return out;
}

}  // namespace bondlab::dem
