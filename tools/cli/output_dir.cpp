#include "output_dir.hpp"

#include <filesystem>

namespace amflat::cli {

std::string prepare_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) return dir + ": cannot create the output folder (" + error.message() + ")";
  if (!fs::is_directory(dir, error)) return dir + ": is not a folder (the output folder)";
  return "";
}

}  // namespace amflat::cli
