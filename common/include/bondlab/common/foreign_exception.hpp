#pragma once
// Exceptions of third-party libraries that do not derive from std::exception (HDF5's H5::Exception)
// must still reach the user as a message and an exit code, never as std::terminate. The library
// that uses such a dependency registers a describer here; the applications' last catch (...) asks
// the describers, without seeing the third-party types.

#include <exception>
#include <optional>
#include <string>

namespace bondlab {

// Returns a description when it recognises the exception, nullopt otherwise. Must not throw.
using ExceptionDescriber = std::optional<std::string> (*)(const std::exception_ptr& error) noexcept;

bool register_exception_describer(ExceptionDescriber describer);

// Asks every registered describer; nullopt when none recognises the exception.
[[nodiscard]] std::optional<std::string> describe_foreign_exception(const std::exception_ptr& error) noexcept;

}  // namespace bondlab
