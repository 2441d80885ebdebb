#include "bondlab/contactlaw/rod_csv.hpp"

#include <fmt/ostream.h>

#include "bondlab/common/atomic_file.hpp"

namespace bondlab::contactlaw {

void write_rod_csv(std::ostream& out, std::span<const RodCurve> curves) {
  out << "test_id,test_type,normal_force_N,displacement_m,force_N\n";
  for (const auto& curve : curves) {
    for (std::size_t i = 0; i < curve.force.size(); ++i) {
      fmt::print(out, "{},{},{:.17g},{:.17g},{:.17g}\n", curve.test_id, to_string(curve.type),
                 curve.normal_force, curve.displacement[i], curve.force[i]);
    }
  }
}

void write_rod_csv(const std::filesystem::path& path, std::span<const RodCurve> curves) {
  write_file_atomically(path, [&](std::ostream& out) { write_rod_csv(out, curves); });
}

}  // namespace bondlab::contactlaw
