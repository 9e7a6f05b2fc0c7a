#include "batch_summary.hpp"

#include "amflat/io/text_file.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>

namespace amflat::cli {

const std::vector<std::string> kSummaryColumns = {
    "scene",           "file",         "feasible",      "stage",        "planning_time_s",
    "optimization_time_s", "total_time_s", "trajectory_duration_s", "worst_margin_constraint", "worst_margin",
    "min_clearance_m", "tracking_rms", "robust_success_rate", "robust_worst_error_m", "expected", "matches", "failure"};

namespace {

using json = nlohmann::json;

const std::set<std::string> kNumberColumns = {"planning_time_s",       "optimization_time_s", "total_time_s",
                                              "trajectory_duration_s", "worst_margin",        "min_clearance_m",
                                              "tracking_rms",          "robust_success_rate", "robust_worst_error_m"};

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string md_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out;
}

// A number cell of summary.csv (17 digits) with 4.
std::string md_number(const std::string& cell) {
  if (cell.empty()) return "";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.4g", std::strtod(cell.c_str(), nullptr));
  return buffer;
}

// The records of a CSV text: cells may be quoted, with "" escapes and line breaks inside.
std::vector<std::vector<std::string>> csv_records(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted && c == '"' && i + 1 < text.size() && text[i + 1] == '"') cell += '"', ++i;
    else if (c == '"') quoted = !quoted;
    else if (quoted || (c != ',' && c != '\n')) cell += c;
    else if (c == ',') record.push_back(cell), cell.clear();
    else record.push_back(cell), cell.clear(), records.push_back(record), record.clear();
  }
  if (!cell.empty() || !record.empty()) record.push_back(cell), records.push_back(record);
  return records;
}

}  // namespace

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  std::string out;
  for (const std::string& c : kSummaryColumns) out += (out.empty() ? "" : ",") + c;
  out += "\n";
  for (const SummaryRow& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + csv_text(row[i]);
    out += "\n";
  }
  return out;
}

std::string summary_md(const std::vector<SummaryRow>& rows, const std::string& counts) {
  std::string out = "# amflat batch\n\n" + counts + "\n\n|";
  std::string rule = "|";
  for (const std::string& c : kSummaryColumns) out += " " + c + " |", rule += "---|";
  out += "\n" + rule + "\n";
  for (const SummaryRow& row : rows) {
    out += "|";
    for (std::size_t i = 0; i < row.size(); ++i)
      out += " " + (kNumberColumns.count(kSummaryColumns[i]) ? md_number(row[i]) : md_text(row[i])) + " |";
    out += "\n";
  }
  return out;
}

std::string counts_text(const std::vector<SummaryRow>& rows, const std::string& shard) {
  std::size_t n_feasible = 0, n_infeasible = 0, n_other = 0;
  for (const SummaryRow& row : rows) {
    const std::string& stage = row[3];
    (row[2] == "true" ? n_feasible : stage == "timeout" || stage == "crash" || stage == "error" ? n_other : n_infeasible) += 1;
  }
  std::ostringstream s;
  s << rows.size() << " scene" << (rows.size() == 1 ? "" : "s") << ": " << n_feasible << " feasible, " << n_infeasible
    << " infeasible, " << n_other << " without a verdict (timeout, crash or error)";
  if (!shard.empty()) s << "; shard " << shard;
  return s.str();
}

std::vector<SummaryRow> read_summary_csv(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path, 1'000'000'000, "CSV file");
  } catch (const FileReadError& e) {
    throw std::invalid_argument(e.what());
  }
  std::vector<std::vector<std::string>> records = csv_records(text);
  if (records.empty() || records[0] != kSummaryColumns)
    throw std::invalid_argument(path + ":1: not the header of amflat batch's summary.csv");
  for (std::size_t r = 1; r < records.size(); ++r)
    if (records[r].size() != kSummaryColumns.size())
      throw std::invalid_argument(path + ": record " + std::to_string(r + 1) + ": " + std::to_string(records[r].size()) +
                                  " cells, not " + std::to_string(kSummaryColumns.size()));
  return {records.begin() + 1, records.end()};
}

std::string batch_json(const BatchRecord& record) {
  json scenes = json::array();
  for (std::size_t i = 0; i < record.names.size(); ++i)
    scenes.push_back({{"name", record.names[i]}, {"file", record.files[i]}});
  const json j = {{"schema", "amflat.batch"},
                  {"version", 1},
                  {"shard", {{"index", record.shard_index}, {"count", record.shard_count}}},
                  {"scenes", scenes},
                  {"ompl_log", record.ompl_log.empty() ? json(nullptr) : json(record.ompl_log)}};
  return j.dump(2) + "\n";
}

BatchRecord read_batch_json(const std::string& path) {
  auto fail = [&](const std::string& what) { return std::invalid_argument(path + ": " + what); };
  json j;
  try {
    j = json::parse(read_text_file(path, kMaxJsonBytes, "JSON file"));
  } catch (const FileReadError& e) {
    throw std::invalid_argument(e.what());
  } catch (const json::exception& e) {
    throw fail(std::string("not JSON (") + e.what() + ")");
  }
  if (!j.is_object() || j.value("schema", "") != "amflat.batch" || j.value("version", 0) != 1)
    throw fail("schema: not an amflat.batch version 1 file");
  BatchRecord r;
  try {
    r.shard_index = j.at("shard").at("index").get<int>();
    r.shard_count = j.at("shard").at("count").get<int>();
    for (const json& s : j.at("scenes")) {
      r.names.push_back(s.at("name").get<std::string>());
      r.files.push_back(s.at("file").get<std::string>());
    }
    if (j.contains("ompl_log") && j["ompl_log"].is_string()) r.ompl_log = j["ompl_log"].get<std::string>();
  } catch (const json::exception& e) {
    throw fail(std::string("shard or scenes: ") + e.what());
  }
  if (r.shard_count < 1 || r.shard_index < 1 || r.shard_index > r.shard_count) throw fail("shard: index not in 1..count");
  return r;
}

}  // namespace amflat::cli
