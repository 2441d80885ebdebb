#include "bondlab/campaign/trends.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace bondlab::campaign {
namespace {

// ---- trends (paper Section 3.3 findings), on the mean over every run at each (R_tb, σ3)

struct Cell {
  bool present = false;
  double peak_q = 0, residual_q = 0, min_ev = 0, final_ev = 0;
};

// The verdict of one trend: undecided until evaluated, then failed by any check that fails (each
// failed check is kept, in words with its numbers).
struct Verdict {
  std::optional<bool> pass;
  std::vector<std::string> failed;
  void evaluate() { pass = true; }
  void check(bool ok, const std::string& what) {
    if (ok) return;
    pass = false;
    failed.push_back(what);
  }
};

std::string kpa(double pascal) { return fmt::format("{:.4g} kPa", pascal / 1e3); }
std::string value(double v) { return fmt::format("{:.4g}", v); }

nlohmann::json trend(const std::string& id, const std::string& claim, const std::string& tolerance,
                     nlohmann::json numbers, const Verdict& verdict, const std::string& note = "") {
  nlohmann::json j{{"id", id}, {"claim", claim}, {"tolerance", tolerance}, {"numbers", std::move(numbers)}};
  j["pass"] = verdict.pass ? nlohmann::json(*verdict.pass) : nlohmann::json(nullptr);
  j["failed_checks"] = verdict.failed;
  if (!note.empty()) j["note"] = note;
  return j;
}

constexpr double kHardening = 0.95;  // residual/peak >= this: no softening (T1); <= this: softening (T2)
constexpr double kDilation = 1e-3;   // ε_v must rise by this after its minimum (T2)
constexpr double kResidual = 0.15;   // T4: |bonded residual − unbonded peak| / unbonded peak
constexpr double kCohesion = 3.0;    // T6: relative rise of c at least this × that of φ

// The (R_tb, σ3) table of mean results the trends are read from, with the axes in increasing order.
struct Grid {
  std::size_t rtb_axis = 0;
  const std::vector<AxisValue>* rtb_values = nullptr;
  const std::vector<AxisValue>* s3_values = nullptr;
  std::vector<std::size_t> ri, si;  // axis indices in increasing order of value
  std::vector<std::vector<Cell>> cell;
  bool complete = true;
  bool has_unbonded = false, has_bonded = false;

  const std::vector<AxisValue>& rtb() const { return *rtb_values; }
  const std::vector<AxisValue>& s3() const { return *s3_values; }
  nlohmann::json point(std::size_t r, std::size_t s) const {
    const auto& c = cell[r][s];
    return nlohmann::json{{"rtb_N", rtb()[r].si},
                          {"sigma3_Pa", s3()[s].si},
                          {"peak_q_Pa", c.peak_q},
                          {"residual_q_Pa", c.residual_q},
                          {"residual_over_peak", c.residual_q / c.peak_q},
                          {"min_volumetric_strain", c.min_ev},
                          {"final_volumetric_strain", c.final_ev}};
  }
};

const std::string kIncomplete = "some (R_tb, sigma3) runs failed or are missing";

std::vector<std::size_t> increasing_order(const std::vector<AxisValue>& values) {
  std::vector<std::size_t> order(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return values[a].si < values[b].si; });
  return order;
}

// The mean of every successful run's scalars in each (R_tb, σ3) cell.
std::vector<std::vector<Cell>> mean_cells(const std::vector<RunRow>& rows, std::size_t rtb_axis,
                                          std::size_t s3_axis, std::size_t n_rtb, std::size_t n_s3) {
  std::vector<std::vector<Cell>> cell(n_rtb, std::vector<Cell>(n_s3));
  std::vector<std::vector<std::vector<const RunRow*>>> members(n_rtb,
                                                               std::vector<std::vector<const RunRow*>>(n_s3));
  for (const auto& row : rows)
    if (row.ok) members[row.spec->values[rtb_axis]][row.spec->values[s3_axis]].push_back(&row);
  for (std::size_t r = 0; r < n_rtb; ++r)
    for (std::size_t s = 0; s < n_s3; ++s) {
      std::vector<double> pq, rq, mn, fn;
      for (const auto* m : members[r][s]) {
        pq.push_back(m->scalars.peak_q);
        rq.push_back(m->scalars.residual_q);
        mn.push_back(m->scalars.min_volumetric_strain);
        fn.push_back(m->scalars.final_volumetric_strain);
      }
      cell[r][s] = {!pq.empty(), mean(pq), mean(rq), mean(mn), mean(fn)};
    }
  return cell;
}

