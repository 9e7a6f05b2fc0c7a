// `amflat batch`: `amflat plan` over a set of scene files, each in a child process of this
// binary (a crash or a timeout of one scene cannot take the batch down), up to --jobs at a
// time; DIR/summary.csv and DIR/summary.md from each DIR/NAME/report.json, DIR/batch.json the
// set and the shard (for batch-merge).
#include "commands.hpp"

#include "amflat/limits/limit_set.hpp"
#include "batch_summary.hpp"
#include "output_dir.hpp"

#include "amflat/exports/ompl_benchmark_log.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/text_file.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/verification/trajectory_audit.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

namespace amflat::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// One scene of the batch and, once run, what its plan concluded.
struct Entry {
  std::string file;  // as found (argument, or folder / name)
  std::string name;  // sub-folder of --out: the file's stem, made unique
  std::optional<SceneExpectation> expect;
  std::string load_error;  // the scene does not load: not run

  // "feasible", "infeasible" (the plan's verdicts), "timeout", "crash", "error".
  std::string status;
  std::string stage;  // the report's stage; the status itself for timeout, crash, error
  std::string failure;
  std::optional<double> planning_time, optimization_time, total_time, duration, worst_margin, min_clearance,
      tracking_rms, robust_success_rate, robust_worst_error;
  std::vector<std::string> skipped_stages;  // switched off for this run (--no-track, --trials 0)
  std::string worst_margin_constraint;
  bool waypoints_solved = false;
  std::optional<double> path_length;  // m, the waypoint legs' weighted lengths summed
};

bool feasible(const Entry& e) { return e.status == "feasible"; }

std::string expected_text(const Entry& e) {
  if (!e.expect) return "";
  std::string text = e.expect->feasible ? "feasible" : "infeasible";
  if (!e.expect->constraint.empty()) text += " (" + e.expect->constraint + ")";
  return text;
}

// Feasible: the audit's binding constraint is the expected one; infeasible: a verdict of
// the plan (not a timeout, crash or error) whose stage or failure names the constraint.
// `word` in `text` as a whole name (not inside a longer one: q1 is not in dq1 or q1_max).
bool names(const std::string& text, const std::string& word) {
  auto name_char = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1))
    if ((at == 0 || !name_char(text[at - 1])) && (at + word.size() == text.size() || !name_char(text[at + word.size()])))
      return true;
  return false;
}

bool matches(const Entry& e) {
  if (!e.expect) return true;
  const std::string& c = e.expect->constraint;
  // An infeasibility at a stage this run switched off cannot be checked: not a mismatch.
  if (!e.expect->feasible && std::find(e.skipped_stages.begin(), e.skipped_stages.end(), c) != e.skipped_stages.end())
    return e.status == "feasible" || e.status == "infeasible";
  if (e.expect->feasible) return e.status == "feasible" && (c.empty() || e.worst_margin_constraint == c);
  return e.status == "infeasible" && (c.empty() || e.stage == c || names(e.failure, c));
}

std::string comma_list(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ", ") + item;
  return text;
}

const std::vector<std::string> kStages = {"hover", "waypoints", "optimization", "collision", "audit", "tracking",
                                          "robustness"};

// Why the scene's expected constraint can never match ("" when it can): a feasible plan binds
// one of the audited constraints (the LimitSet's names and the clearances); an infeasible one
// is decided by a stage or names one of them.
std::string expectation_problem(const Scene& scene) {
  if (!scene.expect || scene.expect->constraint.empty()) return "";
  const std::string& c = scene.expect->constraint;
  std::vector<std::string> known = audited_constraint_names(scene);
  const bool constraint = std::find(known.begin(), known.end(), c) != known.end();
  const bool stage = std::find(kStages.begin(), kStages.end(), c) != kStages.end();
  // The world bounds are listed among the audited constraints but never bind a feasible plan.
  bool world = false;
  const LimitSet limits(scene);
  for (const Limit& l : limits.limits()) world = world || (l.name == c && is_world_limit(l.id.kind));
  if (scene.expect->feasible && world)
    return "expect.constraint: '" + c + "' is a world bound, which never binds a feasible plan; one of: " +
           comma_list(known);
  if (scene.expect->feasible && !constraint)
    return "expect.constraint: '" + c + "' is not a constraint of this robot (k = " + std::to_string(scene.robot.dof()) +
           "); a feasible plan binds one of: " + comma_list(known);
  known.insert(known.end(), kStages.begin(), kStages.end());
  if (!constraint && !stage)
    return "expect.constraint: '" + c + "' is neither a constraint of this robot (k = " +
           std::to_string(scene.robot.dof()) + ") nor a stage; one of: " + comma_list(known);
  return "";
}

