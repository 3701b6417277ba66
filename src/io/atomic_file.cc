#include "burrow/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <stdexcept>

namespace burrow::io {
namespace {

std::string random_suffix() {
  // Unique enough that two writers of the same path (threads or processes) never pick the same
  // temporary name; O_EXCL below catches the rest.
  std::random_device rd;
  const std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  static constexpr char kDigits[] = "0123456789abcdefghijklmnopqrstuvwxyz";
  std::string s;
  std::uint64_t x = v;
  for (int k = 0; k < 10; ++k) {
    s += kDigits[x % 36];
    x /= 36;
  }
  return s;
}

}  // namespace

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path, std::string what)
    : path_(std::move(path)), what_(std::move(what)) {
  if (path_.filename().empty()) fail("invalid file name", EINVAL);
  const std::filesystem::path dir = path_.parent_path();
  for (int attempt = 0; attempt < 16; ++attempt) {
    // Built by appending: GCC 12 warns falsely (-Wrestrict) about "." + std::string.
    std::string name(1, '.');
    name += path_.filename().string();
    name += ".tmp-";
    name += random_suffix();
    temp_path_ = dir / name;
    // 0666 so the final file gets the usual umask-derived permissions (mkstemp would give 0600).
    fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ >= 0) return;
    if (errno != EEXIST) break;
  }
  const int err = errno;
  temp_path_.clear();
  fail("cannot create a temporary file next to it", err);
}

AtomicFileWriter::~AtomicFileWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_path_.empty()) ::unlink(temp_path_.c_str());
}

void AtomicFileWriter::fail(const std::string& action, int err) const {
  throw std::runtime_error(what_ + ": cannot write '" + path_.string() + "': " + action + ": " +
                           std::strerror(err));
}

void AtomicFileWriter::write(const void* data, std::size_t size) {
  if (fd_ < 0) fail("writer already committed", EBADF);
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicFileWriter::commit() {
  if (fd_ < 0) fail("writer already committed", EBADF);
  // fsync before rename: otherwise after a power cut the rename may be on disk while the data
  // is not, which is exactly the half-written file this class exists to prevent.
  if (::fsync(fd_) != 0) fail("fsync failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("close failed", errno);
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) fail("rename failed", errno);
  committed_ = true;
  // Make the rename itself durable; best effort (some file systems refuse fsync on directories).
  const std::filesystem::path dir = path_.parent_path().empty() ? "." : path_.parent_path();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomically(const std::filesystem::path& path, const void* data, std::size_t size,
                           const std::string& what) {
  AtomicFileWriter w(path, what);
  w.write(data, size);
  w.commit();
}

}  // namespace burrow::io
