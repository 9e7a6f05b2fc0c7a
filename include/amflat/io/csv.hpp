// Numeric CSV files with a header row: reading with precise error locations, and writing at
// full precision (17 significant digits, round-trippable) through an AtomicFile, so that a
// failed run never leaves a partial file.
#pragma once

#include "amflat/io/text_file.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace amflat {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CsvTable {
  std::string source;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> row_line;  // 1-based file line of each row

  // Index of a column, or -1 when absent.
  int find_column(const std::string& name) const;
  // Index of a required column; throws CsvError naming the file and the column.
  int column(const std::string& name) const;
};

// The largest CSV file read (a trajectory file of 2e6 rows is about 1.4 GB).
inline constexpr std::size_t kMaxCsvBytes = 4'000'000'000;

// Reads a numeric CSV file. Every cell must be a finite number; throws CsvError with
// "FILE:LINE: column NAME: problem" otherwise. Blank lines and lines starting with '#' are skipped.
CsvTable read_csv(const std::string& path);

// The sample times of a table in column `column` (e.g. "t"): strictly increasing, spaced by at
// most `max_spacing` s and uniformly, both to one tolerance: intervals d and e agree when
// |d - e| <= 1e-6 d + 8 eps max(1, |t|) (eps the machine epsilon: the rounding of times near t),
// the grid's d being the median of the first three intervals. With MayBeShorter the last
// interval may be shorter (a file that ends exactly at its trajectory's end, as the trajectory
// file). With a `phase_column` (e.g. "payload"), a row that repeats the time of the row before
// and differs from it in that column starts a new phase (a payload change at an instant, its
// state before and after): each phase is then a grid of its own, checked as above.
// Throws CsvError "FILE:LINE: column 't': problem" at the first row that breaks this.
enum class LastInterval { Uniform, MayBeShorter };
// How far two intervals d and e of one grid near time t may differ (s): the tolerance above.
double spacing_tolerance(double spacing, double t);
void check_uniform_times(const CsvTable& table, const std::string& column, double max_spacing,
                         LastInterval last = LastInterval::Uniform, const std::string& phase_column = "");

// "%.17g": the double comes back bit-identical when read.
std::string format_double(double value);

// Without commit() (e.g. an exception) the file is not written and an old one stays.
class CsvWriter {
 public:
  // Opens the temporary file for PATH; throws FileWriteError when that fails.
  CsvWriter(std::string path, const std::vector<std::string>& header);

  // Appends one row; throws CsvError on a wrong cell count or a non-finite value.
  void write_row(const std::vector<double>& values);
  // Puts the file in place; throws FileWriteError.
  void commit();

 private:
  AtomicFile file_;
  std::size_t columns_;
  std::size_t rows_written_ = 0;
  std::string line_;
};

}  // namespace amflat
