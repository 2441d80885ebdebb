// libFuzzer target: the sample-file reader on arbitrary bytes. Only InputError may come out; an
// accepted sample has a validated state. The integrity seal (dem/src/h5_seal.hpp) refuses damaged
// files before libhdf5 parses them (libhdf5 1.10 has memory errors on crafted files); what is
// fuzzed here is that check. sample_content_fuzz fuzzes the content of well-formed files.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/sample_file.hpp"
#include "bondlab/dem/validate.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bondlab::fuzz::ScratchFile scratch("bondlab_fuzz_sample", ".h5");
  const std::filesystem::path& file = scratch.path();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const auto sample = bondlab::dem::read_sample(file);
    bondlab::dem::validate_loaded_state(sample.state, sample.config, file.string());
  } catch (const bondlab::InputError&) {
  }
  return 0;
}
