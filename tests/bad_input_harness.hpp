// The harness of the bad-input tests (test_cli_bad_input*.cpp): the `amflat` binary run under
// limits (memory, time) a few at a time, the contract every bad-input case must show (exit 2, a
// message naming the file and the problem, never a signal or a hang, no output left behind),
// and scratch files (missing, unreadable, empty, garbage, edited copies of valid CSV files).
#pragma once

#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace amflat::bad_input {

using namespace amflat::testing;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Running the binary under limits

struct Outcome {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;      // the signal that killed it, 0 if none
  bool timed_out = false;
  double seconds = 0.0;  // from start to the end of its output (an upper bound when run in a batch)
  std::string output;    // stdout and stderr
};

inline std::string limited_command(const std::string& args) {
  return "ulimit -v 4000000; exec timeout 20 " + std::string(AMFLAT_EXECUTABLE) + " " + args + " 2>&1";
}

inline Outcome finish(FILE* pipe, std::chrono::steady_clock::time_point start) {
  Outcome o;
  char buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) o.output.append(buffer, n);
  const int status = pclose(pipe);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFSIGNALED(status)) {
    o.signal = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    o.exit_code = WEXITSTATUS(status);
    if (o.exit_code == 124) o.timed_out = true;                                 // timeout's own code
    if (o.exit_code > 128 && o.exit_code < 128 + 32) o.signal = o.exit_code - 128;  // 128 + signal
  }
  return o;
}

// The binary is rebuilt by others from time to time: while it is missing or being written, the
// shell or timeout cannot start it (126, 127).
inline bool could_not_start(const Outcome& o) {
  return (o.exit_code == 126 || o.exit_code == 127) &&
         (o.output.find("failed to run command") != std::string::npos ||
          o.output.find("not found") != std::string::npos ||
          o.output.find("No such file") != std::string::npos ||
          o.output.find("Permission denied") != std::string::npos || o.output.find("busy") != std::string::npos);
}

inline Outcome run_once(const std::string& args) {
  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = popen(limited_command(args).c_str(), "r");
  if (!pipe) return {};
  return finish(pipe, start);
}

inline Outcome run_limited(const std::string& args) {
  for (int attempt = 0;; ++attempt) {
    Outcome o = run_once(args);
    if (!could_not_start(o) || attempt == 60) return o;
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
}

// Runs the commands concurrently (a few at a time); the outcomes in the same order.
inline std::vector<Outcome> run_batch(const std::vector<std::string>& args) {
  std::vector<Outcome> outcomes(args.size());
  constexpr std::size_t kAtOnce = 8;
  for (std::size_t first = 0; first < args.size(); first += kAtOnce) {
    const std::size_t last = std::min(args.size(), first + kAtOnce);
    std::vector<FILE*> pipes;
    std::vector<std::chrono::steady_clock::time_point> starts;
    for (std::size_t i = first; i < last; ++i) {
      starts.push_back(std::chrono::steady_clock::now());
      pipes.push_back(popen(limited_command(args[i]).c_str(), "r"));
    }
    for (std::size_t i = first; i < last; ++i)
      outcomes[i] = pipes[i - first] ? finish(pipes[i - first], starts[i - first]) : Outcome{};
  }
  for (std::size_t i = 0; i < args.size(); ++i)
    if (could_not_start(outcomes[i])) outcomes[i] = run_limited(args[i]);
  return outcomes;
}

inline std::string shorten(const std::string& text) {
  return text.size() <= 3000 ? text : text.substr(0, 3000) + "... [" + std::to_string(text.size()) + " bytes]";
}

// ---------------------------------------------------------------------------------------------
// Cases and what every one of them must show

struct Case {
  std::string label;                  // which subcommand / variant, shown on failure
  std::string args;                   // amflat's arguments
  std::string out;                    // the output it was asked to write; "" for none
  bool out_is_dir = false;            // track writes a directory
  std::vector<std::string> mentions;  // the message must contain each of these
};

inline bool path_exists(const std::string& path) {
  std::error_code error;
  return fs::exists(fs::symlink_status(path, error));
}

inline void expect_no_output(const Case& c) {
  if (c.out.empty()) return;
  if (c.out_is_dir) {
    if (!fs::is_directory(c.out)) {
      EXPECT_FALSE(path_exists(c.out)) << c.out;
      return;
    }
    std::vector<std::string> left;
    for (const auto& entry : fs::directory_iterator(c.out)) left.push_back(entry.path().filename().string());
    std::string names;
    for (const auto& name : left) names += " " + name;
    EXPECT_TRUE(left.empty()) << c.out << " holds" << names;
    return;
  }
  if (c.out.rfind("/proc/", 0) != 0) {
    EXPECT_FALSE(path_exists(c.out)) << c.out;
  }
  EXPECT_EQ(temporary_files_of(c.out), "") << c.out;
}

inline void expect_rejected(const Outcome& r, const std::vector<std::string>& mentions) {
  EXPECT_EQ(r.signal, 0) << "killed by signal " << r.signal << ": " << shorten(r.output);
  EXPECT_FALSE(r.timed_out) << "still running after 20 s: " << shorten(r.output);
  EXPECT_EQ(r.exit_code, 2) << shorten(r.output);
  for (const std::string& m : mentions)
    EXPECT_NE(r.output.find(m), std::string::npos) << "expected \"" << m << "\" in:\n" << shorten(r.output);
}

// Runs every case (concurrently) and checks the bad-input contract on each.
inline std::vector<Outcome> expect_all_rejected(const std::vector<Case>& cases) {
  std::vector<std::string> args;
  for (const Case& c : cases) args.push_back(c.args);
  const std::vector<Outcome> outcomes = run_batch(args);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].label + ": amflat " + (cases[i].args.size() < 400 ? cases[i].args : "..."));
    expect_rejected(outcomes[i], cases[i].mentions);
    expect_no_output(cases[i]);
  }
  return outcomes;
}

