#include "bondlab/campaign/trends.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace bondlab::campaign {
namespace {

// ---- trends (paper Section 3.3 findings), on the mean over every run at each (R_tb, σ3)
//
// With replicate specimens (seeds, law samples) each quantity is a mean with its sample standard
// deviation and count, and a comparison fails only beyond the replicate scatter: when the means
// contradict the claim by more than kScatter standard errors of the compared difference (sd/√n
// per mean, added in quadrature). A contradiction within the scatter is kept apart
// (`within_scatter`): the trend still passes, and the reader sees that the means lean the other
// way. A single specimen has no scatter: its comparisons are strict, as on the means.

// Two standard errors: about 95 % for a normal difference; with three replicates it is a one-sd
// margin of each mean (2/√3 ≈ 1.15 sd), which is how far a fourth specimen commonly lands.
constexpr double kScatter = 2.0;

// A quantity over the replicate runs of one cell: mean, sample sd (0 below two values) and count.
struct Estimate {
  double mean = kNaN, sd = 0.0;
  std::size_t n = 0;
  [[nodiscard]] double standard_error() const { return n > 1 ? sd / std::sqrt(static_cast<double>(n)) : 0.0; }
};

Estimate estimate(const std::vector<double>& values) {
  Estimate e;
  e.n = values.size();
  e.mean = mean(values);
  e.sd = values.size() > 1 ? standard_deviation(values) : 0.0;
  return e;
}

double quadrature(double a, double b) { return std::sqrt(a * a + b * b); }

std::string value(double v) { return fmt::format("{:.4g}", v); }
// "0.91 ± 0.03 (n = 3)"; a single run's value alone. `scale` and `unit` for display (kPa).
std::string described(const Estimate& e, double scale = 1.0, const char* unit = "") {
  if (e.n < 2) return value(e.mean * scale) + unit;
  return fmt::format("{:.4g}{} ± {:.2g} (n = {})", e.mean * scale, unit, e.sd * scale, e.n);
}
std::string described_kpa(const Estimate& e) { return described(e, 1e-3, " kPa"); }

// The verdict of one trend: undecided until evaluated, then failed by any check that fails beyond
// the replicate scatter (each kept in words with its numbers); checks that fail on the means but
// within the scatter are listed apart.
struct Verdict {
  std::optional<bool> pass;
  std::vector<std::string> failed, within_scatter;
  void evaluate() { pass = true; }
  // `margin` > 0 (or >= 0 where not `strict`): the means satisfy the claim by that much;
  // `standard_error`: that of the margin, from the replicates.
  void check(double margin, double standard_error, bool strict, const std::string& what) {
    if (strict ? margin > 0.0 : margin >= 0.0) return;
    if (standard_error > 0.0 && margin + kScatter * standard_error > 0.0) {
      within_scatter.push_back(what + " (within the replicate scatter: by " + value(-margin) + ", " +
                               value(kScatter) + " standard errors " + value(kScatter * standard_error) +
                               ")");
      return;
    }
    pass = false;
    failed.push_back(what);
  }
};

nlohmann::json trend(const std::string& id, const std::string& claim, const std::string& tolerance,
                     nlohmann::json numbers, const Verdict& verdict, const std::string& note = "") {
  nlohmann::json j{{"id", id}, {"claim", claim}, {"tolerance", tolerance}, {"numbers", std::move(numbers)}};
  j["pass"] = verdict.pass ? nlohmann::json(*verdict.pass) : nlohmann::json(nullptr);
  j["failed_checks"] = verdict.failed;
  j["within_scatter"] = verdict.within_scatter;
  if (!note.empty()) j["note"] = note;
  return j;
}

constexpr double kHardening = 0.95;  // residual/peak >= this: no softening (T1); <= this: softening (T2)
constexpr double kDilation = 1e-3;   // ε_v must rise by this after its minimum (T2)
constexpr double kResidual = 0.15;   // T4: |bonded residual − unbonded peak| / unbonded peak
constexpr double kCohesion = 3.0;    // T6: relative rise of c at least this × that of φ
const std::string kScatterRule =
    "; with replicates a comparison fails only when the means contradict it by more than 2 standard "
    "errors of the difference";

// One (R_tb, σ3) cell: every quantity over its replicate runs. The ratios are taken run by run
// (residual and peak of one specimen), then averaged.
struct Cell {
  bool present = false;
  Estimate peak_q, residual_q, min_ev, final_ev;
  Estimate residual_over_peak, softening, dilation;  // residual/peak, 1 − that, final − min ε_v
};

// The (R_tb, σ3) table of results the trends are read from, with the axes in increasing order.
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
                          {"n", c.peak_q.n},
                          {"peak_q_Pa", c.peak_q.mean},
                          {"peak_q_sd_Pa", c.peak_q.sd},
                          {"residual_q_Pa", c.residual_q.mean},
                          {"residual_q_sd_Pa", c.residual_q.sd},
                          {"residual_over_peak", c.residual_over_peak.mean},
                          {"residual_over_peak_sd", c.residual_over_peak.sd},
                          {"min_volumetric_strain", c.min_ev.mean},
                          {"min_volumetric_strain_sd", c.min_ev.sd},
                          {"final_volumetric_strain", c.final_ev.mean},
                          {"final_volumetric_strain_sd", c.final_ev.sd}};
  }
};

