// Numeric CSV files with a header row: reading with precise error locations, and writing at
// full precision (17 significant digits, round-trippable) through a temporary file that is
// renamed into place only when complete, so that a failed run never leaves a partial file.
#pragma once

#include <fstream>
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

// Reads a numeric CSV file. Every cell must be a finite number; throws CsvError with
// "FILE:LINE: column NAME: problem" otherwise. Blank lines and lines starting with '#' are skipped.
CsvTable read_csv(const std::string& path);

// "%.17g": the double comes back bit-identical when read.
std::string format_double(double value);

class CsvWriter {
 public:
  // Opens PATH.tmp for writing; throws CsvError when that fails.
  CsvWriter(std::string path, const std::vector<std::string>& header);
  ~CsvWriter();  // removes the temporary file unless commit() was called
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  // Appends one row; throws CsvError on a wrong cell count or a non-finite value.
  void write_row(const std::vector<double>& values);
  // Flushes and renames the temporary file to the final path.
  void commit();

 private:
  std::string path_;
  std::string tmp_path_;
  std::size_t columns_;
  std::ofstream out_;
  bool committed_ = false;
  std::size_t rows_written_ = 0;
};

}  // namespace amflat
