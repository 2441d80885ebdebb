#include "bondlab/common/output_set.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"

namespace bondlab {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kStagingPrefix = ".partial.";

std::optional<long> parse_pid(std::string_view digits) {
  if (digits.empty()) return std::nullopt;
  long pid = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
  if (error != std::errc{} || end != digits.data() + digits.size() || pid <= 0) return std::nullopt;
  return pid;
}

// The suffixes of render_png's temporaries (common/gnuplot.cpp): NAME.png.tmp.PID.{gp,png,log}.
bool is_plot_suffix(std::string_view suffix) { return suffix == "gp" || suffix == "png" || suffix == "log"; }

// The process that owns a temporary, from its name: NAME.tmp.PID.N (write_file_atomically),
// NAME.tmp.PID.{gp,png,log} (a plot being drawn) or .partial.PID.
std::optional<long> owner_of(std::string_view name) {
  if (name.starts_with(kStagingPrefix)) return parse_pid(name.substr(kStagingPrefix.size()));
  const auto counter_dot = name.rfind('.');
  if (counter_dot == std::string_view::npos || counter_dot == 0) return std::nullopt;
  const auto suffix = name.substr(counter_dot + 1);
  if (!parse_pid(suffix) && suffix != "0" && !is_plot_suffix(suffix)) return std::nullopt;
  const auto pid_dot = name.rfind('.', counter_dot - 1);
  if (pid_dot == std::string_view::npos || pid_dot < 4) return std::nullopt;
  if (name.substr(pid_dot - 4, 4) != ".tmp") return std::nullopt;
  return parse_pid(name.substr(pid_dot + 1, counter_dot - pid_dot - 1));
}

// Only a process that is known to be gone leaves stale files: a live one (another run writing into
// the same directory) keeps its temporaries.
bool process_is_gone(long pid) {
  if (pid == static_cast<long>(::getpid())) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH;
}

}  // namespace

std::size_t remove_stale_temporaries(const fs::path& directory) noexcept {
  std::size_t removed = 0;
  std::error_code error;
  fs::directory_iterator it(directory.empty() ? fs::path(".") : directory, error);
  if (error) return 0;
  for (const fs::directory_iterator end; it != end; it.increment(error)) {
    if (error) break;
    const std::string name = it->path().filename().string();
    const auto owner = owner_of(name);
    if (!owner || !process_is_gone(*owner)) continue;
    std::error_code ignored;
    if (fs::remove_all(it->path(), ignored) > 0) ++removed;
  }
  return removed;
}

void require_writable_directory(const fs::path& directory, const std::string& what) {
  const fs::path dir = directory.empty() ? fs::path(".") : directory;
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw InputError({what, 0, 0}, "directory " + dir.string() + " does not exist");
  }
  // access(W_OK) is not enough (read-only mounts, ACLs): create and remove a probe file.
  const fs::path probe = dir / (".bondlab-write-probe." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    const int cause = errno;
    throw InputError({what, 0, 0}, "cannot write in directory " + dir.string() + ": " + std::strerror(cause));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

void create_output_directory(const fs::path& directory, const std::string& what) {
  std::error_code error;
  if (!directory.empty()) fs::create_directories(directory, error);
  if (error) {
    throw InputError({what, 0, 0}, "cannot create directory " + directory.string() + ": " + error.message());
  }
  require_writable_directory(directory, what);
}

void check_output_directory(const fs::path& directory, const std::string& what) {
  const fs::path dir = directory.empty() ? fs::path(".") : directory;
  std::error_code error;
  if (fs::exists(dir, error)) {
    require_writable_directory(dir, what);
    return;
  }
  // The nearest ancestor that exists is where the first directory would be created.
  fs::path ancestor = fs::absolute(dir, error).parent_path();
  while (!ancestor.empty() && !fs::exists(ancestor, error) && ancestor != ancestor.root_path())
    ancestor = ancestor.parent_path();
  try {
    require_writable_directory(ancestor, what);
  } catch (const InputError& refused) {
    throw InputError({what, 0, 0}, "cannot create directory " + dir.string() + ": " + refused.message());
  }
}

void remove_completion_marker(const fs::path& directory) {
  std::error_code error;
  fs::remove(directory / kCompletionMarker, error);
  if (error) {
    throw std::runtime_error("cannot remove " + (directory / kCompletionMarker).string() + ": " +
                             error.message());
  }
}

void write_completion_marker(const fs::path& directory, const std::vector<std::string>& files) {
  write_file_atomically(directory / kCompletionMarker, [&](std::ostream& out) {
    out << "{\"complete\": true, \"files\": [";
    for (std::size_t k = 0; k < files.size(); ++k) out << (k ? ", " : "") << '"' << files[k] << '"';
    out << "]}\n";
  });
}

OutputSet::OutputSet(fs::path directory, const std::string& what) : directory_(std::move(directory)) {
  if (directory_.empty()) directory_ = ".";
  create_output_directory(directory_, what);
  std::error_code error;
  remove_stale_temporaries(directory_);
  remove_completion_marker(directory_);
  staging_ = directory_ / (std::string(kStagingPrefix) + std::to_string(::getpid()));
  fs::remove_all(staging_, error);
  fs::create_directory(staging_, error);
  if (error)
    throw std::runtime_error("cannot write in directory " + directory_.string() + ": " + error.message());
}

OutputSet::~OutputSet() {
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

std::vector<std::string> OutputSet::commit() {
  std::vector<std::string> names;
  std::error_code error;
  for (fs::directory_iterator it(staging_, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (it->is_regular_file() && !owner_of(name)) names.push_back(name);
  }
  if (error) throw std::runtime_error("cannot list " + staging_.string() + ": " + error.message());
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    fs::rename(staging_ / name, directory_ / name, error);
    if (error) {
      throw std::runtime_error("cannot move " + name + " into " + directory_.string() + ": " +
                               error.message());
    }
  }
  write_completion_marker(directory_, names);
  fs::remove_all(staging_, error);
  committed_ = true;
  return names;
}

}  // namespace bondlab