const std::string kIncomplete = "some (R_tb, sigma3) runs failed or are missing";

std::vector<std::size_t> increasing_order(const std::vector<AxisValue>& values) {
  std::vector<std::size_t> order(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return values[a].si < values[b].si; });
  return order;
}

// Every successful run's scalars in each (R_tb, σ3) cell, over its replicates.
std::vector<std::vector<Cell>> replicate_cells(const std::vector<RunRow>& rows, std::size_t rtb_axis,
                                               std::size_t s3_axis, std::size_t n_rtb, std::size_t n_s3) {
  std::vector<std::vector<Cell>> cell(n_rtb, std::vector<Cell>(n_s3));
  std::vector<std::vector<std::vector<const RunRow*>>> members(n_rtb,
                                                               std::vector<std::vector<const RunRow*>>(n_s3));
  for (const auto& row : rows)
    if (row.ok) members[row.spec->values[rtb_axis]][row.spec->values[s3_axis]].push_back(&row);
  for (std::size_t r = 0; r < n_rtb; ++r)
    for (std::size_t s = 0; s < n_s3; ++s) {
      std::vector<double> pq, rq, mn, fn, ratio, drop, dilation;
      for (const auto* m : members[r][s]) {
        const auto& x = m->scalars;
        pq.push_back(x.peak_q);
        rq.push_back(x.residual_q);
        mn.push_back(x.min_volumetric_strain);
        fn.push_back(x.final_volumetric_strain);
        ratio.push_back(x.residual_q / x.peak_q);
        drop.push_back(1.0 - ratio.back());
        dilation.push_back(x.final_volumetric_strain - x.min_volumetric_strain);
      }
      cell[r][s] = {.present = !pq.empty(),
                    .peak_q = estimate(pq),
                    .residual_q = estimate(rq),
                    .min_ev = estimate(mn),
                    .final_ev = estimate(fn),
                    .residual_over_peak = estimate(ratio),
                    .softening = estimate(drop),
                    .dilation = estimate(dilation)};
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
  g.cell = replicate_cells(rows, rtb_axis, s3_axis, g.rtb().size(), g.s3().size());
  for (const auto& row : g.cell)
    for (const auto& c : row) g.complete = g.complete && c.present;
  g.has_unbonded = g.rtb()[g.ri.front()].si == 0.0;
  g.has_bonded = g.rtb()[g.ri.back()].si > 0.0;
  return g;
}

// Checks of one estimate against a bound and of two estimates against each other, within the
// replicate scatter.
void at_least(Verdict& v, const Estimate& x, double bound, const std::string& what) {
  v.check(x.mean - bound, x.standard_error(), false, what);
}
void at_most(Verdict& v, const Estimate& x, double bound, const std::string& what) {
  v.check(bound - x.mean, x.standard_error(), false, what);
}
void below(Verdict& v, const Estimate& x, double bound, const std::string& what) {
  v.check(bound - x.mean, x.standard_error(), true, what);
}
void above(Verdict& v, const Estimate& x, const Estimate& y, const std::string& what) {
  v.check(x.mean - y.mean, quadrature(x.standard_error(), y.standard_error()), true, what);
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
      at_least(pass, c.residual_over_peak, kHardening,
               at + "residual/peak q = " + described(c.residual_over_peak) + " < 0.95 (softening)");
      below(pass, c.final_ev, 0.0,
            at + "final eps_v = " + described(c.final_ev) + " >= 0 (no net contraction)");
    }
  }
  return trend("T1", "unbonded (R_tb = 0): hardening (no softening after the peak) and contraction",
               "residual q >= 0.95 peak q and final eps_v < 0 at every sigma3" + kScatterRule, numbers, pass,
               note);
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
      const Estimate* previous = nullptr;
      for (const auto r : g.ri) {
        const auto& c = g.cell[r][s];
        auto p = g.point(r, s);
        p["softening"] = c.softening.mean;
        p["softening_sd"] = c.softening.sd;
        numbers.push_back(p);
        if (g.rtb()[r].si > 0.0) {
          const std::string at = "R_tb " + g.rtb()[r].text + ", sigma3 " + g.s3()[s].text + ": ";
          at_most(pass, c.residual_over_peak, kHardening,
                  at + "residual/peak q = " + described(c.residual_over_peak) + " > 0.95 (no softening)");
          if (previous)
            above(pass, c.softening, *previous,
                  at + "softening " + described(c.softening) + " not above " + described(*previous) +
                      " at the next lower R_tb");
          below(pass, c.min_ev, 0.0,
                at + "min eps_v = " + described(c.min_ev) + " >= 0 (no initial contraction)");
          at_least(pass, c.dilation, kDilation,
                   at + "final eps_v - min eps_v = " + described(c.dilation) + " < 0.001 (no dilation)");
        }
        previous = &c.softening;
      }
    }
  }
  return trend(
      "T2", "bonded: softening after a peak, stronger with R_tb, and dilation after an initial contraction",
      "residual q <= 0.95 peak q; softening 1 - residual/peak increases with R_tb at every sigma3; "
      "min eps_v < 0 and final eps_v >= min eps_v + 0.001" +
          kScatterRule,
      numbers, pass, note);
}

