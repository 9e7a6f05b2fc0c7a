// Atomic file output: every file amflat writes goes through PATH.tmp.XXXXXX (a name of its own
// in PATH's folder), renamed onto PATH only once complete and flushed to disk, so that a failed
// or killed run never leaves a partial file where a good one is expected (a previous PATH stays
// as it was until the rename). A character device or a FIFO is written in place (never replaced);
// a symbolic link is followed (the link stays, its target is replaced); a directory, a block
// device or a socket is refused.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace amflat {

// A failure to write PATH; the message starts with "PATH: " and gives the system's reason.
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// PATH written through a temporary file beside it: write() appends, commit() puts the file in place; without
// commit() (an exception, an early return) the temporary file is removed and PATH untouched.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // creates the temporary file; throws FileWriteError
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view text);  // throws FileWriteError
  // Flushes to disk and renames the temporary file onto PATH; throws FileWriteError (PATH
  // unchanged, the temporary file removed).
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flush_buffer();
  void discard() noexcept;  // closes and removes the temporary file

  std::string path_;
  std::string target_;    // path_ with a symbolic link resolved: what the rename replaces
  std::string tmp_path_;
  bool in_place_ = false;  // a device or FIFO written directly
  int fd_ = -1;
  std::string buffer_;  // written to fd_ in large blocks
  bool committed_ = false;
};

// The whole file at once, through AtomicFile.
void write_text_file(const std::string& path, std::string_view content);

// A failure to read PATH as text: "PATH: problem", or "PATH:LINE:COLUMN: problem" where the
// problem has a place (line and column 1-based, 0 when it has none).
class FileReadError : public std::runtime_error {
 public:
  FileReadError(const std::string& path, int line, int column, std::string problem);
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& problem() const { return problem_; }

 private:
  int line_ = 0, column_ = 0;
  std::string problem_;
};

// The largest JSON file read (report.json, polynomials.json).
inline constexpr std::size_t kMaxJsonBytes = 100'000'000;

// PATH's whole content, read in blocks and refused as soon as it is not a text file of at
// most max_bytes: a directory, unreadable, a NUL byte (a binary file or /dev/zero, which would
// otherwise be read for ever), or more than max_bytes (an endless stream). `what` names the
// expected kind in messages ("scene file", "CSV file"). Throws FileReadError.
std::string read_text_file(const std::string& path, std::size_t max_bytes, const std::string& what);

}  // namespace amflat
