#include "amflat/sim/simulate.hpp"

#include "amflat/io/sample_spacing.hpp"
#include "number_text.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amflat {
namespace {

constexpr double kTimeEpsilon = 1e-12;  // s, times closer than this coincide
constexpr double kMinDt = 1e-6;         // s
constexpr double kMaxSamples = 2e6;     // rows of output held in memory (about 0.6 GB)

void check_options(const SimulationOptions& o) {
  if (!(o.duration > 0.0) || !std::isfinite(o.duration)) throw std::invalid_argument("duration must be > 0 s");
  if (!(o.dt >= kMinDt)) throw std::invalid_argument("dt must be >= 1e-6 s");
  const double ratio = o.output_dt / o.dt;
  if (!(o.output_dt >= o.dt) || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
    throw std::invalid_argument("output dt must be a whole multiple of dt");
  if (o.output_dt > kMaxSampleSpacing + kTimeEpsilon)
    throw std::invalid_argument("output dt must be <= " + max_sample_spacing_text() + " s");
  const double samples = o.duration / o.output_dt;
  if (samples > kMaxSamples) throw std::invalid_argument("duration / output dt exceeds 2e6 samples");
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples)
    throw std::invalid_argument("duration must be a whole multiple of the output dt");
  if (const double steps = o.duration / o.dt; !(steps <= kMaxPlantSteps))
    throw std::invalid_argument("duration / dt is " + detail::general(steps) + " RK4 steps, more than the " +
                                detail::general(kMaxPlantSteps) + " one run may take: shorten the duration or raise dt");
}

}  // namespace

std::vector<TrajectorySample> simulate_open_loop(const Model& model, const RigidBodyState& initial,
                                                 const InputSchedule& inputs, const SimulationOptions& options) {
  check_options(options);
  if (inputs.rows.empty()) throw std::invalid_argument("the input schedule is empty");
  auto plant = make_plant(options.plant, model, initial);
  std::size_t row = 0;
  if (inputs.rows[0].payload) plant->set_payload_mass(*inputs.rows[0].payload);

  double t = 0.0;
  // Moves to the input row in effect at t, applying its payload event on entry.
  auto advance_rows = [&]() {
    while (row + 1 < inputs.rows.size() && inputs.rows[row + 1].t <= t + kTimeEpsilon) {
      ++row;
      if (inputs.rows[row].payload) plant->set_payload_mass(*inputs.rows[row].payload);
    }
  };
  auto sample = [&]() {
    const ControlInput& u = inputs.rows[row].u;
    return make_trajectory_sample(t, plant->state(), plant->acceleration(u), u, plant->model().payload_mass);
  };

  const long n_out = std::lround(options.duration / options.output_dt);
  std::vector<TrajectorySample> samples;
  samples.reserve(n_out + 1);
  samples.push_back(sample());
  for (long i = 1; i <= n_out; ++i) {
    const double t_target = static_cast<double>(i) * options.output_dt;
    while (t < t_target - kTimeEpsilon) {
      advance_rows();
      const double h = std::min({options.dt, t_target - t, inputs.next_change_after(row) - t});
      plant->step(h, inputs.rows[row].u);
      t = std::abs(t + h - t_target) < kTimeEpsilon ? t_target : t + h;
    }
    advance_rows();
    samples.push_back(sample());
    unwrap_against(samples[samples.size() - 2], samples.back());
  }
  return samples;
}

}  // namespace amflat
