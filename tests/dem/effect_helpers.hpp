#pragma once
// What the DEM tests of effects share: an effect by name at chosen values (every other parameter
// at its zero value), and an engine state written to a sample file and read back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/state.hpp"

namespace bondlab::dem::test {

inline contactlaw::ActiveEffect effect(std::string_view name,
                                       const std::vector<std::pair<std::string, double>>& values) {
  const contactlaw::Effect* e = contactlaw::EffectRegistry::instance().find(name);
  EXPECT_NE(e, nullptr) << name;
  contactlaw::ActiveEffect a{e, {}};
  for (const auto& p : e->parameters()) a.values.push_back(p.zero);
  for (const auto& [key, v] : values)
    for (std::size_t k = 0; k < e->parameters().size(); ++k)
      if (e->parameters()[k].name == key) a.values[k] = v;
  return a;
}

// `state` through a sample file of discs 7.9-8 mm (a temporary named by `tag` and the pid, removed).
inline EngineState through_sample_file(const EngineState& state, const std::string& tag) {
  const auto file =
      std::filesystem::temp_directory_path() / ("bondlab_" + tag + "_" + std::to_string(::getpid()) + ".h5");
  Config grading;
  grading.d_min = 7.9e-3;
  grading.d_max = 8.0e-3;
  write_sample(file, Sample{grading, state, {}});
  auto back = read_sample(file).state;
  std::filesystem::remove(file);
  return back;
}

}  // namespace bondlab::dem::test
