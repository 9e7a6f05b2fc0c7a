#include "bindings.hpp"

#include "amflat/scene/scene_loader.hpp"

#include <filesystem>

namespace amflat::python {
namespace {

PyScene load_scene(const std::filesystem::path& path) {
  PyScene s;
  {
    py::gil_scoped_release release;  // a large scene takes seconds to parse
    s.scene = load_scene_file(path.string());
  }
  std::error_code error;
  const std::filesystem::path absolute = std::filesystem::absolute(path, error);
  s.path = error ? path.string() : absolute.string();
  return s;
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<PyScene>(m, "Scene", "A validated scene (robot, world, task), as amflat.load_scene returns it.")
      .def_property_readonly("name", [](const PyScene& s) { return s.scene.name; })
      .def_property_readonly("path", [](const PyScene& s) { return s.path; }, "The scene file, absolute.")
      .def_property_readonly("dof", [](const PyScene& s) { return s.scene.robot.dof(); }, "The arm's joint count k.")
      .def("__repr__", [](const PyScene& s) {
        return "<amflat.Scene '" + s.scene.name + "' k=" + std::to_string(s.scene.robot.dof()) + " from " + s.path + ">";
      });
  m.def("load_scene", &load_scene, py::arg("path"),
        "Reads and validates a scene file (YAML, scenes/README.md). Raises amflat.SceneError (a ValueError) with the\n"
        "loader's message, 'FILE:LINE:COLUMN: FIELD: problem', as `amflat check-scene` prints it.");
}

}  // namespace amflat::python
