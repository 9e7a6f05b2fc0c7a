#include "keywords.hpp"

#include <cmath>
#include <sstream>

namespace amflat::python {
namespace {

// A number as the command line's messages print it (6 significant digits).
std::string short_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string range_text(const Interval& r) {
  const bool open_high = r.high_open || std::isinf(r.high);
  return std::string(r.low_open ? "(" : "[") + short_number(r.low) + ", " +
         (std::isinf(r.high) ? "inf" : short_number(r.high)) + (open_high ? ")" : "]") +
         (r.unit.empty() ? "" : " " + r.unit);
}

bool inside(double v, const Interval& r) {
  const bool open_high = r.high_open || std::isinf(r.high);
  return std::isfinite(v) && (r.low_open ? v > r.low : v >= r.low) && (open_high ? v < r.high : v <= r.high);
}

// bool is an int in Python: refused where a number is meant.
bool is_bool(const py::object& value) {
  return py::isinstance<py::bool_>(value) || py::str(py::type::of(value)).cast<std::string>() == "<class 'numpy.bool_'>";
}

}  // namespace

Keywords::Keywords(std::string function, const py::kwargs& kwargs) : function_(std::move(function)) {
  for (const auto& [key, value] : kwargs) left_[key.cast<std::string>()] = py::reinterpret_borrow<py::object>(value);
}

std::optional<py::object> Keywords::take(const std::string& name) {
  const auto it = left_.find(name);
  if (it == left_.end()) return std::nullopt;
  py::object value = std::move(it->second);
  left_.erase(it);
  return value;
}

void Keywords::type_error(const std::string& name, const std::string& expected, const py::object& value) const {
  throw py::type_error(function_ + "(): " + name + " must be " + expected + ", got " +
                       py::str(py::type::of(value).attr("__name__")).cast<std::string>());
}

std::optional<double> Keywords::number(const std::string& name, const Interval& range) {
  const std::optional<py::object> value = take(name);
  if (!value) return std::nullopt;
  py::detail::make_caster<double> caster;
  if (is_bool(*value) || !caster.load(*value, true)) type_error(name, "a number", *value);
  const double v = py::detail::cast_op<double>(caster);
  if (!inside(v, range))
    throw py::value_error(name + ": must be a finite number in " + range_text(range) + ", got " +
                          py::repr(*value).cast<std::string>());
  return v;
}

std::optional<long long> Keywords::whole(const std::string& name, long long low, long long high) {
  const std::optional<py::object> value = take(name);
  if (!value) return std::nullopt;
  py::detail::make_caster<long long> caster;
  if (is_bool(*value) || !caster.load(*value, true)) {
    PyErr_Clear();  // an int beyond long long leaves an OverflowError set
    type_error(name, "an int", *value);
  }
  const long long v = py::detail::cast_op<long long>(caster);
  if (v < low || v > high)
    throw py::value_error(name + ": must be a whole number in [" + std::to_string(low) + ", " + std::to_string(high) +
                          "], got " + std::to_string(v));
  return v;
}

std::string Keywords::choice(const std::string& name, const std::string& fallback,
                             const std::vector<std::string>& allowed) {
  const std::optional<py::object> value = take(name);
  if (!value) return fallback;
  if (!py::isinstance<py::str>(*value)) type_error(name, "a str", *value);
  const std::string v = value->cast<std::string>();
  for (const std::string& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw py::value_error(name + ": '" + v + "' not in {" + list + "}");
}

bool Keywords::flag(const std::string& name, bool fallback) {
  const std::optional<py::object> value = take(name);
  if (!value) return fallback;
  if (!is_bool(*value)) type_error(name, "True or False", *value);
  return value->cast<bool>();
}

std::vector<double> Keywords::numbers(const std::string& name) {
  const std::optional<py::object> value = take(name);
  if (!value) return {};
  py::detail::make_caster<std::vector<double>> caster;
  if (py::isinstance<py::str>(*value) || !caster.load(*value, true)) type_error(name, "a sequence of numbers", *value);
  return py::detail::cast_op<std::vector<double>>(std::move(caster));
}

std::optional<py::object> Keywords::object(const std::string& name) { return take(name); }

void Keywords::finish() const {
  if (!left_.empty())
    throw py::type_error(function_ + "() got an unexpected keyword argument '" + left_.begin()->first + "'");
}

}  // namespace amflat::python