Grid make_grid(const Plan& plan, const std::vector<RunRow>& rows, std::size_t rtb_axis, std::size_t s3_axis) {
  Grid g;
  g.rtb_axis = rtb_axis;
  g.rtb_values = &plan.axes[rtb_axis].values;
  g.s3_values = &plan.axes[s3_axis].values;
  g.ri = increasing_order(g.rtb());
  g.si = increasing_order(g.s3());
  g.cell = mean_cells(rows, rtb_axis, s3_axis, g.rtb().size(), g.s3().size());
  for (const auto& row : g.cell)
    for (const auto& c : row) g.complete = g.complete && c.present;
  g.has_unbonded = g.rtb()[g.ri.front()].si == 0.0;
  g.has_bonded = g.rtb()[g.ri.back()].si > 0.0;
  return g;
}

// T1: unbonded runs harden and contract.
nlohmann::json trend_unbonded_hardening(const Grid& g) {
  nlohmann::json numbers = nlohmann::json::array();
  Verdict pass;
  std::string note;
  if (!g.has_unbonded)
    note = "no R_tb = 0 runs";
  else if (!g.complete)
    note = kIncomplete;
  else {
    pass.evaluate();
    for (const auto s : g.si) {
      const auto& c = g.cell[g.ri.front()][s];
      numbers.push_back(g.point(g.ri.front(), s));
      const std::string at = "sigma3 " + g.s3()[s].text + ": ";
      pass.check(c.residual_q >= kHardening * c.peak_q,
                 at + "residual/peak q = " + value(c.residual_q / c.peak_q) + " < 0.95 (softening)");
      pass.check(c.final_ev < 0.0, at + "final eps_v = " + value(c.final_ev) + " >= 0 (no net contraction)");
    }
  }
  return trend("T1", "unbonded (R_tb = 0): hardening (no softening after the peak) and contraction",
               "residual q >= 0.95 peak q and final eps_v < 0 at every sigma3", numbers, pass, note);
}

// T2: bonded runs soften (more with R_tb) and dilate after an initial contraction.
nlohmann::json trend_bonded_softening(const Grid& g) {
  nlohmann::json numbers = nlohmann::json::array();
  Verdict pass;
  std::string note;
  if (!g.has_bonded)
    note = "no bonded runs";
  else if (!g.complete)
    note = kIncomplete;
  else {
    pass.evaluate();
    for (const auto s : g.si) {
      double previous_drop = -1.0;
      for (const auto r : g.ri) {
        const auto& c = g.cell[r][s];
        const double drop = 1.0 - c.residual_q / c.peak_q;
        auto p = g.point(r, s);
        p["softening"] = drop;
        numbers.push_back(p);
        if (g.rtb()[r].si > 0.0) {
          const std::string at = "R_tb " + g.rtb()[r].text + ", sigma3 " + g.s3()[s].text + ": ";
          pass.check(c.residual_q <= kHardening * c.peak_q,
                     at + "residual/peak q = " + value(c.residual_q / c.peak_q) + " > 0.95 (no softening)");
          pass.check(drop > previous_drop, at + "softening " + value(drop) + " not above " +
                                               value(previous_drop) + " at the next lower R_tb");
          pass.check(c.min_ev < 0.0,
                     at + "min eps_v = " + value(c.min_ev) + " >= 0 (no initial contraction)");
          pass.check(c.final_ev >= c.min_ev + kDilation, at + "final eps_v " + value(c.final_ev) +
                                                             " < min eps_v " + value(c.min_ev) + " + 0.001");
        }
        previous_drop = drop;
      }
    }
  }
  return trend(
      "T2", "bonded: softening after a peak, stronger with R_tb, and dilation after an initial contraction",
      "residual q <= 0.95 peak q; softening 1 - residual/peak increases with R_tb at every sigma3; "
      "min eps_v < 0 and final eps_v >= min eps_v + 0.001",
      numbers, pass, note);
}

