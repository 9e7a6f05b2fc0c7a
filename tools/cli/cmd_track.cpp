#include "commands.hpp"
#include "output_dir.hpp"

#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/sample_spacing.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/report/plan_report.hpp"
#include "amflat/report/robustness_report.hpp"
#include "amflat/report/tracking_report.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace amflat::cli {
namespace {

ClfQpOptions controller_options(const TrackOptions& o) {
  ClfQpOptions c = o.paper ? paper_clf_qp_options() : default_clf_qp_options();
  if (!o.objective.empty())
    c.objective = o.objective == "paper"         ? QpObjective::MinimumNormV
                  : o.objective == "feedforward" ? QpObjective::Feedforward
                                                 : QpObjective::FeedbackLinearizing;
  if (!o.output.empty()) c.clf.output = o.output == "momentum" ? TrackedOutput::Momentum : TrackedOutput::Position;
  if (o.epsilon) c.clf.epsilon = *o.epsilon;
  if (o.thrust_ddot_max) c.thrust_ddot_max = *o.thrust_ddot_max;
  return c;
}

// The desired trajectory at the times of tracking.csv, for DIR/desired.csv (the flat-output
// format, reusable with --trajectory).
std::vector<FlatOutputSample> sample(const FlatTrajectory& desired, const ClosedLoopResult& result) {
  std::vector<FlatOutputSample> samples;
  for (const ClosedLoopSample& s : result.samples)
    samples.push_back({s.actual.t, desired.at(s.actual.t), desired.payload_at(s.actual.t + 1e-9)});
  return samples;
}

void print_summary(const TrackingSummary& s, const std::string& out_dir) {
  std::printf("tracking %s: %.6g s simulated, %d updates\n", s.feasible ? "feasible" : "NOT feasible", s.duration,
              s.updates);
  for (const ChannelError& c : s.channels)
    std::printf("  error %-11s rms %-12.4g max %-12.4g final %-12.4g %s\n", c.name.c_str(), c.rms, c.max, c.final,
                c.unit.c_str());
  if (s.tube_entry_time)
    std::printf("  inside the tube from t = %.4g s\n", *s.tube_entry_time);
  else
    std::printf("  never settles inside the tube\n");
  for (const InputPeak& p : s.peaks)
    if (std::isfinite(p.limit))
      std::printf("  %-11s %s %-10.4g bound %-10.4g at t = %.4g s\n", p.name.c_str(),
                  p.lower_bound ? "lowest" : "peak  ", p.peak, p.limit, p.time);
  std::printf("  decay rate: guaranteed %.4g 1/s, measured %s\n", s.guaranteed_rate,
              s.measured_rate ? (std::to_string(*s.measured_rate) + " 1/s").c_str() : "n/a (no initial error)");
  std::printf("  max CLF slack %.4g (%d relaxed updates), %d saturated updates, thrust clipped on %d\n", s.max_slack,
              s.relaxed_updates, s.saturated_updates, s.thrust_clipped_updates);
  if (s.rotor_saturated_updates > 0)
    std::printf("  the rotors could not produce the command on %d updates (saturated at their reachable set)\n",
                s.rotor_saturated_updates);
  for (const std::string& f : s.findings) std::printf("  finding: %s\n", f.c_str());
  std::printf("wrote %s/tracking.csv, tracking.json, tracking.svg\n", out_dir.c_str());
}

}  // namespace

