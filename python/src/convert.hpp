// Between the library's data and Python's: JSON text as dicts, tables of columns as dicts of
// numpy arrays and back. Call with the GIL held.
#pragma once

#include "pybind.hpp"

#include "amflat/io/csv.hpp"

#include <string>
#include <vector>

namespace amflat::python {

// JSON text (report.json, tracking.json) as Python objects: objects become dicts in the
// text's order, numbers int or float as written (doubles round-trip), null None.
py::object json_to_python(const std::string& json_text);

// One float64 array per column, in the header's order, each (rows,) long.
py::dict columns_to_dict(const std::vector<std::string>& header, const std::vector<std::vector<double>>& rows);

// A dict of equally long 1-D sequences (numpy arrays, lists) as a table named `source` for
// the readers' messages; row_line counts rows from 1. Raises TypeError or ValueError for
// what is not such a dict.
CsvTable dict_to_table(const py::dict& columns, const std::string& source);

}  // namespace amflat::python
