#pragma once
// Integrity seal of the HDF5 files bondlab writes (samples, checkpoints, results, campaigns).
//
// Every such file is created with a 512-byte user block, which HDF5 and every HDF5 reader skip
// (h5py, ParaView). Once the file is closed, bondlab writes into that block the length of the rest
// of the file and a 64-bit checksum of it. Readers verify the seal before libhdf5 parses a byte:
// - a truncated file, a file whose tail a full disk left as zeros, or a file changed after bondlab
//   wrote it is refused with a message that says so, instead of a confusing HDF5 error or, worse,
//   a sample that loads with some values silently wrong;
// - a damaged or crafted file never reaches libhdf5's parser, which has memory errors on such
//   input (Debian's libhdf5 1.10, found by fuzzing: see fuzz/README.md).
// The checksum (FNV-1a, 64 bit) detects accidental damage; it is not a cryptographic signature.

#include <H5Cpp.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "bondlab/common/input_error.hpp"

namespace bondlab::dem::h5 {

inline constexpr hsize_t kUserBlockBytes = 512;  // HDF5 needs a power of two ≥ 512
inline constexpr std::string_view kSealMagic = "bondlab-seal/1\n";

// File-creation properties that reserve the user block: pass them to every H5::H5File bondlab creates.
H5::FileCreatPropList sealed_file_properties();

// Writes the seal into the user block of `closed_file` (the HDF5 file must be closed). Throws
// std::runtime_error when the file cannot be read or written.
void seal(const std::filesystem::path& closed_file);

// Writes the sealed HDF5 file `target` whole or not at all: `fill` builds its content in memory
// (HDF5's core driver, no backing store), then the seal and the file's image are written to a
// temporary in one go, synced and renamed onto `target`. libhdf5 never touches the disk, so a full
// disk fails once, with its cause, in that write: not in each of libhdf5's own closes, whose C++
// destructors print every failure (one line per open dataset) and then leave the flush to fail.
// Throws std::runtime_error naming `target` and the cause; what `fill` throws passes through.
void write_sealed_file(const std::filesystem::path& target, const std::function<void(H5::H5File&)>& fill);

// Throws InputError (naming `file` and what is wrong) unless `file` carries a seal that matches its
// content. `what` names the kind of file for the message ("sample", "checkpoint", ...).
void verify_seal(const std::filesystem::path& file, std::string_view what);

// FNV-1a over `bytes`, continuing from `hash` (exposed for tests).
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ULL) noexcept;

}  // namespace bondlab::dem::h5
