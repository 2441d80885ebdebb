// An effect of your own that keeps a history: the cement of an intact bond degrades as it is
// sheared back and forth, so its peak shear strength falls with the slip path it has been loaded
// along, R_sb exp(-path / l_d). A monotonic test hardly sees it (the path to the peak is one elastic
// displacement); a cyclic one does. The path is this effect's own per-contact history variable: the
// law stores it, the DEM's sample files and checkpoints save it by name
// (contact_history.cyclic_degradation.path), and a resumed run continues it bit for bit.
// Copy this file into effects/, rebuild, and every driver runs it: `bondlab rodtest --path
// data/rod/paths/cyclic_shear_2kN.toml --effect cyclic_degradation`, `calibrate --effects`, and a
// biaxial test with the effect in its law file.
#include <bondlab/contactlaw/effect_registry.hpp>
#include <cmath>

namespace {

using namespace bondlab::contactlaw;

class CyclicDegradation final : public Effect {
 public:
  CyclicDegradation()
      : Effect("cyclic_degradation",
               "an intact bond's peak shear strength falls with the slip path it has been loaded along, "
               "R_sb exp(-path / l_d) (the cement degrades under cyclic shear)") {
    // name, unit, lower, upper, zero (gives back the base law: no degradation), typical, meaning
    l_d_ = parameter(
        {"inverse_l_d", "1/m", 0.0, 1e5, 0.0, 2e3, "1/l_d: the strength's decay per metre of slip path"});
    // name, unit, initial value at a fresh contact, meaning
    path_ = history({"path", "m", 0.0, "slip path of the intact bond so far"});
    acts_on(TestType::shear, CurveBranch::peak);
  }

  // The strength this bond has left.
  double peak_shear(const PeakShear& at, const Own& own) const override {
    return at.strength * std::exp(-own.values[l_d_] * own.history[path_]);
  }
  // Its history: every shear increment of the intact bond adds to the path.
  void after_increment(const Increment& at, const OwnMutable& own) const override {
    if (at.bonded) own.history[path_] += std::fabs(at.du_s);
  }

 private:
  ParameterSlot l_d_;
  HistorySlot path_;
};

const bool registered = register_effect<CyclicDegradation>();

}  // namespace
