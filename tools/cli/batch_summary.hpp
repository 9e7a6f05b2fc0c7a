// The batch's summaries (summary.csv, summary.md) and its record of the set (batch.json), as
// `amflat batch` writes them and `amflat batch-merge` reads and combines them.
#pragma once

#include <string>
#include <vector>

namespace amflat::cli {

// summary.csv's columns, in order.
extern const std::vector<std::string> kSummaryColumns;

// One scene's cells, unquoted, in kSummaryColumns order.
using SummaryRow = std::vector<std::string>;

std::string summary_csv(const std::vector<SummaryRow>& rows);
// The same table for people: numbers with 4 significant digits, the counts above.
std::string summary_md(const std::vector<SummaryRow>& rows, const std::string& counts);
// "3 scenes: 2 feasible, 1 infeasible, 0 without a verdict (timeout, crash or error)[; shard I/N]".
std::string counts_text(const std::vector<SummaryRow>& rows, const std::string& shard);

// summary.csv read back; throws std::invalid_argument naming the file (and line) when it is
// missing, not this header, or a row has the wrong cell count.
std::vector<SummaryRow> read_summary_csv(const std::string& path);

// batch.json: the whole sorted set's names and files (before sharding) and the shard, so that
// a merge can tell a missing or repeated scene; the OMPL log written, if any.
struct BatchRecord {
  int shard_index = 1, shard_count = 1;
  std::vector<std::string> names, files;  // the whole set
  std::string ompl_log;                   // as given to --ompl-log; empty: none
};
std::string batch_json(const BatchRecord& record);
// Throws std::invalid_argument naming the file and the field.
BatchRecord read_batch_json(const std::string& path);

}  // namespace amflat::cli
