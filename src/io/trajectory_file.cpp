#include <algorithm>
#include <cmath>
#include "amflat/io/trajectory_file.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/io/sample_spacing.hpp"

namespace amflat {
namespace {

void add_indexed(std::vector<std::string>& columns, const std::string& prefix, int dof) {
  for (int i = 1; i <= dof; ++i) columns.push_back(prefix + std::to_string(i));
}

bool is_joint_column(const std::string& name) {
  for (const char* prefix : {"q", "dq", "ddq", "tau"}) {
    const std::string p = prefix;
    if (name.size() > p.size() && name.compare(0, p.size(), p) == 0 &&
        name.find_first_not_of("0123456789", p.size()) == std::string::npos)
      return true;
  }
  return false;
}

// A required column; a missing joint column also names the scene's joint count, the usual cause.
int required_column(const CsvTable& table, const std::string& name, int dof) {
  const int index = table.find_column(name);
  if (index >= 0) return index;
  std::string message = table.source + ":1: missing column '" + name + "'";
  if (is_joint_column(name)) message += " (the scene's arm has " + std::to_string(dof) + " joints)";
  throw CsvError(message);
}

void append(std::vector<double>& row, const Eigen::VectorXd& v) {
  row.insert(row.end(), v.data(), v.data() + v.size());
}

}  // namespace

std::vector<std::string> trajectory_columns(int dof) {
  std::vector<std::string> c = {"t", "x", "y", "z", "roll", "pitch", "yaw"};
  add_indexed(c, "q", dof);
  c.insert(c.end(), {"vx", "vy", "vz", "wx", "wy", "wz"});
  add_indexed(c, "dq", dof);
  c.insert(c.end(), {"ax", "ay", "az", "dwx", "dwy", "dwz"});
  add_indexed(c, "ddq", dof);
  c.insert(c.end(), {"thrust", "tau_x", "tau_y", "tau_z"});
  add_indexed(c, "tau", dof);
  c.push_back("payload");
  return c;
}

std::vector<double> trajectory_row(const TrajectorySample& s) {
  std::vector<double> row = {s.t};
  append(row, s.p_WB);
  append(row, s.rpy);
  append(row, s.q);
  append(row, s.v_W);
  append(row, s.w_B);
  append(row, s.dq);
  append(row, s.a_W);
  append(row, s.dw_B);
  append(row, s.ddq);
  row.push_back(s.thrust);
  append(row, s.tau_B);
  append(row, s.tau_joints);
  row.push_back(s.payload);
  return row;
}

void write_trajectory_csv(const std::string& path, const std::vector<TrajectorySample>& samples,
                          const ExtraColumns& extra) {
  const int dof = samples.empty() ? 0 : static_cast<int>(samples.front().q.size());
  const Eigen::Index rotors = samples.empty() ? 0 : samples.front().rotors.size();
  std::vector<std::string> header = trajectory_columns(dof);
  for (Eigen::Index r = 1; r <= rotors; ++r) header.push_back("rotor" + std::to_string(r));
  header.insert(header.end(), extra.names.begin(), extra.names.end());
  CsvWriter writer(path, header);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    std::vector<double> row = trajectory_row(samples[i]);
    if (samples[i].rotors.size() != rotors) throw CsvError(path + ": samples with different rotor counts");
    row.insert(row.end(), samples[i].rotors.data(), samples[i].rotors.data() + rotors);
    if (!extra.names.empty()) row.insert(row.end(), extra.rows.at(i).begin(), extra.rows.at(i).end());
    writer.write_row(row);
  }
  writer.commit();
}

long uniform_steps(double duration, double dt) {
  return std::max(1L, static_cast<long>(std::ceil(duration / dt - 1e-9)));
}

