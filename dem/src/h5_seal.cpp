#include "h5_seal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "bondlab/common/atomic_file.hpp"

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
  return fmt::format("{}bytes={}\nfnv1a64={:016x}\n", kSealMagic, c.bytes, c.hash);
}

// The file's image as HDF5 holds it in memory: everything after the user block.
std::vector<char> file_image(const H5::H5File& file, const std::filesystem::path& target) {
  const ssize_t size = H5Fget_file_image(file.getId(), nullptr, 0);
  std::vector<char> image(size > 0 ? static_cast<std::size_t>(size) : 0);
  if (size <= 0 || H5Fget_file_image(file.getId(), image.data(), image.size()) != size)
    throw std::runtime_error(target.string() + ": cannot take the file's image from libhdf5");
  return image;
}

void write_all(int fd, const char* data, std::size_t size, const std::filesystem::path& target) {
  for (std::size_t done = 0; done < size;) {
    const ssize_t put = ::write(fd, data + done, size - done);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) {
      const int cause = put < 0 ? errno : ENOSPC;
      ::close(fd);
      throw std::runtime_error("cannot write " + target.string() + ": " + std::strerror(cause));
    }
    done += static_cast<std::size_t>(put);
  }
}

}  // namespace

void write_sealed_file(const std::filesystem::path& target, const std::function<void(H5::H5File&)>& fill) {
  H5::Exception::dontPrint();  // this thread's error stack (libhdf5 keeps one per thread)
  AtomicOutputFile out(target);
  std::vector<char> image;
  {
    H5::FileAccPropList in_memory;
    in_memory.setCore(std::size_t{4} << 20, false);  // grows by 4 MiB; never written by libhdf5
    H5::H5File file(out.temporary_path().string(), H5F_ACC_TRUNC, sealed_file_properties(), in_memory);
    fill(file);
    file.flush(H5F_SCOPE_LOCAL);
    image = file_image(file, target);
  }
  std::string block = format_seal({image.size(), fnv1a64(std::string_view(image.data(), image.size()))});
  block.resize(kUserBlockBytes, '\0');
  const int fd = ::open(out.temporary_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int cause = errno;
    throw std::runtime_error("cannot write " + target.string() + ": " + std::strerror(cause));
  }
  write_all(fd, block.data(), block.size(), target);
  write_all(fd, image.data(), image.size(), target);
  if (::close(fd) != 0) {
    const int cause = errno;
    throw std::runtime_error("cannot write " + target.string() + ": " + std::strerror(cause));
  }
  out.commit();  // synced, then renamed
}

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
