// The temporary files an atomic write of PATH leaves when it goes wrong (PATH.tmp.XXXXXX).
#pragma once

#include <filesystem>
#include <string>

namespace amflat::testing {

// The names of PATH's temporary files beside it, space-separated; "" when there are none.
inline std::string temporary_files_of(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string prefix = target.filename().string() + ".tmp";
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code error;
  std::string names;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error))
    if (it->path().filename().string().rfind(prefix, 0) == 0) names += (names.empty() ? "" : " ") + it->path().filename().string();
  return names;
}

}  // namespace amflat::testing
