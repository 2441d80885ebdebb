#include "h5_seal.hpp"

#include <array>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace bondlab::dem::h5 {
namespace {

constexpr std::size_t kChunkBytes =
    1 << 16;  // small: most files are read once, and a zeroed MiB per call costs more than the hash
constexpr std::string_view kHdf5Signature = "\x89HDF\r\n\x1a\n";

struct Content {
  std::uint64_t bytes = 0;
  std::uint64_t hash = 0;
};

// Length and checksum of everything after the user block.
Content hash_after_user_block(std::ifstream& in) {
  Content c;
  c.hash = fnv1a64({});
  in.seekg(static_cast<std::streamoff>(kUserBlockBytes));
  std::vector<char> buffer(kChunkBytes);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    c.hash = fnv1a64(std::string_view(buffer.data(), got), c.hash);
    c.bytes += got;
  }
  return c;
}

std::string format_seal(const Content& c) {
  std::array<char, 96> text{};
  std::snprintf(text.data(), text.size(), "bytes=%" PRIu64 "\nfnv1a64=%016" PRIx64 "\n", c.bytes, c.hash);
  return std::string(kSealMagic) + text.data();
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t hash) noexcept {
  for (const char ch : bytes) {
    hash ^= static_cast<unsigned char>(ch);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

H5::FileCreatPropList sealed_file_properties() {
  H5::FileCreatPropList properties;
  properties.setUserblock(kUserBlockBytes);
  return properties;
}

void seal(const std::filesystem::path& closed_file) {
  std::ifstream in(closed_file, std::ios::binary);
  if (!in) throw std::runtime_error(closed_file.string() + ": cannot reopen to seal it");
  const Content content = hash_after_user_block(in);
  if (in.bad()) throw std::runtime_error(closed_file.string() + ": read error while sealing");
  in.close();
  std::string block = format_seal(content);
  block.resize(kUserBlockBytes, '\0');
  std::fstream out(closed_file, std::ios::binary | std::ios::in | std::ios::out);
  out.seekp(0);
  out.write(block.data(), static_cast<std::streamsize>(block.size()));
  out.flush();
  if (!out) throw std::runtime_error(closed_file.string() + ": cannot write its integrity seal (disk full?)");
}

void verify_seal(const std::filesystem::path& file, std::string_view what) {
  const SourceLocation where{file.string(), 0, 0};
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(where, "cannot open the " + std::string(what) + " file for reading");
  std::string block(kUserBlockBytes, '\0');
  in.read(block.data(), static_cast<std::streamsize>(block.size()));
  const auto got = static_cast<std::size_t>(in.gcount());
  if (block.compare(0, kSealMagic.size(), kSealMagic) != 0) {
    if (got >= kHdf5Signature.size() && block.compare(0, kHdf5Signature.size(), kHdf5Signature) == 0) {
      throw InputError(where,
                       "an HDF5 file without bondlab's integrity seal (written by another program or by "
                       "an earlier bondlab): not read as a " +
                           std::string(what) + "; write it again with this bondlab");
    }
    throw InputError(where, "not a bondlab " + std::string(what) + " file (no bondlab seal at its start)");
  }
  in.clear();
  const Content content = hash_after_user_block(in);
  const std::string expected = block.substr(0, block.find('\0'));
  if (format_seal(content) != expected) {
    throw InputError(where, "the " + std::string(what) +
                                " file is damaged: its length or checksum does not match what bondlab "
                                "wrote (truncated, filled with zeros by a full disk, or changed since)");
  }
}

}  // namespace bondlab::dem::h5
