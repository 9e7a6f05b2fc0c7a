// C++ exceptions as Python exceptions, with the messages unchanged. pybind11 already turns
// std::invalid_argument into ValueError and std::runtime_error into RuntimeError; the named
// input errors get classes of their own, subclasses of ValueError (they are bad input, as
// exit 2 is on the command line), so that `except ValueError` catches every bad input.
#include "bindings.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/planning/waypoint_planner.hpp"
#include "amflat/scene/scene_loader.hpp"

namespace amflat::python {
namespace {

// Created once at import and kept for the process (the module is never unloaded).
PyObject* scene_error = nullptr;
PyObject* csv_error = nullptr;
PyObject* task_point_error = nullptr;

PyObject* new_error(py::module_& m, const char* name, const char* doc) {
  PyObject* type = PyErr_NewExceptionWithDoc((std::string("amflat.") + name).c_str(), doc, PyExc_ValueError, nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.attr(name) = py::handle(type);
  return type;
}

// The loader's fields as attributes, for callers that point at the line themselves.
void raise_scene_error(const SceneError& e) {
  py::object error = py::reinterpret_borrow<py::object>(scene_error)(e.what());
  error.attr("file") = e.file();
  error.attr("line") = e.line();
  error.attr("column") = e.column();
  error.attr("field") = e.field();
  error.attr("problem") = e.problem();
  PyErr_SetObject(scene_error, error.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  scene_error = new_error(m, "SceneError",
                          "A scene file that does not read or validate: 'FILE:LINE:COLUMN: FIELD: problem', with the "
                          "attributes file, line, column (0 when unknown), field and problem.");
  csv_error = new_error(m, "CsvError", "A CSV file or table of columns that does not read: names the file (or table), "
                                       "the line (or row) and the column.");
  task_point_error = new_error(m, "TaskPointError", "A task point the planner cannot use, named with the scene file.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneError& e) {
      raise_scene_error(e);
    } catch (const CsvError& e) {
      PyErr_SetString(csv_error, e.what());
    } catch (const TaskPointError& e) {
      PyErr_SetString(task_point_error, e.what());
    }
  });
}

}  // namespace amflat::python
