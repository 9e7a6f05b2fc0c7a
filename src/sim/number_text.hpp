// Numbers in the sim stage's findings and verdicts: 3 significant digits ("0.0118").
#pragma once

#include <locale>
#include <sstream>
#include <string>

namespace amflat::detail {

inline std::string general(double v) {
  std::ostringstream s;
  s.imbue(std::locale::classic());  // "12.5", never "12,5"
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace amflat::detail
