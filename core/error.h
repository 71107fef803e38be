// Errors that carry their context. A ConfigError is bad input from the user (a scenario, a URDF,
// a model file, a command-line override): the CLI prints its one-line message and exits with 2.
// An InstallError is a file of trackbench's own installation that is missing (the data folder, a
// script, the Python package; sim/install_paths.h): not the user's input, exit code 1.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace trackbench {

class ConfigError : public std::runtime_error {
 public:
  // The message is one line by construction: messages quote what the user wrote (a name, a
  // --set argument, a YAML value), and a control character in it (a newline, a carriage return,
  // a NUL, which would also cut what() short) is written as an escape: \n, \r, \t, \xHH.
  explicit ConfigError(const std::string& message) : std::runtime_error(one_line(message)) {}
  explicit ConfigError(const char* message) : ConfigError(std::string(message)) {}

  static std::string one_line(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '\n') out += "\\n";
      else if (c == '\r') out += "\\r";
      else if (c == '\t') out += "\\t";
      else if (u < 0x20 || u == 0x7f) {
        char hex[5];
        std::snprintf(hex, sizeof hex, "\\x%02x", u);
        out += hex;
      } else {
        out += c;
      }
    }
    return out;
  }
};

class InstallError : public std::runtime_error {
 public:
  explicit InstallError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace trackbench