// ------------------------------------------------------------------------------ scenes

// Scene files from the arguments (folders: their *.yaml files), sorted by path, each once.
// Throws std::invalid_argument for a path that does not exist.
std::vector<std::string> find_scenes(const std::vector<std::string>& arguments) {
  std::vector<std::string> files;
  for (const std::string& argument : arguments) {
    std::error_code error;
    const fs::file_status status = fs::status(argument, error);
    if (error || !fs::exists(status)) throw std::invalid_argument(argument + ": no such file or folder");
    if (!fs::is_directory(status)) {
      files.push_back(argument);
      continue;
    }
    for (const fs::directory_entry& item : fs::directory_iterator(argument, error)) {
      std::error_code item_error;
      if (item.path().extension() == ".yaml" && !item.is_directory(item_error)) files.push_back(item.path().string());
    }
    if (error) throw std::invalid_argument(argument + ": cannot list the folder (" + error.message() + ")");
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> unique;
  std::set<std::string> seen;
  for (const std::string& f : files) {
    std::error_code error;
    const fs::path canonical = fs::weakly_canonical(f, error);
    if (seen.insert(error ? f : canonical.string()).second) unique.push_back(f);
  }
  return unique;
}

// "I/N" with 1 <= I <= N; false when malformed.
bool parse_shard(const std::string& text, int& index, int& count) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  auto whole = [](const std::string& s, int& value) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return false;
    value = std::stoi(s);
    return true;
  };
  return whole(text.substr(0, slash), index) && whole(text.substr(slash + 1), count) && count >= 1 && index >= 1 &&
         index <= count;
}

// ------------------------------------------------------------------------ the children

struct Child {
  pid_t pid = -1;
  std::size_t entry = 0;
  Clock::time_point start;
};

const char* const kPlanFiles[] = {"waypoints.csv", "trajectory.csv", "flat.csv",   "polynomials.json", "tracking.csv",
                                  "robustness.csv", "report.json",    "report.html", "plan.log"};

// Starts `amflat plan` on the entry, its output into DIR/NAME/plan.log; -1 on failure (with
// the reason in the entry).
pid_t launch(Entry& e, const std::string& out_dir, const BatchOptions& o) {
  const std::string dir = out_dir + "/" + e.name;
  std::error_code error;
  fs::create_directories(dir, error);
  for (const char* stale : kPlanFiles) fs::remove(dir + "/" + stale, error);  // no old verdict read as new
  std::vector<std::string> args = {"amflat", "plan", e.file, "--out", dir};
  if (o.planner_time_limit) {
    std::ostringstream limit;
    limit.precision(17);
    limit << *o.planner_time_limit;
    args.insert(args.end(), {"--planner-time-limit", limit.str()});
  }
  if (o.seed) args.insert(args.end(), {"--seed", std::to_string(*o.seed)});
  if (o.no_track) args.push_back("--no-track");
  if (o.trials) args.insert(args.end(), {"--trials", std::to_string(*o.trials)});
  args.insert(args.end(), {"--jobs", "1"});  // the scenes run in parallel already
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const std::string log = dir + "/plan.log";
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    e.status = e.stage = "error";
    e.failure = "cannot write " + log + " (" + std::strerror(errno) + ")";
    return -1;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv("/proc/self/exe", argv.data());
    const char message[] = "amflat batch: cannot execute /proc/self/exe\n";
    [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  if (pid < 0) {
    e.status = e.stage = "error";
    e.failure = std::string("cannot start a process (") + std::strerror(errno) + ")";
  }
  return pid;
}

std::optional<double> number(const json& j, std::initializer_list<const char*> path) {
  const json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return std::nullopt;
    at = &(*at)[key];
  }
  if (!at->is_number()) return std::nullopt;
  return at->get<double>();
}

