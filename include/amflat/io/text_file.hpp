// Whole-file text output, written through PATH.tmp and renamed into place, so that a failed
// run never leaves a partial file where a good one is expected.
#pragma once

#include <string>

namespace amflat {

// Throws std::runtime_error naming the path on failure (the temporary file is removed).
void write_text_file(const std::string& path, const std::string& content);

}  // namespace amflat
