#include "identification/csv_log.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace trackbench::ident {

namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else if (c != '\r')
      out.back() += c;
  }
  for (auto& f : out) {
    const auto first = f.find_first_not_of(" \t");
    const auto last = f.find_last_not_of(" \t");
    f = first == std::string::npos ? "" : f.substr(first, last - first + 1);
  }
  return out;
}

}  // namespace

CsvColumns read_csv_columns(const std::string& path, const std::vector<std::string>& names, std::size_t max_rows) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::string line;
  std::size_t line_no = 0;
  // The header: the first line that is not empty and not a comment.
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    header = split_fields(line);
    break;
  }
  if (header.empty()) throw std::invalid_argument(path + ": no header line (expected column names, e.g. t,ul,wl)");
  std::vector<std::size_t> index;
  for (const auto& name : names) {
    std::size_t at = header.size();
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] != name) continue;
      // Two columns of one name: which one is the data is a guess, so it is not made.
      if (at != header.size())
        throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": column '" + name +
                                    "': given twice in the header (columns " + std::to_string(at + 1) + " and " +
                                    std::to_string(i + 1) + ")");
      at = i;
    }
    if (at == header.size()) {
      std::string known;
      for (const auto& h : header) known += (known.empty() ? "" : ", ") + h;
      throw std::invalid_argument(path + ": column '" + name + "': not in the header (columns: " + known + ")");
    }
    index.push_back(at);
  }
  CsvColumns out;
  out.names = names;
  out.values.resize(names.size());
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    if (out.rows() == max_rows)
      throw std::invalid_argument(path + ": too long: more than " + std::to_string(max_rows) + " data rows");
    const std::vector<std::string> fields = split_fields(line);
    if (fields.size() != header.size())
      throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(header.size()) +
                                  " fields like the header, got " + std::to_string(fields.size()));
    for (std::size_t c = 0; c < names.size(); ++c) {
      const std::string& text = fields[index[c]];
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
        throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": " + names[c] +
                                    ": not a finite number ('" + text + "')");
      out.values[c].push_back(v);
    }
  }
  return out;
}

}  // namespace trackbench::ident
