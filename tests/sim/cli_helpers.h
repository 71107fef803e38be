// Runs the trackbench executable the way a user would and captures what it says.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/support/test_paths.h"

namespace trackbench::testing {

// The message of the ConfigError `f` throws, or "(no error)".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line and captures its stdout and stderr together.
inline CliResult run_shell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#ifdef TRACKBENCH_EXE
// env: "NAME=value ..." put before the command (the shell sets them for it alone).
inline CliResult run_cli(const std::string& args, const std::string& env = "") {
  return run_shell((env.empty() ? "" : env + " ") + built(TRACKBENCH_EXE) + " " + args);
}
#endif

// A number of metrics.json ("name": value); NaN for null or a name that is not there.
inline double json_number(const std::string& json, const std::string& name) {
  const std::size_t at = json.find("\"" + name + "\": ");
  if (at == std::string::npos) return std::nan("");
  try {
    return std::stod(json.substr(at + name.size() + 4));
  } catch (const std::exception&) {  // null
    return std::nan("");
  }
}

// A fresh folder, removed first if it exists: under the build folder, so that two builds testing
// at once on one machine do not share (and clobber) each other's folders.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(binary_dir()) / "test-output" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One CSV line split into fields, RFC 4180 quotes undone (list values and sentences hold commas).
inline std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// A CSV text with a header line (trajectory.csv, trials.csv) as its columns by name; an empty
// cell (a NaN the writer left blank) reads as NaN.
using CsvColumns = std::map<std::string, std::vector<double>>;
inline CsvColumns csv_columns(const std::string& text) {
  CsvColumns columns;
  std::istringstream in(text);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::istringstream header(line); std::getline(header, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (const auto& name : names) {
      std::getline(row, cell, ',');
      columns[name].push_back(cell.empty() ? std::nan("") : std::stod(cell));
    }
  }
  return columns;
}

// The first tick at or after t_s (the last tick when none is).
inline std::size_t tick_at(const CsvColumns& c, double t_s) {
  const auto& t = c.at("t");
  std::size_t k = 0;
  while (k + 1 < t.size() && t[k] < t_s) ++k;
  return k;
}

// From trajectory.csv's columns, over the ticks from tick_at(from_s) on: the wheels' angles (the
// trapezoid rule over the measured speeds wl, wr) and the heading turned (unwrapped) [rad].
struct Turned {
  double left = 0.0, right = 0.0, heading = 0.0;
};
inline Turned turned_since(const CsvColumns& c, double from_s) {
  Turned out;
  const auto& t = c.at("t");
  for (std::size_t k = tick_at(c, from_s) + 1; k < t.size(); ++k) {
    const double dt = t[k] - t[k - 1];
    out.left += 0.5 * (c.at("wl")[k] + c.at("wl")[k - 1]) * dt;
    out.right += 0.5 * (c.at("wr")[k] + c.at("wr")[k - 1]) * dt;
    out.heading += std::remainder(c.at("theta")[k] - c.at("theta")[k - 1], 2.0 * M_PI);
  }
  return out;
}

}  // namespace trackbench::testing