std::string text(const json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

// The last non-empty line of a file, for a child that stopped without a report.
std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

// The waypoint stage: solved, and its path's length (OMPL's "solution length").
void read_waypoints(Entry& e, const json& r) {
  if (!r.contains("stages") || !r["stages"].is_object() || !r["stages"].contains("waypoints")) return;
  const json& waypoints = r["stages"]["waypoints"];
  e.waypoints_solved = text(waypoints, "status") == "solved";
  if (!e.waypoints_solved || !waypoints.contains("legs") || !waypoints["legs"].is_array()) return;
  double length = 0.0;
  for (const json& leg : waypoints["legs"])
    if (const auto l = number(leg, {"length"})) length += *l;
  e.path_length = length;
}

// The entry's columns from DIR/NAME/report.json; false when it is missing or unreadable.
bool read_report(Entry& e, const std::string& path) {
  json r;
  try {
    std::ifstream in(path);
    if (!in) return false;
    r = json::parse(in);
  } catch (const std::exception&) {
    return false;
  }
  if (!r.is_object() || !r.contains("feasible") || !r["feasible"].is_boolean()) return false;
  e.status = r["feasible"].get<bool>() ? "feasible" : "infeasible";
  e.stage = text(r, "stage");
  e.failure = text(r, "failure");
  e.planning_time = number(r, {"times_s", "waypoints"});
  const auto optimization = number(r, {"times_s", "optimization"});
  const auto refinement = number(r, {"times_s", "refinement"});
  if (optimization) e.optimization_time = *optimization + refinement.value_or(0.0);
  e.total_time = number(r, {"times_s", "total"});
  e.duration = number(r, {"duration_s"});
  e.min_clearance = number(r, {"clearance", "min_m"});
  // The worst margin is the binding constraint's (the largest fraction of its limit used).
  if (r.contains("stages") && r["stages"].is_object() && r["stages"].contains("audit")) {
    const json& audit = r["stages"]["audit"];
    e.worst_margin_constraint = text(audit, "binding_constraint");
    if (r.contains("constraints") && r["constraints"].is_array())
      for (const json& c : r["constraints"])
        if (c.is_object() && text(c, "name") == e.worst_margin_constraint) e.worst_margin = number(c, {"margin"});
  }
  // Tracking: the largest RMS among the CoM position channels (unit m).
  if (r.contains("stages") && r["stages"].is_object() && r["stages"].contains("tracking")) {
    const json& tracking = r["stages"]["tracking"];
    if (tracking.is_object() && tracking.contains("errors") && tracking["errors"].is_array())
      for (const json& channel : tracking["errors"]) {
        const auto rms = number(channel, {"rms"});
        if (channel.is_object() && text(channel, "unit") == "m" && rms)
          e.tracking_rms = std::max(e.tracking_rms.value_or(0.0), *rms);
      }
  }
  read_waypoints(e, r);
  if (r.contains("stages") && r["stages"].is_object())
    for (const auto& [name, stage] : r["stages"].items())
      if (stage.is_object() && text(stage, "status") == "skipped") e.skipped_stages.push_back(name);
  // Robustness: the share of trials that succeeded and the worst CoM error after settling.
  if (r.contains("stages") && r["stages"].is_object() && r["stages"].contains("robustness")) {
    const json& robust = r["stages"]["robustness"];
    e.robust_success_rate = number(robust, {"success_rate"});
    e.robust_worst_error = number(robust, {"worst_errors", "com_m"});
  }
  return true;
}

void finish(Entry& e, int wait_status, bool timed_out, double seconds, const std::string& out_dir, double timeout) {
  const std::string dir = out_dir + "/" + e.name;
  if (timed_out) {
    e.status = e.stage = "timeout";
    std::ostringstream s;
    s << "no verdict within the --timeout of " << timeout << " s (the plan was killed)";
    e.failure = s.str();
  } else if (WIFSIGNALED(wait_status)) {
    e.status = e.stage = "crash";
    e.failure = "amflat plan was killed by signal " + std::to_string(WTERMSIG(wait_status)) + " (" +
                strsignal(WTERMSIG(wait_status)) + ")";
  } else {
    const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
    if ((code == kExitOk || code == kExitInfeasible) && read_report(e, dir + "/report.json")) {
      if (!e.total_time) e.total_time = seconds;
      return;
    }
    e.status = e.stage = "error";
    const std::string line = last_line(dir + "/plan.log");
    e.failure = "amflat plan exited with " + std::to_string(code) +
                (code == kExitOk || code == kExitInfeasible ? " but wrote no readable report.json" : "") +
                (line.empty() ? "" : ": " + line);
  }
  e.total_time = seconds;
}

// ---------------------------------------------------------------------------- progress

// Not a terminal: one plain line per finished scene. A terminal: one line, rewritten as scenes
// start and finish ("[3/12] quad_k0: feasible, 0.4 s; running: corridor, forest"); scenes
// without a verdict (timeout, crash, error) also get a line of their own that stays.
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(::isatty(STDOUT_FILENO) == 1) {}

  void finished(const Entry& e, std::size_t done) {
    std::ostringstream line;
    line << e.name << ": " << e.status;
    if (e.status != "feasible" && !e.failure.empty()) line << " (" << e.failure << ")";
    if (e.total_time) line << ", " << std::fixed << std::setprecision(1) << *e.total_time << " s";
    const std::string counted = "[" + std::to_string(done) + "/" + std::to_string(total_) + "] " + line.str();
    if (!tty_ || (e.status != "feasible" && e.status != "infeasible")) {
      std::printf("%s%s\n", tty_ ? "\r\033[K" : "", counted.c_str());
      std::fflush(stdout);
    }
    last_ = e.name + ": " + e.status;
    if (e.total_time) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, ", %.1f s", *e.total_time);
      last_ += seconds;
    }
  }

  // The terminal's line: how many are done, the last one finished, the ones running.
  void refresh(std::size_t done, const std::vector<std::string>& running) {
    if (!tty_) return;
    std::string line = "[" + std::to_string(done) + "/" + std::to_string(total_) + "]";
    if (!last_.empty()) line += " " + last_;
    if (!running.empty()) {
      line += last_.empty() ? " running: " : "; running: ";
      for (std::size_t i = 0; i < running.size(); ++i) line += (i ? ", " : "") + running[i];
    }
    winsize size{};
    if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 1 && line.size() >= size.ws_col)
      line = line.substr(0, size.ws_col - 1);
    std::printf("\r%s\033[K", line.c_str());
    std::fflush(stdout);
  }

  void end() {
    if (tty_) std::printf("\r\033[K");
    std::fflush(stdout);
  }

 private:
  std::size_t total_;
  bool tty_;
  std::string last_;
};

