#pragma once
// Writing path runs (rod_path.hpp): every degree of freedom of every sample, and the same curves in
// the rod CSV contract with its optional rotation columns, so that `calibrate` and `diagnose` read
// a path's output as lab data:
//   path.csv       test_id,test_type,segment,normal_displacement_m,shear_displacement_m,rotation_rad,
//                  normal_force_N,shear_force_N,moment_Nm,status
//   rod_tests.csv  test_id,test_type,normal_force_N,displacement_m,force_N,rotation_rad,moment_Nm

#include <ostream>
#include <span>
#include <string>

#include "bondlab/contactlaw/rod_path.hpp"

namespace bondlab::contactlaw {

void write_path_csv(std::ostream& out, std::span<const PathRun> runs);
// The rod CSV view of path runs: displacement and force along the test's loading direction
// (opening and tension for tension tests, closure and compression for compression, slip and shear
// force otherwise), the normal force the test held (its first force-controlled normal target, else
// the sample's), rotation and moment.
void write_rod_csv_with_rotation(std::ostream& out, std::span<const PathRun> runs);

// The largest |difference| of two runs' forces and moments, relative to each channel's largest
// magnitude in `a` (for the DEM-vs-driver check); "" in `where` when they have different samples.
struct PathAgreement {
  double worst_relative = 0.0;
  std::string where;
  bool consistent = true;
};
[[nodiscard]] PathAgreement compare_paths(std::span<const PathRun> a, std::span<const PathRun> b);

}  // namespace bondlab::contactlaw
