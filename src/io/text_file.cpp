#include "amflat/io/text_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace amflat {

void write_text_file(const std::string& path, const std::string& content) {
  const std::string tmp_path = path + ".tmp";
  std::ofstream out(tmp_path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open " + tmp_path + " for writing (" + std::strerror(errno) + ")");
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) {
    std::remove(tmp_path.c_str());
    throw std::runtime_error(path + ": write failed");
  }
  if (std::rename(tmp_path.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(tmp_path.c_str());
    throw std::runtime_error(path + ": cannot move the finished file into place (" + std::strerror(error) + ")");
  }
}

}  // namespace amflat
