// The largest sample spacing of amflat's time-series files, in one place.
#pragma once

#include <cstdio>
#include <string>

namespace amflat {

// s: the samples of every time-series file amflat writes and reads (trajectory, flat-output and
// tracking files) are at most this far apart; simulate and track record at most this far apart.
inline constexpr double kMaxSampleSpacing = 0.01;

// kMaxSampleSpacing as help texts and messages print it ("0.01").
inline std::string max_sample_spacing_text() {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", kMaxSampleSpacing);
  return buffer;
}

}  // namespace amflat