// T3 and T5: monotone in R_tb (increasing) and in sigma3 (T3 increasing, T5 decreasing).
template <class ValueOf>
nlohmann::json trend_monotone(const Grid& g, const char* id, const char* claim, const char* tolerance,
                              const std::string& quantity, ValueOf value_of, bool rises_with_s3,
                              double scale = 1.0, const char* unit = "") {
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
        const Estimate& v = value_of(g.cell[ri[a]][si[b]]);
        numbers.push_back(g.point(ri[a], si[b]));
        const std::string at = "R_tb " + g.rtb()[ri[a]].text + ", sigma3 " + g.s3()[si[b]].text + ": ";
        if (a > 0) {
          const Estimate& before = value_of(g.cell[ri[a - 1]][si[b]]);
          above(pass, v, before,
                at + quantity + " " + described(v, scale, unit) + " not above " +
                    described(before, scale, unit) + " at R_tb " + g.rtb()[ri[a - 1]].text);
        }
        if (b > 0) {
          const Estimate& before = value_of(g.cell[ri[a]][si[b - 1]]);
          const std::string what = at + quantity + " " + described(v, scale, unit) +
                                   (rises_with_s3 ? " not above " : " not below ") +
                                   described(before, scale, unit) + " at sigma3 " + g.s3()[si[b - 1]].text;
          if (rises_with_s3)
            above(pass, v, before, what);
          else
            above(pass, before, v, what);
        }
      }
  }
  return trend(id, claim, tolerance + kScatterRule, numbers, pass, note);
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
      const Estimate& unbonded = g.cell[g.ri.front()][s].peak_q;
      for (const auto r : g.ri) {
        if (g.rtb()[r].si == 0.0) continue;
        const Estimate& residual = g.cell[r][s].residual_q;
        const double u = unbonded.mean;
        const double difference = (residual.mean - u) / u;
        // Standard error of (R − U)/U from those of R and U (first order).
        const double se =
            quadrature(residual.standard_error(), residual.mean / u * unbonded.standard_error()) /
            std::fabs(u);
        numbers.push_back({{"rtb_N", g.rtb()[r].si},
                           {"sigma3_Pa", g.s3()[s].si},
                           {"bonded_residual_q_Pa", residual.mean},
                           {"bonded_residual_q_sd_Pa", residual.sd},
                           {"bonded_n", residual.n},
                           {"unbonded_peak_q_Pa", u},
                           {"unbonded_peak_q_sd_Pa", unbonded.sd},
                           {"unbonded_n", unbonded.n},
                           {"relative_difference", difference},
                           {"relative_difference_standard_error", se}});
        pass.check(kResidual - std::fabs(difference), se, false,
                   "R_tb " + g.rtb()[r].text + ", sigma3 " + g.s3()[s].text + ": residual q " +
                       described_kpa(residual) + " vs unbonded peak " + described_kpa(unbonded) + " (" +
                       value(100 * difference) + " %)");
      }
    }
  }
  return trend("T4", "bonded residual strength = unbonded peak strength at the same sigma3",
               "|bonded residual q - unbonded peak q| <= 15 % of the unbonded peak q" + kScatterRule, numbers,
               pass, note);
}

