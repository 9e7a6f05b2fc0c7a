// The keyword options of one call, taken one by one with the command line's checks: a
// keyword left over at the end is unknown, a TypeError naming it as Python names an
// unexpected keyword; a value of the wrong type is a TypeError, one out of range a
// ValueError with the range, as the command line words it ("dt: must be a finite number in
// [0.0001, 0.005] s, got nan").
#pragma once

#include "pybind.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace amflat::python {

// An interval of allowed numbers; an infinite high bound is open.
struct Interval {
  double low = 0.0;
  bool low_open = false;
  double high = 0.0;
  bool high_open = false;
  std::string unit;
};

class Keywords {
 public:
  Keywords(std::string function, const py::kwargs& kwargs);

  std::optional<double> number(const std::string& name, const Interval& range);
  double number(const std::string& name, double fallback, const Interval& range) {
    return number(name, range).value_or(fallback);
  }
  std::optional<long long> whole(const std::string& name, long long low, long long high);
  long long whole(const std::string& name, long long fallback, long long low, long long high) {
    return whole(name, low, high).value_or(fallback);
  }
  std::string choice(const std::string& name, const std::string& fallback, const std::vector<std::string>& allowed);
  bool flag(const std::string& name, bool fallback);
  std::vector<double> numbers(const std::string& name);  // a sequence of numbers; empty when absent
  std::optional<py::object> object(const std::string& name);  // as given, unchecked

  // Raises TypeError naming the first keyword not taken.
  void finish() const;

 private:
  std::optional<py::object> take(const std::string& name);
  [[noreturn]] void type_error(const std::string& name, const std::string& expected, const py::object& value) const;

  std::string function_;
  std::map<std::string, py::object> left_;
};

}  // namespace amflat::python
