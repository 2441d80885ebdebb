#pragma once
// `bondlab rodtest --path FILE`: one loading path (bondlab-path/1) on any law, for one specimen or
// several (--specimens N, each bond its own identity: a law with strength_scatter draws a strength
// per specimen), by the rod driver or by two discs in the DEM (checked against the rod driver).

#include <cstdint>
#include <string>

#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/contactlaw/law_file.hpp"

namespace bondlab::app {

struct RodtestPathOptions {
  std::string path_file;
  int specimens = 0;  // > 0: specimens 1..N (each drawn); 0: the path's own specimen (0 = nominal)
  bool dem = false;
  std::string out;
  bool plots = true;
};

// Returns the exit code: 0 (a path the contact could not finish is recorded, not a failure), 1
// when the DEM disagrees with the rod driver.
int run_rodtest_path(const RodtestPathOptions& options, const contactlaw::LawFile& law_file,
                     const contactlaw::AnyLaw& law);

}  // namespace bondlab::app