// ---------------------------------------------------------------------------------------------
// Scratch files

inline std::string path_for(const std::string& name) { return temp("badin_" + name); }

// An output path that does not exist yet (nor a temporary file of it).
inline std::string fresh_out(const std::string& name) {
  const std::string path = path_for("out_" + name);
  std::error_code error;
  fs::remove_all(path, error);
  std::stringstream leftovers(temporary_files_of(path));
  for (std::string leftover; leftovers >> leftover;) fs::remove_all(fs::path(path).parent_path() / leftover, error);
  return path;
}

inline std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = path_for(name);
  std::error_code error;
  fs::remove_all(path, error);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

inline std::string make_directory(const std::string& name) {
  const std::string path = path_for(name);
  std::error_code error;
  fs::remove_all(path, error);
  fs::create_directories(path);
  return path;
}

inline std::string missing_file(const std::string& name) {
  const std::string path = path_for(name);
  std::error_code error;
  fs::remove_all(path, error);
  return path;
}

// A copy of `source` with mode 000, or "" when this process can read it anyway (root).
inline std::string unreadable_copy(const std::string& name, const std::string& source) {
  const std::string path = path_for(name);
  std::error_code error;
  fs::remove_all(path, error);
  write_file(name, read_text(source));
  ::chmod(path.c_str(), 0);
  if (::access(path.c_str(), R_OK) == 0 || std::ifstream(path).good()) return "";
  return path;
}

// Random bytes, NULs included (the same bytes on every run).
inline std::string garbage(unsigned seed, std::size_t size) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string bytes(size, '\0');
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<char>(byte(random));
  for (std::size_t i = 7; i < size; i += 97) bytes[i] = '\0';
  return bytes;
}

inline std::string regex_escape(const std::string& text) {
  static const std::regex special(R"([.^$|()\[\]{}*+?\\])");
  return std::regex_replace(text, special, R"(\$&)");
}

// "PATH:LINE:COLUMN: " somewhere in the output.
inline bool names_line_and_column(const std::string& output, const std::string& path) {
  return std::regex_search(output, std::regex(regex_escape(path) + ":[0-9]+:[0-9]+: "));
}

// The default scene with `from` replaced by `to` (anywhere in the file).
inline std::string scene_variant(const std::string& name, const std::string& from, const std::string& to) {
  return variant("badin_" + name, from, to);
}

// ---------------------------------------------------------------------------------------------
// A CSV file as text cells, for editing the valid base files

struct CsvText {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // data row r is written on line r + 2

  static CsvText load(const std::string& path) {
    CsvText csv;
    std::stringstream lines(read_text(path));
    for (std::string line; std::getline(lines, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> cells;
      std::stringstream cell_stream(line);
      for (std::string cell; std::getline(cell_stream, cell, ',');) cells.push_back(cell);
      if (csv.header.empty())
        csv.header = cells;
      else
        csv.rows.push_back(cells);
    }
    return csv;
  }

  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  CsvText& set(std::size_t row, const std::string& column, const std::string& value) {
    rows.at(row).at(col(column)) = value;
    return *this;
  }
  CsvText& add_column(const std::string& name, const std::string& value) {
    header.push_back(name);
    for (auto& row : rows) row.push_back(value);
    return *this;
  }
  CsvText& drop_column(const std::string& name) {
    const std::size_t c = col(name);
    header.erase(header.begin() + static_cast<long>(c));
    for (auto& row : rows) row.erase(row.begin() + static_cast<long>(c));
    return *this;
  }
  CsvText& rename_column(const std::string& from, const std::string& to) {
    header.at(col(from)) = to;
    return *this;
  }
  CsvText& keep_rows(std::size_t n) {
    rows.resize(n);
    return *this;
  }
  std::string text() const {
    auto join = [](const std::vector<std::string>& cells) {
      std::string line;
      for (std::size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
      return line + "\n";
    };
    std::string out = join(header);
    for (const auto& row : rows) out += join(row);
    return out;
  }
  std::string write(const std::string& name) const { return write_file(name, text()); }
};

inline CsvText base_inputs() { return CsvText::load(scene("inputs/paper_delivery_arm_swing.csv")); }
inline CsvText base_flat() { return CsvText::load(scene("flat/paper_delivery_move.csv")); }

}  // namespace amflat::bad_input
