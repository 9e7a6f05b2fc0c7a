#include "bindings.hpp"

PYBIND11_MODULE(amflat, m) {
  m.doc() =
      "amflat: trajectory planning and verification for aerial manipulators through differential flatness.\n\n"
      "load_scene(path) -> Scene; plan(scene, **options) -> PlanResult; flatness_map(scene, flat_outputs) -> dict;\n"
      "verify(scene, trajectory) -> dict; track(scene, plan_result_or_dir, **options) -> TrackResult.\n"
      "Arrays are float64 numpy arrays, one per column of amflat's CSV files; reports are the JSON files as dicts.";
  m.attr("__version__") = AMFLAT_VERSION;
  using namespace amflat::python;
  bind_errors(m);
  bind_scene(m);
  bind_plan(m);
  bind_flatness(m);
  bind_verify(m);
  bind_track(m);
}
