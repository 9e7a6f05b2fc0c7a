#include "amflat/io/csv.hpp"

#include "amflat/io/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <filesystem>
#include <sstream>
#include <string_view>

namespace amflat {
namespace {

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

bool parse_finite(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  // ERANGE on underflow (1e-320, a subnormal, or 1e-400, zero) still gives the nearest double;
  // only an overflow (HUGE_VAL) is not a finite number.
  return end == text.c_str() + text.size() && std::isfinite(value);
}

}  // namespace

// Text from a file as a message may show it: bytes that are not printable ASCII as \xNN.
std::string printable(const std::string& text) {
  std::string out;
  for (const unsigned char c : text) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02X", c);
      out += escaped;
    }
  }
  return out;
}

// A cell quoted in a message, cut to 40 characters.
std::string quote_cell(const std::string& cell) {
  return "'" + printable(cell.size() > 40 ? cell.substr(0, 37) + "..." : cell) + "'";
}

int CsvTable::find_column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::column(const std::string& name) const {
  const int index = find_column(name);
  if (index < 0) throw CsvError(source + ":1: missing column " + quote_cell(name));
  return index;
}

CsvTable read_csv(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path, kMaxCsvBytes, "CSV file");
  } catch (const FileReadError& e) {
    throw CsvError(e.what());
  }
  CsvTable table;
  table.source = path;
  // Lines end at LF, CR LF or a lone CR (old Mac files): the file is split at LF, then each
  // piece at CR.
  // Views into the text: a file of 2e6 rows is not copied line by line.
  std::vector<std::string_view> lines;
  const std::string_view all(text);
  for (std::size_t at = 0; at < all.size();) {
    const std::size_t lf = std::min(all.find('\n', at), all.size());
    const std::string_view piece = all.substr(at, lf - at);
    at = lf + 1;
    std::size_t start = 0;
    for (std::size_t cr = piece.find('\r'); cr != std::string_view::npos; cr = piece.find('\r', start)) {
      if (cr + 1 < piece.size()) lines.push_back(piece.substr(start, cr - start));
      else break;  // a CR LF ending
      start = cr + 1;
    }
    lines.push_back(piece.substr(start, piece.size() - start - (piece.size() > start && piece.back() == '\r')));
  }
  // A UTF-8 byte order mark (spreadsheet exports) is not part of the first column's name.
  if (!lines.empty() && lines[0].substr(0, 3) == "\xEF\xBB\xBF") lines[0].remove_prefix(3);
  int line_number = 0;
  for (const std::string_view line : lines) {
    ++line_number;
    const std::string content = trim(std::string(line));
    if (content.empty() || content[0] == '#') continue;
    const std::vector<std::string> cells = split_cells(content);
    if (table.header.empty()) {
      table.header = cells;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string where = path + ":" + std::to_string(line_number) + ": ";
        if (cells[c].empty()) throw CsvError(where + "empty column name in header");
        for (std::size_t d = 0; d < c; ++d)
          if (cells[d] == cells[c]) throw CsvError(where + "column " + quote_cell(cells[c]) + " appears twice in the header");
      }
      continue;
    }
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (cells.size() != table.header.size())
      throw CsvError(where + "row has " + std::to_string(cells.size()) + " cells, header has " +
                     std::to_string(table.header.size()));
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c)
      if (!parse_finite(cells[c], row[c]))
        throw CsvError(where + "column " + quote_cell(table.header[c]) + ": expected a finite number, got " + quote_cell(cells[c]));
    table.rows.push_back(std::move(row));
    table.row_line.push_back(line_number);
  }
  if (table.header.empty()) throw CsvError(path + ": empty file (expected a header row)");
  return table;
}

// Numbers in messages: enough digits to see a spacing differ, not the 17 of the file.
std::string message_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

// A relative 1e-6 of the spacing, plus what rounding the times to doubles costs near t (a few
// ulps of |t|, so a grid far from t = 0 still passes, but a non-uniform one does not just
// because its times are large).
double spacing_tolerance(double spacing, double t) {
  return 1e-6 * spacing + 8 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
}

