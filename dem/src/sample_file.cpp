#include "bondlab/dem/sample_file.hpp"

#include <fstream>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/foreign_exception.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/validate.hpp"
#include "h5.hpp"
#include "h5_seal.hpp"
#include "state_h5.hpp"

namespace bondlab::dem {
namespace {

// HDF5's exceptions are not std::exception: describe them for the applications' last catch, and
// keep HDF5 from printing its own error stack (the message says what failed).
std::optional<std::string> describe_hdf5_exception(const std::exception_ptr& error) noexcept {
  try {
    std::rethrow_exception(error);
  } catch (const H5::Exception& e) {
    try {
      return "HDF5 error in " + e.getFuncName() + ": " + e.getDetailMsg() + " (disk full, or an I/O error?)";
    } catch (...) {
      return std::string("HDF5 error");
    }
  } catch (...) {
    return std::nullopt;
  }
}

const bool hdf5_described = [] {
  H5::Exception::dontPrint();
  return register_exception_describer(describe_hdf5_exception);
}();

}  // namespace

void write_sample(const std::filesystem::path& path, const Sample& sample) {
  h5::write_sealed_file(path, [&](H5::H5File& file) {
    auto root = file.openGroup("/");
    h5::attr(root, "format", std::string(kSampleFormat));
    h5::attr(root, "config", to_toml(sample.config));
    const auto& r = sample.report;
    h5::attr(root, "height", r.height);
    h5::attr(root, "void_ratio_ucm", r.void_ratio_ucm);
    h5::attr(root, "void_ratio", r.void_ratio);
    h5::attr(root, "sigma_y", r.sigma_y);
    h5::attr(root, "friction_1d", r.friction_1d);
    h5::attr(root, "unbalanced_force_ratio", r.unbalanced_force_ratio);
    h5::attr(root, "coordination", r.coordination);
    h5::attr(root, "preparation_steps", r.steps);
    h5::attr(root, "preparation_wall_seconds", r.wall_seconds);
    h5::attr(root, "d10", r.grading.d10);
    h5::attr(root, "d50", r.grading.d50);
    h5::attr(root, "d60", r.grading.d60);
    h5::attr(root, "C_u", r.grading.C_u);
    auto state = file.createGroup("state");
    write_state(state, sample.state);
  });
}

Sample read_sample(const std::filesystem::path& path) {
  const SourceLocation where{path.string(), 0, 0};
  std::error_code status_error;
  if (!std::filesystem::exists(path, status_error)) throw InputError(where, "sample file does not exist");
  if (std::filesystem::is_directory(path, status_error)) {
    throw InputError(where, "is a directory, not a sample file (make one with `bondlab prepare`)");
  }
  h5::verify_seal(path, "sample");  // before libhdf5 reads a byte of it
  H5::Exception::dontPrint();
  try {
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    const auto root = file.openGroup("/");
    if (!root.attrExists("format") || h5::read_string(root, "format") != kSampleFormat) {
      throw InputError(where,
                       std::string("not a bondlab sample (attribute format != \"") + kSampleFormat + "\")");
    }
    Sample s;
    s.config = parse_config(h5::read_string(root, "config"), path.string() + ":config");
    auto& r = s.report;
    r.height = h5::read_double(root, "height");
    r.void_ratio_ucm = h5::read_double(root, "void_ratio_ucm");
    r.void_ratio = h5::read_double(root, "void_ratio");
    r.sigma_y = h5::read_double(root, "sigma_y");
    r.friction_1d = h5::read_double(root, "friction_1d");
    r.unbalanced_force_ratio = h5::read_double(root, "unbalanced_force_ratio");
    r.coordination = h5::read_double(root, "coordination");
    r.steps = h5::read_int(root, "preparation_steps");
    r.wall_seconds = h5::read_double(root, "preparation_wall_seconds");
    r.grading.d10 = h5::read_double(root, "d10");
    r.grading.d50 = h5::read_double(root, "d50");
    r.grading.d60 = h5::read_double(root, "d60");
    r.grading.C_u = h5::read_double(root, "C_u");
    s.state = read_state(file.openGroup("state"));
    validate_loaded_state(s.state, s.config, path.string());
    return s;
  } catch (const H5::Exception& error) {
    throw InputError(where, "not a valid bondlab sample: " + error.getDetailMsg());
  }
}

}  // namespace bondlab::dem
