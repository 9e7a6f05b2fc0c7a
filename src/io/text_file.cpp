#include "amflat/io/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace amflat {
namespace {

constexpr std::size_t kBufferSize = 1 << 16;

std::string reason(int error) { return std::string(" (") + std::strerror(error) + ")"; }

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_path_(path_ + ".tmp.XXXXXX") {
  // A name of its own (mkstemp), in PATH's folder so that the rename stays on one file system:
  // two runs writing the same PATH never write into each other's temporary file.
  fd_ = ::mkostemp(tmp_path_.data(), O_CLOEXEC);
  if (fd_ < 0) throw FileWriteError(path_ + ": cannot open file for writing" + reason(errno));
  const mode_t mask = ::umask(0);  // mkstemp's 0600 -> the usual 0666 less the umask
  ::umask(mask);
  ::fchmod(fd_, 0666 & ~mask);
  buffer_.reserve(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_path_.c_str());
}

void AtomicFile::write(std::string_view text) {
  if (fd_ < 0) throw FileWriteError(path_ + ": write after the file was finished");
  buffer_.append(text);
  if (buffer_.size() >= kBufferSize) flush_buffer();
}

void AtomicFile::flush_buffer() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      discard();
      throw FileWriteError(path_ + ": write failed" + reason(error));
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void AtomicFile::commit() {
  if (fd_ < 0) throw FileWriteError(path_ + ": commit after the file was finished");
  flush_buffer();
  // On disk before the rename: after a system crash PATH is the old file or the new one.
  if (::fsync(fd_) != 0 && errno != EINVAL) {
    const int error = errno;
    discard();
    throw FileWriteError(path_ + ": write failed" + reason(error));
  }
  const int closed = ::close(fd_);
  const int close_error = errno;
  fd_ = -1;
  if (closed != 0) {
    discard();
    throw FileWriteError(path_ + ": write failed" + reason(close_error));
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    discard();
    throw FileWriteError(path_ + ": cannot move the finished file into place" + reason(error));
  }
  committed_ = true;
}

void write_text_file(const std::string& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

}  // namespace amflat
