// `amflat batch-merge DIRS... --out DIR [--ompl-log FILE]`: the shards of one batch (each
// `amflat batch --shard I/N --out DIR_I`) as one: summary.csv, summary.md and batch.json of the
// whole set, and their OMPL logs as one. Every scene of the set must be in exactly one shard.
#include "commands.hpp"

#include "batch_summary.hpp"
#include "output_dir.hpp"

#include "amflat/exports/ompl_benchmark_log.hpp"
#include "amflat/io/text_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>

namespace amflat::cli {
namespace {

namespace fs = std::filesystem;

struct Shard {
  std::string dir;
  BatchRecord record;
  std::vector<SummaryRow> rows;
};

Shard read_shard(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) throw std::invalid_argument(dir + ": no such folder (a batch's --out)");
  for (const char* name : {"batch.json", "summary.csv"})
    if (!fs::exists(dir + "/" + name))
      throw std::invalid_argument(dir + "/" + name + ": missing (amflat batch writes it into its --out)");
  return {dir, read_batch_json(dir + "/batch.json"), read_summary_csv(dir + "/summary.csv")};
}

std::string shard_text(const Shard& s) {
  return std::to_string(s.record.shard_index) + "/" + std::to_string(s.record.shard_count);
}

// The shards' rows in the set's order; each scene of the set exactly once.
std::vector<SummaryRow> merged_rows(const std::vector<Shard>& shards) {
  const BatchRecord& set = shards.front().record;
  std::map<std::string, std::pair<const SummaryRow*, std::string>> found;  // name -> row, its folder
  for (const Shard& s : shards) {
    if (s.record.names != set.names || s.record.files != set.files)
      throw std::invalid_argument(s.dir + "/batch.json: another scene set than " + shards.front().dir +
                                  "/batch.json's (not shards of one batch)");
    for (const SummaryRow& row : s.rows) {
      if (std::find(set.names.begin(), set.names.end(), row[0]) == set.names.end())
        throw std::invalid_argument(s.dir + "/summary.csv: scene " + row[0] + " is not in the set of its batch.json");
      const auto [at, inserted] = found.try_emplace(row[0], &row, s.dir);
      if (!inserted)
        throw std::invalid_argument("scene " + row[0] + " is present twice: in " + at->second.second + " and in " + s.dir);
    }
  }
  std::vector<SummaryRow> rows;
  for (std::size_t i = 0; i < set.names.size(); ++i) {
    const auto at = found.find(set.names[i]);
    if (at == found.end()) {
      std::string given;
      for (const Shard& s : shards) given += (given.empty() ? "" : ", ") + shard_text(s);
      throw std::invalid_argument("scene " + set.names[i] + " (" + set.files[i] + ") is missing: in none of the shards given (" +
                                  given + ")");
    }
    rows.push_back(*at->second.first);
  }
  return rows;
}

// The shards' logs as one experiment: the runs in the set's order, the times summed.
exports::BenchmarkExperiment merged_log(const std::vector<Shard>& shards, const std::vector<SummaryRow>& rows,
                                        const std::string& out_dir) {
  std::vector<exports::BenchmarkExperiment> logs;
  for (const Shard& s : shards) {
    if (s.record.ompl_log.empty())
      throw std::invalid_argument(s.dir + ": its batch ran without --ompl-log, so there is no log to merge");
    logs.push_back(exports::read_ompl_benchmark_log(s.record.ompl_log));
    const exports::BenchmarkExperiment& log = logs.back();
    if (log.settings != logs.front().settings || log.seed != logs.front().seed || log.planner != logs.front().planner ||
        log.time_limit != logs.front().time_limit)
      throw std::invalid_argument(s.record.ompl_log + ": ran with other options than " + shards.front().record.ompl_log);
    if (log.runs.size() != s.rows.size())
      throw std::invalid_argument(s.record.ompl_log + ": " + std::to_string(log.runs.size()) + " runs, but " + s.dir +
                                  "/summary.csv has " + std::to_string(s.rows.size()) + " scenes");
  }
  exports::BenchmarkExperiment x = logs.front();
  x.name = fs::path(out_dir).lexically_normal().filename().string();
  if (x.name.empty()) x.name = fs::path(out_dir).lexically_normal().parent_path().filename().string();
  x.setup = "amflat batch-merge of " + std::to_string(shards.size()) + " shards\n";
  x.total_time = 0.0;
  x.runs.clear();
  std::map<std::string, exports::BenchmarkRun> runs;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    x.setup += "shard " + shard_text(shards[i]) + " (" + shards[i].dir + ", on " + logs[i].host + "):\n" + logs[i].setup;
    x.total_time += logs[i].total_time;
    x.start_date = std::min(x.start_date, logs[i].start_date);
    if (logs[i].host != x.host) x.host = "several_hosts";
    for (const exports::BenchmarkRun& r : logs[i].runs) runs[r.scene] = r;
  }
  for (const SummaryRow& row : rows) {
    const auto at = runs.find(row[0]);
    if (at == runs.end()) throw std::invalid_argument("scene " + row[0] + ": no run in the shards' OMPL logs");
    x.runs.push_back(at->second);
  }
  return x;
}

int merge(const BatchMergeOptions& o) {
  std::vector<Shard> shards;
  for (const std::string& dir : o.dirs) shards.push_back(read_shard(dir));
  const std::vector<SummaryRow> rows = merged_rows(shards);
  const std::string log_text =
      o.ompl_log.empty() ? "" : exports::ompl_benchmark_log(merged_log(shards, rows, o.out_dir));
  if (const std::string problem = prepare_output_dir(o.out_dir); !problem.empty())
    throw std::invalid_argument("--out " + problem);
  BatchRecord record = shards.front().record;
  record.shard_index = record.shard_count = 1;
  record.ompl_log = o.ompl_log.empty() ? "" : fs::absolute(o.ompl_log).string();
  const std::string counts = counts_text(rows, "");
  write_text_file(o.out_dir + "/summary.csv", summary_csv(rows));
  write_text_file(o.out_dir + "/summary.md", summary_md(rows, counts));
  write_text_file(o.out_dir + "/batch.json", batch_json(record));
  if (!o.ompl_log.empty()) write_text_file(o.ompl_log, log_text);
  std::printf("%zu shards: %s -> %s/summary.csv, summary.md%s\n", shards.size(), counts.c_str(), o.out_dir.c_str(),
              o.ompl_log.empty() ? "" : (", " + o.ompl_log).c_str());
  return kExitOk;
}

}  // namespace

int run_batch_merge(const BatchMergeOptions& o) {
  try {
    return merge(o);
  } catch (const std::exception& e) {  // each names its file, folder or scene
    std::cerr << "error: " << e.what() << "\n";
  }
  return kExitBadInput;
}

}  // namespace amflat::cli