// The peak envelopes' c and φ per R_tb over the other axes, seeds and law samples (one envelope
// per family).
struct EnvelopeByRtb {
  std::vector<Estimate> c, phi;
};

EnvelopeByRtb envelope_by_rtb(const Grid& g, const std::vector<FamilyFit>& fits) {
  EnvelopeByRtb e{std::vector<Estimate>(g.rtb().size()), std::vector<Estimate>(g.rtb().size())};
  for (std::size_t r = 0; r < g.rtb().size(); ++r) {
    std::vector<double> c, phi;
    for (const auto& f : fits)
      if (f.family.values[g.rtb_axis] == r && f.peak.valid) {
        c.push_back(f.peak.c);
        phi.push_back(f.peak.phi_deg);
      }
    e.c[r] = estimate(c);
    e.phi[r] = estimate(phi);
  }
  return e;
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// (x_max − x_min)/|x_max| and its standard error (first order) from those of the two means.
std::pair<double, double> relative_rise(const Estimate& low, const Estimate& high) {
  const double rise = (high.mean - low.mean) / std::fabs(high.mean);
  const double se = quadrature(low.standard_error() / std::fabs(high.mean),
                               low.mean * high.standard_error() / (high.mean * high.mean));
  return {rise, se};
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
    all_fitted = all_fitted && std::isfinite(c_of[r].mean);
    numbers.push_back({{"rtb_N", g.rtb()[r].si},
                       {"n", c_of[r].n},
                       {"c_Pa", finite_or_null(c_of[r].mean)},
                       {"c_sd_Pa", finite_or_null(c_of[r].sd)},
                       {"phi_deg", finite_or_null(phi_of[r].mean)},
                       {"phi_sd_deg", finite_or_null(phi_of[r].sd)}});
  }
  if (!all_fitted)
    note = "needs a peak envelope (two or more sigma3) at two or more R_tb";
  else {
    pass.evaluate();
    for (std::size_t k = 1; k < ri.size(); ++k) {
      const std::string at = "R_tb " + g.rtb()[ri[k]].text + ": ";
      const std::string lower = " at R_tb " + g.rtb()[ri[k - 1]].text;
      above(pass, c_of[ri[k]], c_of[ri[k - 1]],
            at + "c " + described_kpa(c_of[ri[k]]) + " not above " + described_kpa(c_of[ri[k - 1]]) + lower);
      above(pass, phi_of[ri[k]], phi_of[ri[k - 1]],
            at + "phi " + described(phi_of[ri[k]], 1.0, " deg") + " not above " +
                described(phi_of[ri[k - 1]], 1.0, " deg") + lower);
    }
    const auto [c_rise, c_se] = relative_rise(c_of[ri.front()], c_of[ri.back()]);
    const auto [phi_rise, phi_se] = relative_rise(phi_of[ri.front()], phi_of[ri.back()]);
    numbers.push_back({{"relative_rise_c", c_rise},
                       {"relative_rise_c_standard_error", c_se},
                       {"relative_rise_phi", phi_rise},
                       {"relative_rise_phi_standard_error", phi_se}});
    pass.check(c_rise - kCohesion * phi_rise, quadrature(c_se, kCohesion * phi_se), false,
               "relative rise of c " + value(c_rise) + " < 3 x that of phi " + value(phi_rise));
  }
  return trend(
      "T6", "c and phi rise with R_tb, c far more than phi",
      "c and phi strictly increasing in R_tb; (c_max - c_min)/c_max >= 3 (phi_max - phi_min)/phi_max "
      "over the R_tb range (peak envelopes)" +
          kScatterRule,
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
      "peak q strictly increasing in R_tb at every sigma3 and in sigma3 at every R_tb", "peak q",
      [](const Cell& c) -> const Estimate& { return c.peak_q; }, true, 1e-3, " kPa"));
  out.push_back(trend_residual_is_unbonded_peak(g));
  out.push_back(trend_monotone(
      g, "T5", "dilation rises with R_tb and falls with sigma3",
      "final eps_v (dilation > 0) strictly increasing in R_tb and strictly decreasing in sigma3",
      "final eps_v", [](const Cell& c) -> const Estimate& { return c.final_ev; }, false));
  out.push_back(trend_envelope_rise(g, fits));
  return out;
}

}  // namespace bondlab::campaign