int run_track(const TrackOptions& o) {
  Scene scene;
  std::unique_ptr<FlatTrajectory> desired;
  std::string trajectory_name;
  try {
    scene = load_scene_file(o.scene_path);
    if (!o.plan_dir.empty()) {
      const std::string file = (std::filesystem::path(o.plan_dir) / "polynomials.json").string();
      try {
        desired = std::make_unique<PolynomialFlatTrajectory>(read_polynomials_json(file, scene.robot.dof()));
      } catch (const std::invalid_argument& e) {
        throw CsvError(std::string("--plan: ") + e.what());
      }
      trajectory_name = file;
    } else if (!o.trajectory_path.empty()) {
      try {
        desired = std::make_unique<SampledFlatTrajectory>(read_flat_output_csv(o.trajectory_path, scene.robot.dof()));
      } catch (const std::invalid_argument& e) {
        throw CsvError(o.trajectory_path + ": " + e.what());
      }
      trajectory_name = o.trajectory_path;
    } else {
      desired = std::make_unique<RestToRestTrajectory>(task_rest_to_rest(scene));
      trajectory_name = "the scene's task as rest-to-rest moves (desired.csv)";
    }
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const CsvError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const Model model = make_model(scene);

  TrackingRunInfo info;
  info.scene_name = scene.name;
  info.scene_file = o.scene_path;
  info.trajectory = trajectory_name;
  info.loop.control_rate = o.rate;
  info.loop.substeps = o.substeps;
  info.loop.hold = o.input_hold == "zoh" ? InputHold::ZeroOrder : InputHold::FirstOrderFeedforward;
  info.loop.hold_time = o.hold;
  info.loop.tolerances.position = o.tube_position;
  info.loop.tolerances.angle = o.tube_angle;
  info.loop.output_dt = o.output_dt;
  info.loop.observer_bandwidth = o.observer_bandwidth.value_or(o.paper ? 0.0 : info.loop.observer_bandwidth);
  info.loop.v_observer_bandwidth =
      o.disturbance_observer_bandwidth.value_or(o.paper ? 0.0 : info.loop.v_observer_bandwidth);
  info.disturbances.mass_error = o.mass_error;
  info.disturbances.unknown_payload = o.unknown_payload;
  info.disturbances.initial_offset = Eigen::Map<const Eigen::VectorXd>(o.initial_offset.data(), o.initial_offset.size());
  info.disturbances.noise.position = o.noise_position;
  info.disturbances.noise.attitude = o.noise_attitude;
  info.disturbances.noise.velocity = o.noise_velocity;
  info.disturbances.noise.rate = o.noise_rate;
  info.disturbances.noise.joint = o.noise_joint;
  info.disturbances.noise.joint_rate = o.noise_joint_rate;
  info.disturbances.seed = o.seed;
  std::optional<RobustnessOptions> trial_options;
  if (o.trial) {
    const std::string report = (std::filesystem::path(o.plan_dir) / "report.json").string();
    try {
      const PlannedTrials planned = read_planned_trials(report);
      trial_options = planned.options;
      info.loop.tolerances = planned.tube;  // the plan's tube, which the trial was judged by
    } catch (const std::invalid_argument& e) {
      std::cerr << "error: --trial: " << e.what() << "\n";
      return kExitBadInput;
    }
    if (static_cast<int>(*o.trial) > trial_options->trials) {
      std::cerr << "error: --trial " << *o.trial << ": the plan in " << o.plan_dir << " ran " << trial_options->trials
                << " trials (seeds 1.." << trial_options->trials << ", " << report << ")\n";
      return kExitBadInput;
    }
    info.disturbances = draw_trial(model, trial_options->ranges, *o.trial);
    info.loop.hold_time = trial_hold_time(*desired, trial_options->settle_time, 0.0);
    const Disturbances& d = info.disturbances;
    std::printf("trial %u of the plan in %s: mass errors", *o.trial, o.plan_dir.c_str());
    for (double e : d.body_mass_errors) std::printf(" %+.3f", e);
    std::printf(" (payload %+.3f), inertia errors", d.payload_mass_error.value_or(0.0));
    for (double e : d.body_inertia_errors) std::printf(" %+.3f", e);
    std::printf(", base CoM offset (%.4f, %.4f, %.4f) m, wind (%.2f, %.2f) m/s, gust std %.2f m/s, motor lag %.3f s%s\n",
                d.base_com_offset_B.x(), d.base_com_offset_B.y(), d.base_com_offset_B.z(), d.wind.mean_W.x(),
                d.wind.mean_W.y(), d.wind.gust_std, d.motor_lag, d.control_delay ? ", one-period delay" : "");
  }
  if (!(o.output_dt > 0.0 && o.output_dt <= kMaxSampleSpacing)) {
    std::cerr << "error: --output-dt must be in (0, " << max_sample_spacing_text() << "] s\n";
    return kExitBadInput;
  }
  if (o.hold > 0.0 && !at_rest(desired->at(desired->end_time()), 1e-6))
    std::cerr << "warning: the trajectory does not end at rest; --hold hovers at its final point from t = "
              << desired->end_time() << " s\n";

  if (const std::string problem = prepare_output_dir(o.out_dir); !problem.empty()) {
    std::cerr << "error: --out " << problem << "\n";
    return kExitBadInput;
  }

  ClosedLoopResult result;
  try {
    info.controller = controller_options(o);
    if (info.controller.objective != QpObjective::FeedbackLinearizing && info.controller.clf.epsilon < 1.0)
      std::cerr << "warning: the " << to_string(info.controller.objective)
                << " objective acts only when V would decay slower than the rate; with eps < 1 the scaled V "
                   "weighs the joint and yaw errors little, and they may grow large (see README, Tracking)\n";
    for (double v : o.initial_offset)
      if (!(std::abs(v) <= 100.0))
        throw std::invalid_argument("--initial-offset: each value must be finite and at most 100 (m or rad)");
    if (o.initial_offset.size() != 0 && static_cast<int>(o.initial_offset.size()) != 4 + model.dof())
      throw std::invalid_argument("--initial-offset needs " + std::to_string(4 + model.dof()) +
                                  " values: dx,dy,dz (m), dyaw (rad), dq1..dq" + std::to_string(model.dof()) + " (rad)");
    result = simulate_closed_loop(model, *desired, info.controller, info.loop, info.disturbances);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }

  // All or nothing: a failure removes the files this run already wrote.
  std::vector<std::string> written;
  try {
    std::filesystem::create_directories(o.out_dir);
    const std::string dir = o.out_dir + "/";
    auto output = [&](const std::string& name) { return written.emplace_back(dir + name); };
    if (o.trajectory_path.empty()) write_flat_output_csv(output("desired.csv"), sample(*desired, result));
    write_tracking_csv(output("tracking.csv"), result);
    write_text_file(output("tracking.json"), tracking_json(info, model, result.summary));
    write_svg(output("tracking.svg"), tracking_figure(model, result, scene.name + ": closed-loop tracking"));
  } catch (const std::exception& e) {  // filesystem, CSV and write errors all name the path
    std::error_code ignored;
    for (const std::string& path : written) std::filesystem::remove(path, ignored);
    std::cerr << "error: " << e.what() << "; no tracking files written\n";
    return kExitBadInput;
  }
  print_summary(result.summary, o.out_dir);
  if (trial_options) {
    const TrialOutcome t =
        trial_outcome(result, *o.trial, desired->start_time() + trial_options->settle_time, info.loop.tolerances);
    std::printf("trial %u %s%s\n", *o.trial, t.success ? "succeeds" : "fails: ", t.failure.c_str());
    return t.success ? kExitOk : kExitInfeasible;
  }
  return result.summary.feasible ? kExitOk : kExitInfeasible;
}

}  // namespace amflat::cli
