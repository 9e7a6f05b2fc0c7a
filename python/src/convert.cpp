#include "convert.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>

namespace amflat::python {
namespace {

using Json = nlohmann::ordered_json;
using Column = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::object to_python(const Json& j) {
  switch (j.type()) {
    case Json::value_t::boolean: return py::bool_(j.get<bool>());
    case Json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case Json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case Json::value_t::number_float: return py::float_(j.get<double>());
    case Json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case Json::value_t::array: {
      py::list list;
      for (const Json& item : j) list.append(to_python(item));
      return std::move(list);
    }
    case Json::value_t::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[py::str(key)] = to_python(value);
      return std::move(dict);
    }
    default: return py::none();  // null (and the binary and discarded kinds, never written)
  }
}

}  // namespace

py::object json_to_python(const std::string& json_text) { return to_python(Json::parse(json_text)); }

py::dict columns_to_dict(const std::vector<std::string>& header, const std::vector<std::vector<double>>& rows) {
  py::dict dict;
  const auto n = static_cast<py::ssize_t>(rows.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    py::array_t<double> column(n);
    auto out = column.mutable_unchecked<1>();
    for (py::ssize_t r = 0; r < n; ++r) out(r) = rows[static_cast<std::size_t>(r)][c];
    dict[py::str(header[c])] = column;
  }
  return dict;
}

CsvTable dict_to_table(const py::dict& columns, const std::string& source) {
  CsvTable table;
  table.source = source;
  std::vector<Column> arrays;
  for (const auto& [key, value] : columns) {
    if (!py::isinstance<py::str>(key)) throw py::type_error(source + ": column names must be str");
    Column array = Column::ensure(value);
    if (!array) {
      PyErr_Clear();
      throw py::type_error(source + ": column '" + key.cast<std::string>() + "' is not a sequence of numbers");
    }
    if (array.ndim() != 1)
      throw py::value_error(source + ": column '" + key.cast<std::string>() + "' must be 1-D, got " +
                            std::to_string(array.ndim()) + " dimensions");
    if (!arrays.empty() && array.shape(0) != arrays.front().shape(0))
      throw py::value_error(source + ": column '" + key.cast<std::string>() + "' has " + std::to_string(array.shape(0)) +
                            " rows, column '" + table.header.front() + "' " + std::to_string(arrays.front().shape(0)));
    table.header.push_back(key.cast<std::string>());
    arrays.push_back(std::move(array));
  }
  const py::ssize_t n = arrays.empty() ? 0 : arrays.front().shape(0);
  table.rows.assign(static_cast<std::size_t>(n), std::vector<double>(arrays.size()));
  for (std::size_t c = 0; c < arrays.size(); ++c) {
    const auto in = arrays[c].unchecked<1>();
    for (py::ssize_t r = 0; r < n; ++r) {
      if (!std::isfinite(in(r)))  // as read_csv refuses such a cell
        throw CsvError(source + ":" + std::to_string(r + 1) + ": column '" + table.header[c] +
                       "': expected a finite number, got " + std::to_string(in(r)));
      table.rows[static_cast<std::size_t>(r)][c] = in(r);
    }
  }
  for (py::ssize_t r = 0; r < n; ++r) table.row_line.push_back(static_cast<int>(r + 1));
  return table;
}

}  // namespace amflat::python
