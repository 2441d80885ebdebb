#pragma once
// Writing rod curves in the CSV contract of DESIGN.md (reading lives in bondlab::calibration):
//   test_id,test_type,normal_force_N,displacement_m,force_N

#include <filesystem>
#include <ostream>
#include <span>

#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::contactlaw {

void write_rod_csv(std::ostream& out, std::span<const RodCurve> curves);
void write_rod_csv(const std::filesystem::path& path, std::span<const RodCurve> curves);  // atomic

}  // namespace bondlab::contactlaw
