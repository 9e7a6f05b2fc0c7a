#include "amflat/exports/trajectory_export.hpp"

#include <filesystem>

namespace amflat::exports {

std::string joints_path_for(const std::string& base_path) {
  const std::filesystem::path path(base_path);
  std::filesystem::path joints = path.parent_path() / (path.stem().string() + "_joints" + path.extension().string());
  return joints.string();
}

}  // namespace amflat::exports
