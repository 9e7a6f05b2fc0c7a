#include "amflat/exports/ompl_benchmark_log.hpp"

#include "amflat/io/csv.hpp"

#include <algorithm>
#include <stdexcept>

namespace amflat::exports {
namespace {

// Debian's libompl reports an empty OMPL_VERSION, so the version is CMake's (omplConfig.cmake).
#ifndef AMFLAT_OMPL_VERSION
#define AMFLAT_OMPL_VERSION "1.5.2"
#endif

// A value the log's line syntax cannot hold (the separator, a line break) made harmless.
std::string one_value(std::string text) {
  std::replace_if(text.begin(), text.end(), [](char c) { return c == ';' || c == '\n' || c == '\r'; }, '_');
  return text;
}

std::string one_word(std::string text) {
  std::replace_if(text.begin(), text.end(), [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }, '_');
  return text.empty() ? "amflat_batch" : text;
}

std::string real(const std::optional<double>& v) { return v ? format_double(*v) : ""; }

// The free text between <<<| and |>>>: a line starting with |>>> would end it early.
std::string setup_block(const std::string& setup) {
  std::string out;
  std::size_t start = 0;
  while (start < setup.size()) {
    std::size_t end = setup.find('\n', start);
    if (end == std::string::npos) end = setup.size();
    const std::string line = setup.substr(start, end - start);
    out += (line.rfind("|>>>", 0) == 0 ? " " : "") + line + "\n";
    start = end + 1;
  }
  return out;
}

int verdict_code(const std::string& verdict) {
  const auto at = std::find(kBenchmarkVerdicts.begin(), kBenchmarkVerdicts.end(), verdict);
  if (at == kBenchmarkVerdicts.end()) throw std::invalid_argument("no benchmark verdict '" + verdict + "'");
  return static_cast<int>(at - kBenchmarkVerdicts.begin());
}

// The run properties, sorted by name as OMPL writes them, and one run's values in that order.
const std::vector<std::string> kProperties = {"min clearance REAL",   "optimization time REAL", "scene STRING",
                                   "solution length REAL", "solved BOOLEAN",         "time REAL",
                                   "trajectory duration REAL", "verdict ENUM",       "waypoint time REAL",
                                   "waypoints solved BOOLEAN"};

std::string run_line(const BenchmarkRun& r) {
  const std::string values[] = {real(r.min_clearance),
                                real(r.optimization_time),
                                one_value(r.scene),
                                real(r.solution_length),
                                r.verdict == "feasible" ? "1" : "0",
                                real(r.time),
                                real(r.trajectory_duration),
                                std::to_string(verdict_code(r.verdict)),
                                real(r.waypoint_time),
                                r.waypoints_solved ? "1" : "0"};
  std::string line;
  for (const std::string& v : values) line += v + "; ";
  return line + "\n";
}

}  // namespace

const std::vector<std::string>& benchmark_run_properties() { return kProperties; }

std::string ompl_benchmark_log(const BenchmarkExperiment& e) {
  std::string out = std::string("OMPL version ") + AMFLAT_OMPL_VERSION + "\n";
  out += "Experiment " + one_word(e.name) + "\n";
  out += "Running on " + one_word(e.host) + "\n";
  out += "Starting at " + one_value(e.start_date) + "\n";
  out += "<<<|\n" + setup_block(e.setup) + "|>>>\n";
  out += std::to_string(e.seed) + " is the random seed\n";
  out += (e.time_limit ? format_double(*e.time_limit) : "inf") + " seconds per run\n";
  out += "inf MB per run\n";
  out += std::to_string(e.runs.size()) + " runs per planner\n";
  out += format_double(e.total_time) + " seconds spent to collect the data\n";
  out += "1 enum type\nverdict";
  for (const std::string& v : kBenchmarkVerdicts) out += "|" + v;
  out += "\n1 planners\n" + one_value(e.planner) + "\n";
  std::vector<std::pair<std::string, std::string>> settings = e.settings;
  std::sort(settings.begin(), settings.end());
  out += std::to_string(settings.size()) + " common properties\n";
  for (const auto& [name, value] : settings) out += one_value(name) + " = " + one_value(value) + "\n";
  out += std::to_string(kProperties.size()) + " properties for each run\n";
  for (const std::string& p : kProperties) out += p + "\n";
  out += std::to_string(e.runs.size()) + " runs\n";
  for (const BenchmarkRun& r : e.runs) out += run_line(r);
  return out + ".\n";
}

}  // namespace amflat::exports