namespace {

// The grid's spacing of the phase from row `first`: the median of its first three intervals,
// so that one odd sample among the first ones is reported at its own line, not at the next
// one's; the first interval with fewer.
double reference_spacing(const CsvTable& table, int c, std::size_t first, std::size_t end) {
  const auto interval = [&](std::size_t r) { return table.rows[r][c] - table.rows[r - 1][c]; };
  const std::size_t n = end - first;
  if (n < 4) return n < 2 ? 0.0 : interval(first + 1);
  double d[3] = {interval(first + 1), interval(first + 2), interval(first + 3)};
  std::sort(d, d + 3);
  return d[1];
}

}  // namespace

void check_uniform_times(const CsvTable& table, const std::string& column, double max_spacing, LastInterval last,
                         const std::string& phase_column) {
  const int c = table.column(column);
  const int phase = phase_column.empty() ? -1 : table.column(phase_column);
  const std::size_t n = table.rows.size();
  // A new phase at r: the time of r - 1 repeated with another value in the phase column.
  auto starts_phase = [&](std::size_t r) {
    return phase >= 0 && table.rows[r][c] == table.rows[r - 1][c] && table.rows[r][phase] != table.rows[r - 1][phase];
  };
  std::size_t first = 0, end = 0;  // the current phase's rows [first, end)
  auto phase_end = [&](std::size_t from) {
    std::size_t r = from + 1;
    while (r < n && !starts_phase(r)) ++r;
    return r;
  };
  end = n ? phase_end(0) : 0;
  double grid = reference_spacing(table, c, first, end);
  for (std::size_t r = 1; r < n; ++r) {
    if (r == end) {
      first = r;
      end = phase_end(r);
      grid = reference_spacing(table, c, first, end);
      // An instant has rows of the old payload before it and of the new after it.
      if (r == 1 || end - first < 2)
        throw CsvError(table.source + ":" + std::to_string(table.row_line[r]) + ": column '" + column +
                       "': a payload change at an instant needs rows before and after it (a time repeats once, not " +
                       "on the first or last row)");
      continue;
    }
    const double t = table.rows[r][c], spacing = t - table.rows[r - 1][c];
    const std::string where = table.source + ":" + std::to_string(table.row_line[r]) + ": column '" + column + "': ";
    if (!(spacing > 0.0))
      throw CsvError(where + "times must increase (t = " + message_number(t) + " s after " +
                     message_number(table.rows[r - 1][c]) + " s" +
                     (phase >= 0 ? "; a time repeats only where '" + phase_column + "' changes" : std::string()) + ")");
    if (spacing > max_spacing + spacing_tolerance(max_spacing, t))
      throw CsvError(where + "samples must be spaced by more than 0 and at most " + message_number(max_spacing) +
                     " s (this one by " + message_number(spacing) + " s)");
    const bool shorter_end = last == LastInterval::MayBeShorter && r + 1 == end && spacing < grid;
    if (!shorter_end && std::abs(spacing - grid) > spacing_tolerance(grid, t))
      throw CsvError(where + "samples must be uniformly spaced (this one by " + message_number(spacing) +
                     " s, the grid by " + message_number(grid) + " s" +
                     (first > 0 ? " since the payload change at t = " + message_number(table.rows[first][c]) + " s" : std::string()) +
                     ")");
  }
}

std::string format_double(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

CsvWriter::CsvWriter(std::string path, const std::vector<std::string>& header)
    : file_(std::move(path)), columns_(header.size()) {
  for (std::size_t i = 0; i < header.size(); ++i) line_ += (i ? "," : "") + header[i];
  line_ += '\n';
  file_.write(line_);
}

void CsvWriter::write_row(const std::vector<double>& values) {
  if (values.size() != columns_)
    throw CsvError(file_.path() + ": internal error: row has " + std::to_string(values.size()) + " values for " +
                   std::to_string(columns_) + " columns");
  line_.clear();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]))
      throw CsvError(file_.path() + ": refusing to write a non-finite value in row " + std::to_string(rows_written_ + 1));
    if (i) line_ += ',';
    line_ += format_double(values[i]);
  }
  line_ += '\n';
  file_.write(line_);
  ++rows_written_;
}

void CsvWriter::commit() { file_.commit(); }

}  // namespace amflat
