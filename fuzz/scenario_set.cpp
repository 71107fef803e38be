// The scenario loader on `--set` text (sim/scenario.h): each line of the input is one argument of
// `--set` (what follows it on the command line), parsed by parse_override and applied to two
// shipped scenarios: scenarios/paper/circle_polar.yaml through load_scenario (as `trackbench run`
// does) and scenarios/line.yaml, a compare: list of four runs, through load_compare (as
// `trackbench compare` does, where `NAME.key=value` reaches one run).
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "sim/scenario.h"
#include "tests/support/test_paths.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trackbench;
  static const std::string circle = trackbench::testing::source_dir() + "/scenarios/paper/circle_polar.yaml";
  static const std::string line = trackbench::testing::source_dir() + "/scenarios/line.yaml";
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<Override> overrides;
  try {
    for (std::size_t start = 0; start <= text.size();) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      if (end > start) overrides.push_back(parse_override(text.substr(start, end - start)));
      start = end + 1;
    }
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
    return 0;
  }
  try {
    (void)load_scenario(circle, overrides);
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
  }
  try {
    (void)load_compare(line, overrides);
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
  }
  return 0;
}
