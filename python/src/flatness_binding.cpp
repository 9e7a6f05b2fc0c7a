// amflat.flatness_map: the exact flatness map over many samples at once.
#include "bindings.hpp"
#include "convert.hpp"

#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/limits/limit_set.hpp"

#include <cstdio>
#include <set>

namespace amflat::python {
namespace {

// The flat outputs from flat.csv's columns; t and payload may be left out (0).
std::vector<FlatOutputSample> flat_samples(const py::dict& columns, int dof) {
  const CsvTable table = dict_to_table(columns, "flat_outputs");
  const std::vector<std::string> names = flat_output_columns(dof);
  const std::set<std::string> known(names.begin(), names.end());
  for (const std::string& name : table.header)
    if (!known.count(name))
      throw py::value_error("flatness_map(): flat_outputs has a column '" + name +
                            "' that is not one of flat.csv's for k = " + std::to_string(dof));
  std::vector<int> index;
  for (const std::string& name : names) {
    index.push_back(table.find_column(name));
    if (index.back() < 0 && name != "t" && name != "payload")
      throw py::value_error("flatness_map(): flat_outputs has no column '" + name + "' (flat.csv's columns)");
  }
  std::vector<FlatOutputSample> samples(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    FlatOutputSample& s = samples[r] = flat_output_sample(dof, [&](int c) {
      const int i = index[static_cast<std::size_t>(c)];
      return i < 0 ? 0.0 : table.rows[r][static_cast<std::size_t>(i)];
    });
    if (s.payload < 0.0) throw py::value_error("flat_outputs:" + std::to_string(r + 1) + ": column 'payload': must be >= 0 kg");
  }
  return samples;
}

// Stops at a singular sample with `amflat flatmap`'s message.
std::vector<FlatnessMap> map_samples(const Scene& scene, const std::vector<FlatOutputSample>& samples) {
  Model model = make_model(scene);
  std::vector<FlatnessMap> maps;
  maps.reserve(samples.size());
  for (const FlatOutputSample& f : samples) {
    if (f.payload != model.payload_mass) set_payload_mass(model, f.payload);
    maps.push_back(flatness_map(model, f.sigma));
    const FlatnessMap& map = maps.back();
    if (map.singularity == Singularity::None) continue;
    char message[400];
    std::snprintf(message, sizeof message,
                  "t = %.17g s: the flat outputs reach a singularity of the flatness map: %s (thrust %.6g N, roll "
                  "margin %.6g rad, pitch margin %.6g rad)",
                  f.t, to_string(map.singularity), map.margins.thrust, map.margins.roll, map.margins.pitch);
    throw std::invalid_argument(message);
  }
  return maps;
}

// (n, width) float64, row i from get(i).
template <class Get>
py::array_t<double> stacked(std::size_t n, Eigen::Index width, Get get) {
  py::array_t<double> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(width)});
  auto out = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::VectorXd v = get(i);
    for (Eigen::Index j = 0; j < width; ++j) out(static_cast<py::ssize_t>(i), j) = v[j];
  }
  return a;
}

template <class Get>
py::array_t<double> scalars(std::size_t n, Get get) {
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  auto out = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) out(static_cast<py::ssize_t>(i)) = get(i);
  return a;
}

py::dict maps_dict(const std::vector<FlatOutputSample>& f, const std::vector<FlatnessMap>& m,
                   const std::vector<TrajectorySample>& rows, int dof) {
  const std::size_t n = m.size();
  py::dict d;
  d["t"] = scalars(n, [&](std::size_t i) { return f[i].t; });
  auto vector3 = [&](Eigen::Vector3d FlatnessMap::*field) {
    return stacked(n, 3, [&](std::size_t i) { return Eigen::VectorXd(m[i].*field); });
  };
  auto joints = [&](FlatnessMap::VectorX FlatnessMap::*field) {
    return stacked(n, dof, [&](std::size_t i) { return Eigen::VectorXd(m[i].*field); });
  };
  d["p_WB"] = vector3(&FlatnessMap::p_WB);
  d["rpy"] = vector3(&FlatnessMap::rpy);
  d["v_W"] = vector3(&FlatnessMap::v_W);
  d["a_W"] = vector3(&FlatnessMap::a_W);
  d["w_B"] = vector3(&FlatnessMap::w_B);
  d["dw_B"] = vector3(&FlatnessMap::dw_B);
  d["q"] = joints(&FlatnessMap::q);
  d["dq"] = joints(&FlatnessMap::dq);
  d["ddq"] = joints(&FlatnessMap::ddq);
  d["thrust"] = scalars(n, [&](std::size_t i) { return m[i].thrust; });
  d["thrust_dot"] = scalars(n, [&](std::size_t i) { return m[i].thrust_dot; });
  d["thrust_ddot"] = scalars(n, [&](std::size_t i) { return m[i].thrust_ddot; });
  d["tau_B"] = vector3(&FlatnessMap::tau_B);
  d["tau_joints"] = joints(&FlatnessMap::tau_joints);
  d["p_B"] = vector3(&FlatnessMap::p_B);
  d["l_B"] = vector3(&FlatnessMap::l_B);
  const Eigen::Index rotors = rows.empty() ? 0 : rows.front().rotors.size();
  if (rotors > 0) d["rotors"] = stacked(n, rotors, [&](std::size_t i) { return rows[i].rotors; });
  return d;
}

py::dict flatness_map_call(const PyScene& scene, const py::dict& flat_outputs) {
  const int dof = scene.scene.robot.dof();
  const std::vector<FlatOutputSample> samples = flat_samples(flat_outputs, dof);
  std::vector<FlatnessMap> maps;
  std::vector<TrajectorySample> rows;
  {
    py::gil_scoped_release release;
    maps = map_samples(scene.scene, samples);
    for (std::size_t i = 0; i < maps.size(); ++i) rows.push_back(to_trajectory_sample(maps[i], samples[i].t, samples[i].payload));
    fill_rotor_thrusts(LimitSet(scene.scene), rows);  // as `amflat flatmap` writes rotor1..rotorN
  }
  return maps_dict(samples, maps, rows, dof);
}

const char* kFlatnessDoc = R"(The exact flatness map at N samples of the flat outputs.

flat_outputs: a dict of 1-D arrays of length N named as flat.csv's columns (PlanResult.flat is one):
cx, cy, cz (the system CoM in W, m), dcx..dcz, d2cx..d2cz, d3cx..d3cz, d4cx..d4cz (its derivatives 1..4),
yaw, dyaw, d2yaw, q1..qk, dq1..dqk, d2q1..d2qk, and optionally t (s) and payload (kg in effect, default 0).
Returns a dict of float64 arrays: t (N,), p_WB, rpy, v_W, a_W, w_B, dw_B (N, 3), q, dq, ddq (N, k), thrust,
thrust_dot, thrust_ddot (N,), tau_B (N, 3), tau_joints (N, k), p_B, l_B (N, 3), and rotors (N, rotors) for a robot
with rotors. A sample on the singular set raises ValueError naming its time, as `amflat flatmap` does.)";

}  // namespace

void bind_flatness(py::module_& m) {
  m.def("flatness_map", &flatness_map_call, py::arg("scene"), py::arg("flat_outputs"), kFlatnessDoc);
}

}  // namespace amflat::python
