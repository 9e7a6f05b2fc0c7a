// Loads a scene through the installed library and checks the hover thrust of its start.
#include "amflat/model/hover.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cmath>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const amflat::Scene scene = amflat::load_scene_file(argv[1]);
  const amflat::Model model = amflat::make_model(scene);
  const amflat::ControlInput u = amflat::static_hover_input(model, scene.task.start.q);
  std::printf("hover thrust %.6f N\n", u.thrust);
  return std::abs(u.thrust - model.total_mass() * scene.gravity) < 1e-9 ? 0 : 1;
}