const char* changed_state(const TrajectorySample& before, const TrajectorySample& after) {
  auto close = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    if (a.size() == 0) return b.size() == 0;  // no joints (k = 0): nothing to compare
    return (a - b).lpNorm<Eigen::Infinity>() <= 1e-9 * std::max(1.0, a.lpNorm<Eigen::Infinity>());
  };
  // Angles the same modulo 2 pi (a yaw of pi is one of -pi).
  Eigen::Vector3d rpy_after = after.rpy;
  for (int i = 0; i < 3; ++i) rpy_after[i] = before.rpy[i] + std::remainder(after.rpy[i] - before.rpy[i], 2.0 * M_PI);
  const std::pair<const char*, bool> parts[] = {
      {"position", close(before.p_WB, after.p_WB)}, {"attitude", close(before.rpy, rpy_after)},
      {"joint angles", close(before.q, after.q)},   {"velocity", close(before.v_W, after.v_W)},
      {"body rates", close(before.w_B, after.w_B)}, {"joint rates", close(before.dq, after.dq)}};
  for (const auto& [name, kept] : parts)
    if (!kept) return name;
  return nullptr;
}

std::vector<TrajectorySample> read_trajectory_csv(const std::string& path, int dof) {
  return trajectory_from_table(read_csv(path), dof);
}

std::vector<TrajectorySample> trajectory_from_table(const CsvTable& table, int dof) {
  const std::string& path = table.source;
  const std::vector<std::string> names = trajectory_columns(dof);
  std::vector<int> index;
  for (const std::string& name : names) index.push_back(required_column(table, name, dof));
  // A file for a longer arm is not this robot's (its extra joints would be silently dropped).
  if (table.find_column("q" + std::to_string(dof + 1)) >= 0)
    throw CsvError(path + ":1: column 'q" + std::to_string(dof + 1) + "': the file has more joints than the scene's arm (" +
                   std::to_string(dof) + ")");
  if (table.rows.empty()) throw CsvError(path + ": no samples (only a header)");
  check_uniform_times(table, "t", kMaxSampleSpacing, LastInterval::Uniform, "payload");
  // rotor1 .. rotorN, all of them: a file with rotor2 but no rotor1 is not read as rotorless.
  std::vector<int> rotor_index;
  for (int i = 1; table.find_column("rotor" + std::to_string(i)) >= 0; ++i)
    rotor_index.push_back(table.find_column("rotor" + std::to_string(i)));
  const std::string missing = "rotor" + std::to_string(rotor_index.size() + 1);
  for (const std::string& name : table.header)
    if (name.size() > 5 && name.rfind("rotor", 0) == 0 && name.find_first_not_of("0123456789", 5) == std::string::npos &&
        std::stoul(name.substr(5, 9)) > rotor_index.size())
      throw CsvError(path + ":1: column '" + name + "' without '" + missing + "': the rotor columns are rotor1 .. rotorN");

  std::vector<TrajectorySample> samples;
  for (const std::vector<double>& cells : table.rows) {
    std::size_t next = 0;
    auto take = [&]() { return cells[index[next++]]; };
    auto take3 = [&]() { const double x = take(), y = take(), z = take(); return Eigen::Vector3d(x, y, z); };
    auto take_n = [&]() {
      Eigen::VectorXd v(dof);
      for (int i = 0; i < dof; ++i) v[i] = take();
      return v;
    };
    TrajectorySample s;
    s.t = take();
    s.p_WB = take3();
    s.rpy = take3();
    s.q = take_n();
    s.v_W = take3();
    s.w_B = take3();
    s.dq = take_n();
    s.a_W = take3();
    s.dw_B = take3();
    s.ddq = take_n();
    s.thrust = take();
    s.tau_B = take3();
    s.tau_joints = take_n();
    s.payload = take();
    s.rotors.resize(static_cast<Eigen::Index>(rotor_index.size()));
    for (std::size_t r = 0; r < rotor_index.size(); ++r) s.rotors[static_cast<Eigen::Index>(r)] = cells[rotor_index[r]];
    // A payload change at an instant (two rows at one time) changes the loads, not the motion.
    if (!samples.empty() && samples.back().t == s.t)
      if (const char* part = changed_state(samples.back(), s))
        throw CsvError(path + ":" + std::to_string(table.row_line[samples.size()]) + ": column 't': a time repeats at " +
                       "a payload change, which must keep the state, but the " + part + " differ from the row before");
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace amflat
