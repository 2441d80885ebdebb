#include "bondlab/common/foreign_exception.hpp"

#include <mutex>
#include <vector>

namespace bondlab {
namespace {
struct Describers {
  std::mutex mutex;
  std::vector<ExceptionDescriber> list;
};
Describers& describers() {
  static Describers instance;
  return instance;
}
}  // namespace

bool register_exception_describer(ExceptionDescriber describer) {
  auto& d = describers();
  const std::lock_guard lock(d.mutex);
  d.list.push_back(describer);
  return true;
}

std::optional<std::string> describe_foreign_exception(const std::exception_ptr& error) noexcept {
  auto& d = describers();
  const std::lock_guard lock(d.mutex);
  for (const auto describer : d.list) {
    if (auto text = describer(error)) return text;
  }
  return std::nullopt;
}

}  // namespace bondlab
