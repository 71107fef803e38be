// Errors that carry their context. A ConfigError is bad input from the user (a scenario, a URDF,
// a model file, a command-line override): the CLI prints its one-line message and exits with 2.
#pragma once

#include <stdexcept>
#include <string>

namespace trackbench {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace trackbench