// --------------------------------------------------------------------------- summaries

std::string csv_number(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return "";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", *v);
  return buffer;
}

// The entry's summary.csv cells, in kSummaryColumns order.
SummaryRow summary_row(const Entry& e) {
  return {e.name,
          e.file,
          feasible(e) ? "true" : "false",
          e.stage,
          csv_number(e.planning_time),
          csv_number(e.optimization_time),
          csv_number(e.total_time),
          csv_number(e.duration),
          e.worst_margin_constraint,
          csv_number(e.worst_margin),
          csv_number(e.min_clearance),
          csv_number(e.tracking_rms),
          csv_number(e.robust_success_rate),
          csv_number(e.robust_worst_error),
          expected_text(e),
          e.expect ? (matches(e) ? "true" : "false") : "",
          e.failure};
}

// ------------------------------------------------------------------ OMPL benchmark log

exports::BenchmarkRun benchmark_run(const Entry& e) {
  exports::BenchmarkRun r;
  r.scene = e.name;
  r.verdict = e.status;
  r.waypoints_solved = e.waypoints_solved;
  r.time = e.total_time;
  r.waypoint_time = e.planning_time;
  r.optimization_time = e.optimization_time;
  r.trajectory_duration = e.duration;
  r.solution_length = e.path_length;
  r.min_clearance = e.min_clearance;
  return r;
}

std::string host_name() {
  char name[256] = {};
  return ::gethostname(name, sizeof name - 1) == 0 ? name : "localhost";
}

// What the batch ran, as the experiment's free text: a reader of the database sees the options.
std::string setup_text(const std::vector<Entry>& entries, const BatchOptions& o) {
  std::ostringstream s;
  s << "amflat " << AMFLAT_VERSION << " batch: amflat plan on each scene, one run per scene"
    << (o.shard.empty() ? "" : ", shard " + o.shard) << "\n";
  s << "--planner-time-limit " << o.planner_time_limit.value_or(PlanCommandOptions().planner_time_limit) << " s, --seed "
    << o.seed.value_or(1) << ", --trials " << o.trials.value_or(PlanCommandOptions().robustness.trials)
    << (o.no_track ? ", --no-track" : "") << (o.timeout ? ", --timeout " + short_number(*o.timeout) + " s" : "") << "\n";
  for (const Entry& e : entries) s << e.name << ": " << e.file << "\n";
  return s.str();
}

