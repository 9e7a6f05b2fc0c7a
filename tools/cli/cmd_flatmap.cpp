#include "commands.hpp"

#include "amflat/limits/limit_set.hpp"
#include "limit_warnings.hpp"

#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace amflat::cli {

int run_flatmap(const FlatmapOptions& options) {
  Model model;
  std::vector<FlatOutputSample> flat;
  try {
    model = make_model(load_scene_file(options.scene_path));
    flat = read_flat_output_csv(options.flat_path, model.dof());
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const CsvError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }

  std::vector<TrajectorySample> samples;
  ExtraColumns extra{{"thrust_dot", "thrust_ddot"}, {}};
  SingularityMargins worst{INFINITY, INFINITY, INFINITY};
  LimitWarnings warnings(model);
  for (const FlatOutputSample& f : flat) {
    if (f.payload != model.payload_mass) set_payload_mass(model, f.payload);
    const FlatnessMap map = flatness_map(model, f.sigma);
    if (map.singularity != Singularity::None) {
      std::fprintf(stderr,
                   "error: t = %.17g s: the flat outputs reach a singularity of the flatness map: %s "
                   "(thrust %.6g N, roll margin %.6g rad, pitch margin %.6g rad); no trajectory written\n",
                   f.t, to_string(map.singularity), map.margins.thrust, map.margins.roll, map.margins.pitch);
      return kExitInfeasible;
    }
    worst = {std::min(worst.thrust, map.margins.thrust), std::min(worst.roll, map.margins.roll),
             std::min(worst.pitch, map.margins.pitch)};
    warnings.check_motion(f.t, map);
    samples.push_back(to_trajectory_sample(map, f.t, f.payload));
    extra.rows.push_back({map.thrust_dot, map.thrust_ddot});
  }
  try {
    fill_rotor_thrusts(LimitSet(model), samples);  // rotor1 .. rotorN for a robot with rotors
    write_trajectory_csv(options.out_path, samples, extra);
  } catch (const std::runtime_error& e) {  // CsvError, FileWriteError: both name the file
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::printf("mapped %zu samples (t = %.6g .. %.6g s) -> %s\n", samples.size(), samples.front().t, samples.back().t,
              options.out_path.c_str());
  std::printf("singularity margins: min thrust %.6g N, roll %.6g rad, pitch %.6g rad from pi/2\n", worst.thrust,
              worst.roll, worst.pitch);
  return kExitOk;
}

}  // namespace amflat::cli
