#include "sim/waypoint_file.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace trackbench {

namespace {

// Files this large are not a list of waypoints a person or a planner wrote.
constexpr std::streamoff kMaxFileBytes = 16 << 20;

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) {
    const size_t a = field.find_first_not_of(" \t\r"), b = field.find_last_not_of(" \t\r");
    fields.push_back(a == std::string::npos ? "" : field.substr(a, b - a + 1));
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

}  // namespace

NumberMatrix read_waypoint_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw ConfigError(path + ": cannot read the waypoint file");
  if (in.tellg() > kMaxFileBytes)
    throw ConfigError(path + ": the waypoint file is larger than " + std::to_string(kMaxFileBytes >> 20) + " MB");
  in.seekg(0);
  const auto fail = [&](int line, const std::string& what) -> void {
    throw ConfigError(path + ":" + std::to_string(line) + ": " + what);
  };

  std::vector<std::string> header;
  int x_col = -1, y_col = -1, r_col = -1;
  NumberMatrix rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find('\0') != std::string::npos) fail(line_no, "not a text file (a NUL byte)");
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<std::string> fields = split_fields(line);
    if (header.empty()) {
      header = fields;
      for (size_t i = 0; i < header.size(); ++i) {
        int* col = header[i] == "x_m" ? &x_col : header[i] == "y_m" ? &y_col : header[i] == "radius_m" ? &r_col : nullptr;
        if (!col) fail(line_no, "unknown column '" + header[i] + "' (known: x_m, y_m, radius_m)");
        if (*col >= 0) fail(line_no, "column '" + header[i] + "' appears twice");
        *col = static_cast<int>(i);
      }
      if (x_col < 0 || y_col < 0) fail(line_no, std::string("the header must name the columns x_m and y_m, missing ") + (x_col < 0 ? "x_m" : "y_m"));
      continue;
    }
    if (fields.size() != header.size())
      fail(line_no, "expected " + std::to_string(header.size()) + " fields as in the header, got " + std::to_string(fields.size()));
    std::vector<double> values(fields.size());
    for (size_t i = 0; i < fields.size(); ++i) {
      const char* text = fields[i].c_str();
      char* end = nullptr;
      const double v = std::strtod(text, &end);
      // strtod sets ERANGE also for a subnormal such as 4e-320, which is finite and a fine value
      // (and for 1e-400, which reads as 0); only an overflow gives a non-finite value.
      if (fields[i].empty() || end == text || *end != '\0' || !std::isfinite(v))
        fail(line_no, header[i] + ": expected a finite number, got '" + fields[i] + "'");
      // Positions and radii end within the world (docs/outputs.md, Limits).
      if (std::abs(v) > kMaxWorldCoordinate_m)
        fail(line_no, header[i] + ": expected a number in [-" + std::to_string(static_cast<int>(kMaxWorldCoordinate_m)) + ", " +
                          std::to_string(static_cast<int>(kMaxWorldCoordinate_m)) + "] (10 km of the origin), got '" +
                          fields[i] + "'");
      values[i] = v;
    }
    NumberList row{values[static_cast<size_t>(x_col)], values[static_cast<size_t>(y_col)]};
    if (r_col >= 0) {
      row.push_back(values[static_cast<size_t>(r_col)]);
      if (row[2] < 0.0) fail(line_no, "radius_m: a corner radius must be >= 0, got '" + fields[static_cast<size_t>(r_col)] + "'");
    }
    if (!rows.empty() && std::hypot(row[0] - rows.back()[0], row[1] - rows.back()[1]) <= 1e-9)
      fail(line_no, "x_m, y_m: waypoint " + std::to_string(rows.size()) + " repeats the one before it");
    rows.push_back(std::move(row));
  }
  if (header.empty()) throw ConfigError(path + ": the waypoint file is empty (expected a header x_m,y_m and waypoints)");
  if (rows.size() < 2)
    fail(line_no, "expected at least 2 waypoints, got " + std::to_string(rows.size()));
  return rows;
}

}  // namespace trackbench