BatchRecord batch_record(const std::vector<Entry>& all, int shard_index, int shard_count, const std::string& ompl_log) {
  BatchRecord r;
  r.shard_index = shard_index;
  r.shard_count = shard_count;
  for (const Entry& e : all) r.names.push_back(e.name), r.files.push_back(e.file);
  r.ompl_log = ompl_log.empty() ? "" : fs::absolute(ompl_log).string();  // a merge may run elsewhere
  return r;
}

exports::BenchmarkExperiment benchmark_experiment(const std::vector<Entry>& entries, const BatchOptions& o,
                                                  std::time_t start, double seconds) {
  exports::BenchmarkExperiment x;
  const fs::path out = fs::path(o.out_dir).lexically_normal();
  x.name = (out.has_filename() ? out.filename() : out.parent_path().filename()).string();
  x.host = host_name();
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%S", std::localtime(&start));
  x.start_date = date;
  x.setup = setup_text(entries, o);
  x.seed = o.seed.value_or(1);
  x.time_limit = o.timeout;
  x.total_time = seconds;
  const PlanCommandOptions plan;
  x.planner = "amflat plan " + plan.planner;
  x.settings = {{"planner", plan.planner},
                {"planner_time_limit", format_double(o.planner_time_limit.value_or(plan.planner_time_limit))},
                {"seed", std::to_string(x.seed)},
                {"track", o.no_track ? "false" : "true"},
                {"trials", std::to_string(o.trials.value_or(plan.robustness.trials))}};
  for (const Entry& e : entries) x.runs.push_back(benchmark_run(e));
  return x;
}

}  // namespace

