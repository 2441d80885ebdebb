#pragma once
// What every benchmark prints beside its figures: the machine (CPU model, load) and the process's
// CPU time, so that figures from different machines or loads are never compared unknowingly.

#include <sys/resource.h>

#include <fstream>
#include <string>

namespace bondlab::bench {

// The first line of `file` that starts with `key` ("" for the first line), or "unknown".
inline std::string first_line_with(const char* file, const char* key) {
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (key[0] == '\0' || line.rfind(key, 0) == 0) return line;
  }
  return "unknown";
}

// CPU seconds (user + system) of this process so far, all threads.
inline double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace bondlab::bench
