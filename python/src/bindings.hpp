// The module's parts, each registered by its own file (module.cpp calls them in order).
#pragma once

#include "pybind.hpp"

#include "amflat/scene/scene.hpp"

#include <string>

namespace amflat::python {

// A loaded scene and the file it came from (absolute: report.json names it, and its hash).
struct PyScene {
  Scene scene;
  std::string path;
};

void bind_errors(py::module_& m);
void bind_scene(py::module_& m);
void bind_plan(py::module_& m);
void bind_flatness(py::module_& m);
void bind_verify(py::module_& m);
void bind_track(py::module_& m);

}  // namespace amflat::python