int run_batch(const BatchOptions& o) {
  const auto batch_start = Clock::now();
  const std::time_t started = std::time(nullptr);
  std::vector<std::string> files;
  try {
    files = find_scenes(o.scenes);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (files.empty()) {
    std::cerr << "error: no scene files (*.yaml) in";
    for (const std::string& argument : o.scenes) std::cerr << " " << argument;
    std::cerr << "\n";
    return kExitBadInput;
  }
  int shard_index = 1, shard_count = 1;
  if (!o.shard.empty() && !parse_shard(o.shard, shard_index, shard_count)) {
    std::cerr << "error: --shard: expected I/N with 1 <= I <= N (e.g. 2/4), got '" << o.shard << "'\n";
    return kExitBadInput;
  }

  // Names over the whole sorted set, before sharding: every shard names a scene alike.
  std::vector<Entry> all;
  std::set<std::string> names;
  for (const std::string& f : files) {
    Entry e;
    e.file = f;
    const std::string stem = fs::path(f).stem().string();
    e.name = stem;
    for (int n = 2; !names.insert(e.name).second; ++n) e.name = stem + "_" + std::to_string(n);
    all.push_back(e);
  }
  std::vector<Entry> entries;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(shard_count)) == shard_index - 1) entries.push_back(all[i]);

  if (const std::string problem = prepare_output_dir(o.out_dir); !problem.empty()) {
    std::cerr << "error: --out " << problem << "\n";
    return kExitBadInput;
  }
  std::unique_ptr<AtomicFile> ompl_log;  // opened now: an unwritable one fails before any plan
  try {
    if (!o.ompl_log.empty()) ompl_log = std::make_unique<AtomicFile>(o.ompl_log);
  } catch (const FileWriteError& e) {
    std::cerr << "error: --ompl-log " << e.what() << "\n";
    return kExitBadInput;
  }
  for (Entry& e : entries) {
    try {
      const Scene scene = load_scene_file(e.file);
      e.expect = scene.expect;
      if (const std::string problem = expectation_problem(scene); !problem.empty()) e.load_error = e.file + ": " + problem;
    } catch (const SceneError& error) {
      e.load_error = error.what();
    }
  }

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t jobs = o.jobs > 0 ? static_cast<std::size_t>(o.jobs) : cores;
  Progress progress(entries.size());
  std::vector<Child> running;
  std::size_t next = 0, done = 0;
  auto running_names = [&] {
    std::vector<std::string> names_running;
    for (const Child& c : running) names_running.push_back(entries[c.entry].name);
    return names_running;
  };
  while (done < entries.size()) {
    bool changed = false;
    while (running.size() < jobs && next < entries.size()) {
      changed = true;
      Entry& e = entries[next];
      const std::size_t index = next++;
      if (!e.load_error.empty()) {
        e.status = e.stage = "error";
        e.failure = e.load_error;
      } else if (const pid_t pid = launch(e, o.out_dir, o); pid > 0) {
        running.push_back({pid, index, Clock::now()});
        continue;
      }
      progress.finished(e, ++done);
    }
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const double seconds = std::chrono::duration<double>(Clock::now() - it->start).count();
      pid_t ended = ::waitpid(it->pid, &status, WNOHANG);
      bool timed_out = false;
      if (ended == 0 && o.timeout && seconds > *o.timeout) {
        ::kill(it->pid, SIGKILL);
        ended = ::waitpid(it->pid, &status, 0);
        timed_out = true;
      }
      if (ended == 0) {
        ++it;
        continue;
      }
      Entry& e = entries[it->entry];
      if (ended < 0) status = 0, e.failure = "lost track of the plan process";
      finish(e, status, timed_out, seconds, o.out_dir, o.timeout.value_or(0.0));
      it = running.erase(it);
      progress.finished(e, ++done);
      changed = true;
    }
    if (changed) progress.refresh(done, running_names());
    else if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  progress.end();

  std::vector<SummaryRow> rows;
  for (const Entry& e : entries) rows.push_back(summary_row(e));
  const std::string counts = counts_text(rows, o.shard);
  try {
    write_text_file(o.out_dir + "/summary.csv", summary_csv(rows));
    write_text_file(o.out_dir + "/summary.md", summary_md(rows, counts));
    write_text_file(o.out_dir + "/batch.json", batch_json(batch_record(all, shard_index, shard_count, o.ompl_log)));
    if (ompl_log) {
      const double seconds = std::chrono::duration<double>(Clock::now() - batch_start).count();
      ompl_log->write(exports::ompl_benchmark_log(benchmark_experiment(entries, o, started, seconds)));
      ompl_log->commit();
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::printf("%s -> %s/summary.csv, summary.md%s\n", counts.c_str(), o.out_dir.c_str(),
              o.ompl_log.empty() ? "" : (", " + o.ompl_log).c_str());

  if (!o.check_expect) {
    const bool all_feasible = std::all_of(entries.begin(), entries.end(), feasible);
    for (const Entry& e : entries)
      if (!feasible(e))
        std::fprintf(stderr, "not feasible: %s (%s): %s: %s\n", e.name.c_str(), e.file.c_str(), e.status.c_str(),
                     e.failure.c_str());
    return all_feasible ? kExitOk : kExitInfeasible;
  }
  std::size_t declared = 0, mismatches = 0, unreadable = 0;
  for (const Entry& e : entries) {
    if (!e.load_error.empty()) {  // its expectation cannot be known: a regression suite must not pass
      ++unreadable;
      std::fprintf(stderr, "mismatch: %s (%s): the scene does not load: %s\n", e.name.c_str(), e.file.c_str(),
                   e.load_error.c_str());
      continue;
    }
    if (!e.expect) continue;
    ++declared;
    if (matches(e)) continue;
    ++mismatches;
    std::string got = e.status;
    if (e.status == "feasible" && !e.worst_margin_constraint.empty()) got += " (binding " + e.worst_margin_constraint + ")";
    if (e.status != "feasible" && !e.failure.empty())
      got += " (" + (e.stage.empty() || e.stage == e.status ? "" : e.stage + ": ") + e.failure + ")";
    std::fprintf(stderr, "mismatch: %s (%s): expected %s, got %s\n", e.name.c_str(), e.file.c_str(),
                 expected_text(e).c_str(), got.c_str());
  }
  std::printf("expectations: %zu declared, %zu met, %zu not met", declared, declared - mismatches, mismatches);
  if (unreadable > 0) std::printf("; %zu scene%s not loading", unreadable, unreadable == 1 ? "" : "s");
  std::printf("\n");
  mismatches += unreadable;
  return mismatches == 0 ? kExitOk : kExitInfeasible;
}

}  // namespace amflat::cli
