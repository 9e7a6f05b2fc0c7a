// Reading back what ompl_benchmark_log writes, line by line, strictly: a merge must not guess.
#include "amflat/exports/ompl_benchmark_log.hpp"

#include "amflat/io/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace amflat::exports {
namespace {

class LogLines {
 public:
  LogLines(const std::string& path, const std::string& text) : path_(path), in_(text) {}

  std::string next() {
    std::string line;
    if (!std::getline(in_, line)) throw error("the log ends early");
    ++number_;
    return line;
  }
  // The line "<value><suffix>"; returns the value.
  std::string before(const std::string& suffix) {
    const std::string line = next();
    if (line.size() < suffix.size() || line.compare(line.size() - suffix.size(), suffix.size(), suffix) != 0)
      throw error("expected a line ending in '" + suffix + "'");
    return line.substr(0, line.size() - suffix.size());
  }
  std::string after(const std::string& prefix) {
    const std::string line = next();
    if (line.rfind(prefix, 0) != 0) throw error("expected a line starting with '" + prefix + "'");
    return line.substr(prefix.size());
  }
  void exactly(const std::string& expected) {
    if (next() != expected) throw error("expected '" + expected + "'");
  }
  std::invalid_argument error(const std::string& what) const {
    return std::invalid_argument(path_ + ":" + std::to_string(number_ + 1) + ": " + what);
  }

 private:
  std::string path_;
  std::istringstream in_;
  int number_ = 0;
};

double number(const std::string& text, const LogLines& lines) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') throw lines.error("'" + text + "' is not a number");
  return v;
}

std::optional<double> optional_number(const std::string& text, const LogLines& lines) {
  if (text.empty()) return std::nullopt;
  return number(text, lines);
}

BenchmarkRun run(const std::string& line, const LogLines& lines) {
  std::vector<std::string> v;
  for (std::size_t start = 0, at; (at = line.find("; ", start)) != std::string::npos; start = at + 2)
    v.push_back(line.substr(start, at - start));
  if (v.size() != benchmark_run_properties().size()) throw lines.error("a run needs one value per property");
  BenchmarkRun r;
  r.min_clearance = optional_number(v[0], lines);
  r.optimization_time = optional_number(v[1], lines);
  r.scene = v[2];
  r.solution_length = optional_number(v[3], lines);
  r.time = optional_number(v[5], lines);
  r.trajectory_duration = optional_number(v[6], lines);
  const double code = number(v[7], lines);
  if (code < 0 || code >= static_cast<double>(kBenchmarkVerdicts.size()) || code != std::floor(code))
    throw lines.error("verdict " + v[7] + " is not a code of the verdict enum");
  r.verdict = kBenchmarkVerdicts[static_cast<std::size_t>(code)];
  if ((v[4] == "1") != (r.verdict == "feasible")) throw lines.error("solved does not agree with the verdict");
  r.waypoint_time = optional_number(v[8], lines);
  r.waypoints_solved = v[9] == "1";
  return r;
}

void header(LogLines& lines, BenchmarkExperiment& x) {
  lines.after("OMPL version ");
  x.name = lines.after("Experiment ");
  x.host = lines.after("Running on ");
  x.start_date = lines.after("Starting at ");
  lines.exactly("<<<|");
  for (std::string line = lines.next(); line != "|>>>"; line = lines.next()) x.setup += line + "\n";
  x.seed = static_cast<unsigned long>(number(lines.before(" is the random seed"), lines));
  const double limit = number(lines.before(" seconds per run"), lines);
  if (std::isfinite(limit)) x.time_limit = limit;
  lines.before(" MB per run");
  lines.before(" runs per planner");
  x.total_time = number(lines.before(" seconds spent to collect the data"), lines);
  lines.exactly("1 enum type");
  std::string verdicts = "verdict";
  for (const std::string& v : kBenchmarkVerdicts) verdicts += "|" + v;
  lines.exactly(verdicts);
  lines.exactly("1 planners");
  x.planner = lines.next();
}

}  // namespace

BenchmarkExperiment read_ompl_benchmark_log(const std::string& path) {
  LogLines lines(path, read_text_file(path, 1'000'000'000, "OMPL benchmark log"));
  BenchmarkExperiment x;
  header(lines, x);
  const int common = static_cast<int>(number(lines.before(" common properties"), lines));
  for (int i = 0; i < common; ++i) {
    const std::string line = lines.next();
    const std::size_t eq = line.find(" = ");
    if (eq == std::string::npos) throw lines.error("expected 'name = value'");
    x.settings.emplace_back(line.substr(0, eq), line.substr(eq + 3));
  }
  lines.exactly(std::to_string(benchmark_run_properties().size()) + " properties for each run");
  for (const std::string& p : benchmark_run_properties()) lines.exactly(p);
  const int runs = static_cast<int>(number(lines.before(" runs"), lines));
  for (int i = 0; i < runs; ++i) x.runs.push_back(run(lines.next(), lines));
  lines.exactly(".");
  return x;
}

}  // namespace amflat::exports
