#include "bondlab/campaign/trends.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

std::string kpa(double pascal) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g kPa", pascal / 1e3);
  return text;
}
std::string value(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

nlohmann::json trend(const std::string& id, const std::string& claim, const std::string& tolerance,
                     nlohmann::json numbers, const Verdict& verdict, const std::string& note = "") {
  nlohmann::json j{{"id", id}, {"claim", claim}, {"tolerance", tolerance}, {"numbers", std::move(numbers)}};
  j["pass"] = verdict.pass ? nlohmann::json(*verdict.pass) : nlohmann::json(nullptr);
  j["failed_checks"] = verdict.failed;
  if (!note.empty()) j["note"] = note;
  return j;
}

}  // namespace

nlohmann::json evaluate_trends(const Plan& plan, const std::vector<RunRow>& rows,
                               const std::vector<FamilyFit>& fits) {
  constexpr double kHardening = 0.95;  // residual/peak >= this: no softening (T1); <= this: softening (T2)
  constexpr double kDilation = 1e-3;   // ε_v must rise by this after its minimum (T2)
  constexpr double kResidual = 0.15;   // T4: |bonded residual − unbonded peak| / unbonded peak
  constexpr double kCohesion = 3.0;    // T6: relative rise of c at least this × that of φ
  nlohmann::json out = nlohmann::json::array();
  const auto rtb_axis = plan.axis_index("rtb");
  const auto s3_axis = plan.axis_index("biaxial.sigma3");
  if (!rtb_axis || !s3_axis) {
    for (const char* id : {"T1", "T2", "T3", "T4", "T5", "T6"})
      out.push_back(
          trend(id, "", "", nlohmann::json::object(), Verdict{}, "needs an rtb axis and a sigma3 axis"));
    return out;
  }
  const auto& rtb = plan.axes[*rtb_axis].values;
  const auto& s3 = plan.axes[*s3_axis].values;
  // Axis values in increasing order.
  std::vector<std::size_t> ri(rtb.size()), si(s3.size());
  for (std::size_t k = 0; k < ri.size(); ++k) ri[k] = k;
  for (std::size_t k = 0; k < si.size(); ++k) si[k] = k;
  std::sort(ri.begin(), ri.end(), [&](auto a, auto b) { return rtb[a].si < rtb[b].si; });
  std::sort(si.begin(), si.end(), [&](auto a, auto b) { return s3[a].si < s3[b].si; });
  std::vector<std::vector<Cell>> cell(rtb.size(), std::vector<Cell>(s3.size()));
  {
    std::vector<std::vector<std::vector<const RunRow*>>> members(
        rtb.size(), std::vector<std::vector<const RunRow*>>(s3.size()));
    for (const auto& row : rows)
      if (row.ok) members[row.spec->values[*rtb_axis]][row.spec->values[*s3_axis]].push_back(&row);
    for (std::size_t r = 0; r < rtb.size(); ++r)
      for (std::size_t s = 0; s < s3.size(); ++s) {
        std::vector<double> pq, rq, mn, fn;
        for (const auto* m : members[r][s]) {
          pq.push_back(m->scalars.peak_q);
          rq.push_back(m->scalars.residual_q);
          mn.push_back(m->scalars.min_volumetric_strain);
          fn.push_back(m->scalars.final_volumetric_strain);
        }
        cell[r][s] = {!pq.empty(), mean(pq), mean(rq), mean(mn), mean(fn)};
      }
  }
  const auto point = [&](std::size_t r, std::size_t s) {
    const auto& c = cell[r][s];
    return nlohmann::json{{"rtb_N", rtb[r].si},
                          {"sigma3_Pa", s3[s].si},
                          {"peak_q_Pa", c.peak_q},
                          {"residual_q_Pa", c.residual_q},
                          {"residual_over_peak", c.residual_q / c.peak_q},
                          {"min_volumetric_strain", c.min_ev},
                          {"final_volumetric_strain", c.final_ev}};
  };
  bool complete = true;
  for (const auto& row : cell)
    for (const auto& c : row) complete = complete && c.present;
  const std::string incomplete = "some (R_tb, sigma3) runs failed or are missing";
  const bool has_unbonded = rtb[ri.front()].si == 0.0;
  const bool has_bonded = rtb[ri.back()].si > 0.0;

  // T1
  {
    nlohmann::json numbers = nlohmann::json::array();
    Verdict pass;
    std::string note;
    if (!has_unbonded)
      note = "no R_tb = 0 runs";
    else if (!complete)
      note = incomplete;
    else {
      pass.evaluate();
      for (const auto s : si) {
        const auto& c = cell[ri.front()][s];
        numbers.push_back(point(ri.front(), s));
        const std::string at = "sigma3 " + s3[s].text + ": ";
        pass.check(c.residual_q >= kHardening * c.peak_q,
                   at + "residual/peak q = " + value(c.residual_q / c.peak_q) + " < 0.95 (softening)");
        pass.check(c.final_ev < 0.0,
                   at + "final eps_v = " + value(c.final_ev) + " >= 0 (no net contraction)");
      }
    }
    out.push_back(trend("T1", "unbonded (R_tb = 0): hardening (no softening after the peak) and contraction",
                        "residual q >= 0.95 peak q and final eps_v < 0 at every sigma3", numbers, pass,
                        note));
  }
  // T2
  {
    nlohmann::json numbers = nlohmann::json::array();
    Verdict pass;
    std::string note;
    if (!has_bonded)
      note = "no bonded runs";
    else if (!complete)
      note = incomplete;
    else {
      pass.evaluate();
      for (const auto s : si) {
        double previous_drop = -1.0;
        for (const auto r : ri) {
          const auto& c = cell[r][s];
          const double drop = 1.0 - c.residual_q / c.peak_q;
          auto p = point(r, s);
          p["softening"] = drop;
          numbers.push_back(p);
          if (rtb[r].si > 0.0) {
            const std::string at = "R_tb " + rtb[r].text + ", sigma3 " + s3[s].text + ": ";
            pass.check(c.residual_q <= kHardening * c.peak_q,
                       at + "residual/peak q = " + value(c.residual_q / c.peak_q) + " > 0.95 (no softening)");
            pass.check(drop > previous_drop, at + "softening " + value(drop) + " not above " +
                                                 value(previous_drop) + " at the next lower R_tb");
            pass.check(c.min_ev < 0.0,
                       at + "min eps_v = " + value(c.min_ev) + " >= 0 (no initial contraction)");
            pass.check(
                c.final_ev >= c.min_ev + kDilation,
                at + "final eps_v " + value(c.final_ev) + " < min eps_v " + value(c.min_ev) + " + 0.001");
          }
          previous_drop = drop;
        }
      }
    }
    out.push_back(trend(
        "T2", "bonded: softening after a peak, stronger with R_tb, and dilation after an initial contraction",
        "residual q <= 0.95 peak q; softening 1 - residual/peak increases with R_tb at every sigma3; "
        "min eps_v < 0 and final eps_v >= min eps_v + 0.001",
        numbers, pass, note));
  }
  // T3 and T5: monotone in R_tb (increasing) and in sigma3 (T3 increasing, T5 decreasing).
  const auto monotone = [&](const char* id, const char* claim, const char* tolerance,
                            const std::string& quantity, auto value_of, bool rises_with_s3) {
    nlohmann::json numbers = nlohmann::json::array();
    Verdict pass;
    std::string note;
    if (!complete)
      note = incomplete;
    else if (rtb.size() < 2 || s3.size() < 2)
      note = "needs two or more values of R_tb and of sigma3";
    else {
      pass.evaluate();
      for (std::size_t a = 0; a < ri.size(); ++a)
        for (std::size_t b = 0; b < si.size(); ++b) {
          const double v = value_of(cell[ri[a]][si[b]]);
          numbers.push_back(point(ri[a], si[b]));
          const std::string at = "R_tb " + rtb[ri[a]].text + ", sigma3 " + s3[si[b]].text + ": ";
          if (a > 0) {
            const double before = value_of(cell[ri[a - 1]][si[b]]);
            pass.check(v > before, at + quantity + " " + value(v) + " not above " + value(before) +
                                       " at R_tb " + rtb[ri[a - 1]].text);
          }
          if (b > 0) {
            const double before = value_of(cell[ri[a]][si[b - 1]]);
            pass.check(rises_with_s3 ? v > before : v < before,
                       at + quantity + " " + value(v) + (rises_with_s3 ? " not above " : " not below ") +
                           value(before) + " at sigma3 " + s3[si[b - 1]].text);
          }
        }
    }
    out.push_back(trend(id, claim, tolerance, numbers, pass, note));
  };
  monotone(
      "T3", "peak strength rises with R_tb and with sigma3",
      "peak q strictly increasing in R_tb at every sigma3 and in sigma3 at every R_tb", "peak q [Pa]",
      [](const Cell& c) { return c.peak_q; }, true);
  // T4
  {
    nlohmann::json numbers = nlohmann::json::array();
    Verdict pass;
    std::string note;
    if (!has_unbonded || !has_bonded)
      note = "needs R_tb = 0 and bonded runs";
    else if (!complete)
      note = incomplete;
    else {
      pass.evaluate();
      for (const auto s : si) {
        const double unbonded = cell[ri.front()][s].peak_q;
        for (const auto r : ri) {
          if (rtb[r].si == 0.0) continue;
          const double difference = (cell[r][s].residual_q - unbonded) / unbonded;
          numbers.push_back({{"rtb_N", rtb[r].si},
                             {"sigma3_Pa", s3[s].si},
                             {"bonded_residual_q_Pa", cell[r][s].residual_q},
                             {"unbonded_peak_q_Pa", unbonded},
                             {"relative_difference", difference}});
          pass.check(std::fabs(difference) <= kResidual, "R_tb " + rtb[r].text + ", sigma3 " + s3[s].text +
                                                             ": residual q " + kpa(cell[r][s].residual_q) +
                                                             " vs unbonded peak " + kpa(unbonded) + " (" +
                                                             value(100 * difference) + " %)");
        }
      }
    }
    out.push_back(trend("T4", "bonded residual strength = unbonded peak strength at the same sigma3",
                        "|bonded residual q - unbonded peak q| <= 15 % of the unbonded peak q", numbers, pass,
                        note));
  }
  monotone(
      "T5", "dilation rises with R_tb and falls with sigma3",
      "final eps_v (dilation > 0) strictly increasing in R_tb and strictly decreasing in sigma3",
      "final eps_v", [](const Cell& c) { return c.final_ev; }, false);
  // T6: on the peak envelopes, averaged per R_tb over the other axes, seeds and law samples.
  {
    nlohmann::json numbers = nlohmann::json::array();
    Verdict pass;
    std::string note;
    std::vector<double> c_of(rtb.size(), kNaN), phi_of(rtb.size(), kNaN);
    for (std::size_t r = 0; r < rtb.size(); ++r) {
      std::vector<double> c, phi;
      for (const auto& f : fits)
        if (f.family.values[*rtb_axis] == r && f.peak.valid) {
          c.push_back(f.peak.c);
          phi.push_back(f.peak.phi_deg);
        }
      c_of[r] = mean(c);
      phi_of[r] = mean(phi);
    }
    bool all_fitted = rtb.size() >= 2;
    for (const auto r : ri) {
      all_fitted = all_fitted && std::isfinite(c_of[r]);
      numbers.push_back(
          {{"rtb_N", rtb[r].si},
           {"c_Pa", std::isfinite(c_of[r]) ? nlohmann::json(c_of[r]) : nlohmann::json(nullptr)},
           {"phi_deg", std::isfinite(phi_of[r]) ? nlohmann::json(phi_of[r]) : nlohmann::json(nullptr)}});
    }
    if (!all_fitted)
      note = "needs a peak envelope (two or more sigma3) at two or more R_tb";
    else {
      pass.evaluate();
      for (std::size_t k = 1; k < ri.size(); ++k) {
        const std::string at = "R_tb " + rtb[ri[k]].text + ": ";
        pass.check(c_of[ri[k]] > c_of[ri[k - 1]], at + "c " + kpa(c_of[ri[k]]) + " not above " +
                                                      kpa(c_of[ri[k - 1]]) + " at R_tb " +
                                                      rtb[ri[k - 1]].text);
        pass.check(phi_of[ri[k]] > phi_of[ri[k - 1]], at + "phi " + value(phi_of[ri[k]]) + " deg not above " +
                                                          value(phi_of[ri[k - 1]]) + " deg at R_tb " +
                                                          rtb[ri[k - 1]].text);
      }
      const double c_rise = (c_of[ri.back()] - c_of[ri.front()]) / std::fabs(c_of[ri.back()]);
      const double phi_rise = (phi_of[ri.back()] - phi_of[ri.front()]) / std::fabs(phi_of[ri.back()]);
      numbers.push_back({{"relative_rise_c", c_rise}, {"relative_rise_phi", phi_rise}});
      pass.check(c_rise >= kCohesion * phi_rise,
                 "relative rise of c " + value(c_rise) + " < 3 x that of phi " + value(phi_rise));
    }
    out.push_back(
        trend("T6", "c and phi rise with R_tb, c far more than phi",
              "c and phi strictly increasing in R_tb; (c_max - c_min)/c_max >= 3 (phi_max - phi_min)/phi_max "
              "over the R_tb range (peak envelopes)",
              numbers, pass, note));
  }
  return out;
}

}  // namespace bondlab::campaign
