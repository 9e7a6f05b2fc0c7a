#include "amflat/io/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace amflat {
namespace {

constexpr std::size_t kBufferSize = 1 << 16;

std::string reason(int error) { return std::string(" (") + std::strerror(error) + ")"; }

// PATH.tmp. and six random letters or digits.
std::string temporary_name(const std::string& path) {
  static constexpr char kLetters[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  thread_local std::mt19937 random{std::random_device{}()};
  std::uniform_int_distribution<std::size_t> pick(0, sizeof kLetters - 2);
  std::string name = path + ".tmp.";
  for (int i = 0; i < 6; ++i) name += kLetters[pick(random)];
  return name;
}

// What PATH names now: the rename may replace only a regular file (or create PATH); a character
// device or a FIFO (/dev/null, /dev/stdout, a pipe) is written in place, since replacing it
// would turn the node into a regular file (and /dev/null into a file, for root).
enum class Target { absent_or_regular, write_in_place };

Target classify(std::string& path) {
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0) return Target::absent_or_regular;
  if (S_ISLNK(link.st_mode)) {
    // A link is kept: the file it points to is the one replaced (or written in place).
    char* resolved = ::realpath(path.c_str(), nullptr);
    if (resolved == nullptr) {
      const int error = errno;
      if (error == ENOENT) throw FileWriteError(path + ": a symbolic link to nothing" + reason(error));
      throw FileWriteError(path + ": cannot resolve the symbolic link" + reason(error));
    }
    path = resolved;
    std::free(resolved);
    if (::stat(path.c_str(), &link) != 0) return Target::absent_or_regular;
  }
  const mode_t mode = link.st_mode;
  if (S_ISREG(mode)) return Target::absent_or_regular;
  if (S_ISCHR(mode) || S_ISFIFO(mode)) return Target::write_in_place;
  const char* what = S_ISDIR(mode) ? "a directory" : S_ISBLK(mode) ? "a block device" : S_ISSOCK(mode) ? "a socket" : "not a regular file";
  throw FileWriteError(path + ": is " + std::string(what) + "; amflat writes only regular files, character devices and FIFOs");
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  std::string target = path_;
  if (classify(target) == Target::write_in_place) {
    // No temporary file and no rename; O_TRUNC is ignored by devices and FIFOs.
    fd_ = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) {
      const int error = errno;
      throw FileWriteError(path_ + ": cannot open for writing" + reason(error));
    }
    in_place_ = true;
    buffer_.reserve(kBufferSize);
    return;
  }
  target_ = target;
  // A name of its own (O_EXCL: never one another run is writing), in PATH's folder so that the
  // rename stays on one file system; mode 0666 less the umask, which the kernel applies.
  constexpr int kAttempts = 100;
  for (int attempt = 0; attempt < kAttempts && fd_ < 0; ++attempt) {
    tmp_path_ = temporary_name(target_);
    fd_ = ::open(tmp_path_.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST && errno != EINTR) break;
  }
  if (fd_ < 0) {
    const int error = errno;
    tmp_path_.clear();
    throw FileWriteError(path_ + ": cannot open file for writing" + reason(error));
  }
  buffer_.reserve(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_path_.empty()) ::unlink(tmp_path_.c_str());
  tmp_path_.clear();  // once: a later discard (the destructor's) must not remove a file of that name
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
  if (in_place_) {
    const int closed = ::close(fd_);
    const int close_error = errno;
    fd_ = -1;
    if (closed != 0) throw FileWriteError(path_ + ": write failed" + reason(close_error));
    committed_ = true;
    return;
  }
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
  if (std::rename(tmp_path_.c_str(), target_.c_str()) != 0) {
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

FileReadError::FileReadError(const std::string& path, int line, int column, std::string problem)
    : std::runtime_error(path + (line > 0 ? ":" + std::to_string(line) + ":" + std::to_string(column) : std::string()) +
                         ": " + problem),
      line_(line),
      column_(column),
      problem_(std::move(problem)) {}

std::string read_text_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw FileReadError(path, 0, 0, "is a directory, not a " + what);
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileReadError(path, 0, 0, "cannot open the file" + (errno ? reason(errno) : std::string()));
  std::string text;
  char block[65536];
  while (in.read(block, sizeof block) || in.gcount() > 0) {
    const std::size_t n = static_cast<std::size_t>(in.gcount());
    if (const char* nul = static_cast<const char*>(std::memchr(block, '\0', n))) {
      text.append(block, static_cast<std::size_t>(nul - block));
      const std::size_t line_start = text.rfind('\n');
      const std::size_t column = text.size() - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
      const auto line = 1 + std::count(text.begin(), text.end(), '\n');
      throw FileReadError(path, static_cast<int>(line), static_cast<int>(column),
                          "a NUL byte (offset " + std::to_string(text.size()) + "): a binary file, not a " + what);
    }
    text.append(block, n);
    if (text.size() > max_bytes)
      throw FileReadError(path, 0, 0,
                          "more than " + std::to_string(max_bytes / 1'000'000) + " MB, the most a " + what + " may hold");
  }
  if (in.bad()) throw FileReadError(path, 0, 0, "cannot read the file" + (errno ? reason(errno) : std::string()));
  return text;
}

}  // namespace amflat
