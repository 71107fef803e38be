// The scenario loader on YAML text (sim/scenario.h): the input is a scenario file. It is loaded
// the way `trackbench compare` loads a file (every run of a compare: list, or the one run), and
// the way `trackbench run` does (load_scenario; a file with a compare: list and no --entry is
// refused, so the first entry's name is tried too). Paths in it resolve beside the scratch file
// or in the source tree's data folder, so `urdf: models/diffbot.urdf` works as in a shipped file.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trackbench;
  const std::string& path = fuzz::scratch_file("scenario.yaml");
  fuzz::write_file(path, data, size);
  std::string first_entry;
  try {
    const ComparePlan plan = load_compare(path);
    if (plan.runs.size() > 1) first_entry = plan.runs.front().name;
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
  }
  try {
    (void)load_scenario(path, {}, first_entry);
  } catch (const ConfigError& e) {
    fuzz::check_message(e);
  }
  return 0;
}
