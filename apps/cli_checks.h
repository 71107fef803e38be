// What the command-line programs share about their arguments: number checks that refuse NaN and
// infinity (CLI11's Range and PositiveNumber compare with < and >, which NaN passes, so
// `--stop-after nan` was accepted), and CLI11's errors reported on one line.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <iostream>
#include <string>

namespace trackbench::cli {

inline std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A finite number in [lo, hi] (`why`, if given, says what the bound protects).
inline CLI::Validator finite_in(double lo, double hi, const std::string& why = "") {
  const std::string range = "in [" + number_text(lo) + ", " + number_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, range, why](std::string& input) -> std::string {
        double v = 0.0;
        const char* end = input.data() + input.size();
        const auto [ptr, ec] = std::from_chars(input.data(), end, v);
        if (ec != std::errc() || ptr != end || !std::isfinite(v) || v < lo || v > hi)
          return "expected a finite number " + range + (why.empty() ? "" : " (" + why + ")") + ", got '" + input + "'";
        return "";
      },
      "NUMBER " + range);
}

// A finite number > 0 and at most `hi`.
inline CLI::Validator finite_positive(double hi) {
  const std::string range = "in (0, " + number_text(hi) + "]";
  return CLI::Validator(
      [hi, range](std::string& input) -> std::string {
        double v = 0.0;
        const char* end = input.data() + input.size();
        const auto [ptr, ec] = std::from_chars(input.data(), end, v);
        if (ec != std::errc() || ptr != end || !std::isfinite(v) || !(v > 0.0) || v > hi)
          return "expected a finite number " + range + ", got '" + input + "'";
        return "";
      },
      "NUMBER " + range);
}

// CLI11's own report takes two lines (the error, then "Run with --help for more information.")
// and exits with its own codes (105, 106, ...). Ours is one line, like every other error of
// bad input, and exits 2; --help and --version still print and exit 0.
inline int report_parse_error(const CLI::App& app, const CLI::ParseError& e, const std::string& program) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
  std::string what = e.what();
  for (auto& c : what)
    if (c == '\n') c = ' ';
  while (!what.empty() && what.back() == ' ') what.pop_back();
  std::string help = program;
  for (const CLI::App* sub : app.get_subcommands()) help += " " + sub->get_name();
  std::cerr << program << ": " << what << " (see " << help << " --help)\n";
  return 2;
}

}  // namespace trackbench::cli
