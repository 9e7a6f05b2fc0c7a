// Both files of an export, or neither.
#pragma once

#include <filesystem>
#include <string>

namespace amflat::exports {

// Commits `first`, then `second`; when the second fails, removes the first again (a regular
// file only: a device such as /dev/null written in place must stay).
template <class First, class Second>
void commit_pair(First& first, const std::string& first_path, Second& second) {
  first.commit();
  try {
    second.commit();
  } catch (...) {
    std::error_code ignored;
    if (std::filesystem::is_regular_file(first_path, ignored)) std::filesystem::remove(first_path, ignored);
    throw;
  }
}

}  // namespace amflat::exports
