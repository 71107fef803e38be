// A CSV log with a header of column names (trajectory.csv, or any CSV a board writes): the
// columns identification asks for, by name, each value checked finite with its line number.
#pragma once

#include <string>
#include <vector>

namespace trackbench::ident {

struct CsvColumns {
  std::vector<std::string> names;           // as asked for
  std::vector<std::vector<double>> values;  // values[i] is column names[i], one entry per data row
  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
};

// Reads `path` and returns the named columns. Throws std::invalid_argument with one line:
//   "FILE: column 'x': not in the header (columns: t, x, ...)"
//   "FILE:LINE: x: not a finite number ('nan')"  (an empty cell counts as missing)
//   "FILE:LINE: expected 23 fields like the header, got 12"
//   "FILE: no header line" / "FILE: cannot be read"
//   "FILE: too long: more than MAX data rows"  (reading stops there; the caller says why)
CsvColumns read_csv_columns(const std::string& path, const std::vector<std::string>& names,
                            std::size_t max_rows = static_cast<std::size_t>(-1));

}  // namespace trackbench::ident
