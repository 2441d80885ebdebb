#pragma once
// Virtual rod tests run by the DEM engine: the rod tests of contactlaw (the paper suite or single
// tests, any law, any effects) on two bonded discs, driven kinematically. Every update of the
// contact is one step of a real Engine: disc i sits at the origin, disc j is placed on the x axis
// so that the overlap is the path's normal displacement; it spins at the path's rotation rate and
// moves along y so that the relative tangential displacement over the step is the path's shear
// increment (the discs are fixed: positions and velocities are set, not integrated). The engine's own
// neighbour search, contact history, bond formation and contact force code compute the forces; the rod-test
// runner (bisection of failures, Newton iteration on a held normal force) is the same as the single-contact
// driver's, so both drivers write the same curves — to rounding: the DEM derives u_n from positions (rs −
// |x_j − x_i|) and Δu_s from velocities (v_y − ω r) Δt, each a few ulps of the disc radius or of the
// increment away from the rod driver's numbers.

#include <string>
#include <vector>

#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/contactlaw/rod_test.hpp"
#include "bondlab/dem/state.hpp"

namespace bondlab::dem {

// A "law" in the sense of contactlaw::run_rod_test whose update is one engine step.
class TwoDiscRod {
 public:
  struct State {
    EngineState engine;  // the two discs and their contact's history
    double u_n = 0.0;    // the path's normal displacement so far (overlap) [m]
    contactlaw::BondStatus status = contactlaw::BondStatus::intact;  // the contact's, as the runner reads it
  };

  explicit TwoDiscRod(contactlaw::AnyLaw law, double radius = paper::rod_radius);

  [[nodiscard]] const contactlaw::BondParameters& parameters() const {
    return contactlaw::parameters_of(law_);
  }
  // The bonded pair; `specimen` is the bond's identity (as the rod driver's initial_state takes it).
  [[nodiscard]] State initial_state(std::uint64_t specimen = 0) const;
  contactlaw::ContactForces update(State& state, double du_n, double du_s) const {
    return update(state, contactlaw::ContactKinematics{du_n, du_s, 0.0, radius_});
  }
  // One engine step with these increments (the mean radius is the discs' own).
  contactlaw::ContactForces update(State& state, const contactlaw::ContactKinematics& k) const;
  [[nodiscard]] double mean_radius() const noexcept { return radius_; }
  [[nodiscard]] double rolling_stiffness() const {
    return std::visit([](const auto& l) { return l.rolling_stiffness(); }, law_);
  }

 private:
  contactlaw::AnyLaw law_;
  EngineSettings settings_;
  double radius_;
  double dt_ = 0.0;
};

// Runs each test through the DEM engine.
[[nodiscard]] std::vector<contactlaw::RodTestRun> run_rod_tests_in_dem(
    const contactlaw::AnyLaw& law, const std::vector<contactlaw::RodTestSpec>& specs);

// How far two drivers' runs of the same tests lie apart. Curves are compared as functions of the
// displacement: each sample of `a` against the sample of `b` at the same displacement (to 1e-12 of
// the test's largest displacement; failure samples are inserted by bisection, so their positions
// agree only to rounding). A sample within 1e-9 of the largest displacement of a failure point is
// not compared: the force jumps there, and which side of the jump a sample lands on is decided by
// the last bits of the displacement (a test whose grid meets the strength exactly, T1 with a
// sample count divisible by three). Everything else must match: the sequence of status changes
// and their positions, and a partner for every other sample.
struct DriverAgreement {
  double worst_relative = 0.0;  // largest |F_a − F_b| / (the test's largest |F|)
  std::string test_id;          // where it is
  std::size_t sample = 0;
  std::size_t samples = 0;     // compared
  std::size_t at_failure = 0;  // not compared: at a failure point
  bool consistent = true;      // same failures, every other sample has its partner
  std::string inconsistency;   // what is not, for messages
};
[[nodiscard]] DriverAgreement compare_drivers(const std::vector<contactlaw::RodTestRun>& a,
                                              const std::vector<contactlaw::RodTestRun>& b);
// The agreement in one sentence, against the `required` bound (`rodtest --engine dem` prints it).
[[nodiscard]] std::string describe(const DriverAgreement& agreement, double required);

}  // namespace bondlab::dem