// T3 and T5: monotone in R_tb (increasing) and in sigma3 (T3 increasing, T5 decreasing).
template <class ValueOf>
nlohmann::json trend_monotone(const Grid& g, const char* id, const char* claim, const char* tolerance,
                              const std::string& quantity, ValueOf value_of, bool rises_with_s3) {
  nlohmann::json numbers = nlohmann::json::array();
  Verdict pass;
  std::string note;
  if (!g.complete)
    note = kIncomplete;
  else if (g.rtb().size() < 2 || g.s3().size() < 2)
    note = "needs two or more values of R_tb and of sigma3";
  else {
    pass.evaluate();
    const auto& ri = g.ri;
    const auto& si = g.si;
    for (std::size_t a = 0; a < ri.size(); ++a)
      for (std::size_t b = 0; b < si.size(); ++b) {
        const double v = value_of(g.cell[ri[a]][si[b]]);
        numbers.push_back(g.point(ri[a], si[b]));
        const std::string at = "R_tb " + g.rtb()[ri[a]].text + ", sigma3 " + g.s3()[si[b]].text + ": ";
        if (a > 0) {
          const double before = value_of(g.cell[ri[a - 1]][si[b]]);
          pass.check(v > before, at + quantity + " " + value(v) + " not above " + value(before) +
                                     " at R_tb " + g.rtb()[ri[a - 1]].text);
        }
        if (b > 0) {
          const double before = value_of(g.cell[ri[a]][si[b - 1]]);
          pass.check(rises_with_s3 ? v > before : v < before,
                     at + quantity + " " + value(v) + (rises_with_s3 ? " not above " : " not below ") +
                         value(before) + " at sigma3 " + g.s3()[si[b - 1]].text);
        }
      }
  }
  return trend(id, claim, tolerance, numbers, pass, note);
}

// T4: the bonded residual strength is the unbonded peak strength at the same σ3.
nlohmann::json trend_residual_is_unbonded_peak(const Grid& g) {
  nlohmann::json numbers = nlohmann::json::array();
  Verdict pass;
  std::string note;
  if (!g.has_unbonded || !g.has_bonded)
    note = "needs R_tb = 0 and bonded runs";
  else if (!g.complete)
    note = kIncomplete;
  else {
    pass.evaluate();
    for (const auto s : g.si) {
      const double unbonded = g.cell[g.ri.front()][s].peak_q;
      for (const auto r : g.ri) {
        if (g.rtb()[r].si == 0.0) continue;
        const double residual = g.cell[r][s].residual_q;
        const double difference = (residual - unbonded) / unbonded;
        numbers.push_back({{"rtb_N", g.rtb()[r].si},
                           {"sigma3_Pa", g.s3()[s].si},
                           {"bonded_residual_q_Pa", residual},
                           {"unbonded_peak_q_Pa", unbonded},
                           {"relative_difference", difference}});
        pass.check(std::fabs(difference) <= kResidual, "R_tb " + g.rtb()[r].text + ", sigma3 " +
                                                           g.s3()[s].text + ": residual q " + kpa(residual) +
                                                           " vs unbonded peak " + kpa(unbonded) + " (" +
                                                           value(100 * difference) + " %)");
      }
    }
  }
  return trend("T4", "bonded residual strength = unbonded peak strength at the same sigma3",
               "|bonded residual q - unbonded peak q| <= 15 % of the unbonded peak q", numbers, pass, note);
}

// The peak envelopes' c and φ per R_tb, averaged over the other axes, seeds and law samples.
struct EnvelopeByRtb {
  std::vector<double> c, phi;
};

EnvelopeByRtb envelope_by_rtb(const Grid& g, const std::vector<FamilyFit>& fits) {
  EnvelopeByRtb e{std::vector<double>(g.rtb().size(), kNaN), std::vector<double>(g.rtb().size(), kNaN)};
  for (std::size_t r = 0; r < g.rtb().size(); ++r) {
    std::vector<double> c, phi;
    for (const auto& f : fits)
      if (f.family.values[g.rtb_axis] == r && f.peak.valid) {
        c.push_back(f.peak.c);
        phi.push_back(f.peak.phi_deg);
      }
    e.c[r] = mean(c);
    e.phi[r] = mean(phi);
  }
  return e;
}

