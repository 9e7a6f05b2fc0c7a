// Running the `amflat` binary from tests, and scratch files for it.
#pragma once

#include "temp_files.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>

namespace amflat::testing {

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

// A shell command line, with its stderr in the output.
inline CommandResult run_shell(const std::string& command_line) {
  const std::string command = "(" + command_line + ") 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

inline CommandResult run_amflat(const std::string& args) { return run_shell(std::string(AMFLAT_EXECUTABLE) + " " + args); }

// amflat run with DIR as the working folder.
inline CommandResult run_amflat_in(const std::string& dir, const std::string& args) {
  return run_shell("cd '" + dir + "' && " + std::string(AMFLAT_EXECUTABLE) + " " + args);
}

inline std::string scene(const std::string& name) { return std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name; }
inline std::string temp(const std::string& name) { return std::string(AMFLAT_BINARY_DIR) + "/test_cli_" + name; }

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

inline bool exists(const std::string& path) { return std::ifstream(path).good(); }

// The default scene with one line replaced.
inline std::string variant(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = read_text(scene("paper_delivery.yaml"));
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const std::string path = temp(name);
  write_text(path, text);
  return path;
}

// A CSV file's records (cells may be quoted, with "" escapes), as batch's summary.csv writes them.
inline std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') cell += '"', ++i;
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      record.push_back(cell), cell.clear();
    } else if (c == '\n') {
      record.push_back(cell), cell.clear();
      records.push_back(record), record.clear();
    } else {
      cell += c;
    }
  }
  EXPECT_TRUE(cell.empty() && record.empty()) << "the file does not end with a newline";
  return records;
}

}  // namespace amflat::testing
