// `trackbench identify`: motor models from a log (identification/, docs/identification.md).
#pragma once

#include <string>
#include <vector>

namespace trackbench {

struct IdentifyRequest {
  std::string log;                   // trajectory.csv or any CSV with a header of names
  std::vector<std::string> columns;  // "INPUT:OUTPUT" per channel; empty: ul:wl and ur:wr
  int order = 2;
  bool order_given = false;        // false: the order (1 to 3) is chosen with the delay on the validation data
  std::string structure = "free";  // free or second_order (identification/identify.h)
  std::string delay = "auto";      // ticks, or auto
  double estimation_fraction = 0.5;
  double period_s = 0.0;  // 0: from the t column
  std::string time_column = "t";
  std::string out_dir;          // empty: <log's folder>/identification
  std::string reference_model;  // a motor model file to score on the same log (optional)
  bool plot = true;
  bool quiet = false;
};

// Validates everything (a ConfigError, exit 2, before anything is written), identifies one model
// per channel and one shared by all channels, writes identification.json, motor.yaml (the shared
// model), motor_<channel>.yaml, identification.csv, step_response.csv and the plots, and prints
// the table. Returns the exit code.
int run_identify(const IdentifyRequest& request);

}  // namespace trackbench