// T6: on the peak envelopes, c and φ rise with R_tb, c far more than φ.
nlohmann::json trend_envelope_rise(const Grid& g, const std::vector<FamilyFit>& fits) {
  nlohmann::json numbers = nlohmann::json::array();
  Verdict pass;
  std::string note;
  const auto& ri = g.ri;
  const auto [c_of, phi_of] = envelope_by_rtb(g, fits);
  bool all_fitted = g.rtb().size() >= 2;
  for (const auto r : ri) {
    all_fitted = all_fitted && std::isfinite(c_of[r]);
    numbers.push_back(
        {{"rtb_N", g.rtb()[r].si},
         {"c_Pa", std::isfinite(c_of[r]) ? nlohmann::json(c_of[r]) : nlohmann::json(nullptr)},
         {"phi_deg", std::isfinite(phi_of[r]) ? nlohmann::json(phi_of[r]) : nlohmann::json(nullptr)}});
  }
  if (!all_fitted)
    note = "needs a peak envelope (two or more sigma3) at two or more R_tb";
  else {
    pass.evaluate();
    for (std::size_t k = 1; k < ri.size(); ++k) {
      const std::string at = "R_tb " + g.rtb()[ri[k]].text + ": ";
      const std::string lower = " at R_tb " + g.rtb()[ri[k - 1]].text;
      pass.check(c_of[ri[k]] > c_of[ri[k - 1]],
                 at + "c " + kpa(c_of[ri[k]]) + " not above " + kpa(c_of[ri[k - 1]]) + lower);
      pass.check(phi_of[ri[k]] > phi_of[ri[k - 1]], at + "phi " + value(phi_of[ri[k]]) + " deg not above " +
                                                        value(phi_of[ri[k - 1]]) + " deg" + lower);
    }
    const double c_rise = (c_of[ri.back()] - c_of[ri.front()]) / std::fabs(c_of[ri.back()]);
    const double phi_rise = (phi_of[ri.back()] - phi_of[ri.front()]) / std::fabs(phi_of[ri.back()]);
    numbers.push_back({{"relative_rise_c", c_rise}, {"relative_rise_phi", phi_rise}});
    pass.check(c_rise >= kCohesion * phi_rise,
               "relative rise of c " + value(c_rise) + " < 3 x that of phi " + value(phi_rise));
  }
  return trend(
      "T6", "c and phi rise with R_tb, c far more than phi",
      "c and phi strictly increasing in R_tb; (c_max - c_min)/c_max >= 3 (phi_max - phi_min)/phi_max "
      "over the R_tb range (peak envelopes)",
      numbers, pass, note);
}

}  // namespace

nlohmann::json evaluate_trends(const Plan& plan, const std::vector<RunRow>& rows,
                               const std::vector<FamilyFit>& fits) {
  nlohmann::json out = nlohmann::json::array();
  const auto rtb_axis = plan.axis_index("rtb");
  const auto s3_axis = plan.axis_index("biaxial.sigma3");
  if (!rtb_axis || !s3_axis) {
    for (const char* id : {"T1", "T2", "T3", "T4", "T5", "T6"})
      out.push_back(
          trend(id, "", "", nlohmann::json::object(), Verdict{}, "needs an rtb axis and a sigma3 axis"));
    return out;
  }
  const Grid g = make_grid(plan, rows, *rtb_axis, *s3_axis);
  out.push_back(trend_unbonded_hardening(g));
  out.push_back(trend_bonded_softening(g));
  out.push_back(trend_monotone(
      g, "T3", "peak strength rises with R_tb and with sigma3",
      "peak q strictly increasing in R_tb at every sigma3 and in sigma3 at every R_tb", "peak q [Pa]",
      [](const Cell& c) { return c.peak_q; }, true));
  out.push_back(trend_residual_is_unbonded_peak(g));
  out.push_back(trend_monotone(
      g, "T5", "dilation rises with R_tb and falls with sigma3",
      "final eps_v (dilation > 0) strictly increasing in R_tb and strictly decreasing in sigma3",
      "final eps_v", [](const Cell& c) { return c.final_ev; }, false));
  out.push_back(trend_envelope_rise(g, fits));
  return out;
}

}  // namespace bondlab::campaign
