// The robustness stage of `amflat plan`: seeded closed-loop trials of a trajectory, each on a
// plant drawn from the disturbances a real flight meets (mass and inertia errors, a CoM
// offset of the base, sensor noise, wind gusts, a motor lag and a control delay); the stage
// passes when the share of trials that keep the tube and every limit is at least min_success.
//
// Each trial's draws come from its seed alone, so a trial re-runs exactly (`amflat track
// --plan DIR --trial SEED`) and the trials run in any order on any number of threads.
#pragma once

#include "amflat/control/clf_qp.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene.hpp"
#include "amflat/sim/closed_loop.hpp"

#include <string>
#include <vector>

namespace amflat {

// What a trial draws from. The noise defaults are a flight controller's state estimate read
// at the control rate (motion capture or RTK-VIO class position, a filtered IMU) and 12-bit
// joint encoders; the wind is light air (Beaufort 1) with moderate turbulence; the
// motor lag is a small propulsion unit's (ESC and 10-inch propeller) time constant, the joint lag
// a servo's current loop.
struct DisturbanceRanges {
  double mass_error = 0.1;    // each body's mass, its inertia and the payload: factors uniform in [1 - F, 1 + F], each drawn
  double com_offset = 0.002;  // m: the base's CoM, each axis uniform in [-M, M] (a balanced airframe)
  // std: position 1 mm, attitude 1 mrad, velocity 5 mm/s, body rates 5 mrad/s, joints 0.5
  // mrad, joint rates 10 mrad/s
  SensorNoise noise{0.001, 0.001, 0.005, 0.005, 0.0005, 0.01};
  double wind = 1.0;          // m/s: mean speed, horizontal, its direction uniform
  double turbulence = 0.2;    // the gust's std per axis over the mean speed
  double gust_time = 1.0;     // s, the gust's correlation time
  double drag_area = -1.0;    // C_d A, m^2; < 0: the base's (base_drag_area), which plan fills in
  double motor_lag = 0.005;   // s, the rotors'
  double joint_lag = 0.002;   // s, the joint drives' (a servo's torque loop)
  bool control_delay = true;  // one control period
};

// The disturbances of trial `seed` (>= 1): reproducible from the seed alone.
Disturbances draw_trial(const Model& model, const DisturbanceRanges& ranges, unsigned seed);

// C_d A of the base for wind from the side: C_d = 1 (a bluff body) times the area of its
// collision shape seen along a horizontal axis (the larger one), m^2.
double base_drag_area(const Scene& scene);

inline constexpr int kMaxTrials = 1000;

struct RobustnessOptions {
  int trials = 20;            // 0: the stage is skipped; at most kMaxTrials
  DisturbanceRanges ranges;
  double min_success = 0.95;  // share of trials that must succeed
  double settle_time = 1.5;   // s from the start and from each payload change: the tube is checked outside these
  int jobs = 0;               // threads; 0: one per core
};

// A limit's worst use over the trials.
struct LimitUse {
  std::string name, unit;
  double usage = 0.0;   // of the limit, as the audit's ConstraintMargin::usage (> 1: exceeded)
  double value = 0.0;   // the worst value (the lowest for a lower bound)
  double limit = 0.0;
  double time = 0.0;    // s
  unsigned seed = 0;    // the trial
};

struct TrialOutcome {
  unsigned seed = 0;
  bool success = false;
  std::string failure;          // why not, naming the limit or the tube; empty on success
  std::string category;         // the failure's kind without its times and counts (for counting)
  double com_error = 0.0;       // m: the largest CoM error per axis after the settle time
  double yaw_error = 0.0;       // rad, after the settle time
  double joint_error = 0.0;     // rad, the largest over the joints, after the settle time
  double max_com_error = 0.0;   // m, over the whole run
  std::vector<LimitUse> limits; // each limit's worst over the run
};

// Per recorded instant, the largest error over the trials.
struct ErrorEnvelope {
  std::vector<double> t;            // s
  std::vector<double> com, yaw, joint;  // m (per axis), rad, rad
};

struct RobustnessResult {
  std::string status = "skipped";  // "passed", "failed" or "skipped"
  int trials = 0, successes = 0;
  double success_rate = 0.0, min_success = 0.0, settle_time = 0.0;
  TrackingTolerances tube;  // what a trial must keep after settling
  double worst_com_error = 0.0, worst_yaw_error = 0.0, worst_joint_error = 0.0;  // after the settle time
  unsigned worst_com_seed = 0;
  std::vector<LimitUse> worst_limits;  // per limit, the worst trial
  std::vector<unsigned> failed_seeds;
  std::vector<TrialOutcome> outcomes;  // by seed
  ErrorEnvelope envelope;
  DisturbanceRanges ranges;
  int jobs = 1;
  double seconds = 0.0;  // wall time
  std::string verdict;   // one sentence: the rate against the minimum and the most common failure
};

// Runs the trials (seeds 1..trials); a plan shorter than the settle time (or whose last
// payload change is within it of the end) hovers at its end long enough for the tube to be
// checked for at least 0.5 s. Throws std::invalid_argument for bad options (checked
// before any trial runs; a drag area still negative among them) and what
// simulate_closed_loop throws for bad input.
RobustnessResult run_robustness_trials(const Model& model, const FlatTrajectory& desired, const ClfQpOptions& controller,
                                       const ClosedLoopOptions& closed_loop, const RobustnessOptions& options);

// Throws std::invalid_argument naming the first bad value (a negative drag area passes: the
// caller resolves it).
void check_robustness_options(const RobustnessOptions& options);

// The hover after the trajectory a trial flies (at least hold_time): long enough that the tube
// is checked for 0.5 s after the settle time from the start and from the last payload change.
double trial_hold_time(const FlatTrajectory& desired, double settle_time, double hold_time);

// The outcome of one trial's run.
TrialOutcome trial_outcome(const ClosedLoopResult& run, unsigned seed, double settle_from, const TrackingTolerances& tube);

}  // namespace amflat
