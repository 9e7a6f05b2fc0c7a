// Atomic file output: every file amflat writes goes through PATH.tmp, renamed onto PATH only
// once complete and flushed to disk, so that a failed or killed run never leaves a partial file
// where a good one is expected (a previous PATH stays as it was until the rename).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace amflat {

// A failure to write PATH; the message starts with "PATH: " and gives the system's reason.
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// PATH written through PATH.tmp: write() appends, commit() puts the file in place; without
// commit() (an exception, an early return) the temporary file is removed and PATH untouched.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // creates PATH.tmp; throws FileWriteError
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view text);  // throws FileWriteError
  // Flushes to disk and renames PATH.tmp onto PATH; throws FileWriteError (PATH unchanged).
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flush_buffer();
  void discard() noexcept;  // closes and removes the temporary file

  std::string path_;
  std::string tmp_path_;
  int fd_ = -1;
  std::string buffer_;  // written to fd_ in large blocks
  bool committed_ = false;
};

// The whole file at once, through AtomicFile.
void write_text_file(const std::string& path, std::string_view content);

}  // namespace amflat
