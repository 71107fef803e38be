// `reference.file` of a route (sim/scenario_sections.h).
#include <filesystem>
#include <string>
#include <system_error>

#include "sim/scenario_sections.h"
#include "sim/waypoint_file.h"

namespace fs = std::filesystem;

namespace trackbench {

// A route's waypoint file is read into its points (so scenario.resolved.yaml holds the
// waypoints themselves and repeats the run even if the file changes). Relative to the scenario
// file, or to where the command runs when given with --set.
void read_route_file(const Source& src, const YAML::Node& node, ParamSet& set) {
  if (!set.has("file")) return;
  const std::string given = set.string("file");
  const YAML::Node at = child_of(node, "file");
  if (child_of(node, "points").IsDefined())
    src.fail(at, "reference.file", "give the waypoints as points or file, not both");
  std::error_code ec;
  const std::string file =
      src.overrides.count("reference.file") != 0 && fs::path(given).is_relative() && fs::is_regular_file(given, ec)
          ? fs::weakly_canonical(fs::absolute(given)).string()
          : resolve_path(src, at, "reference.file", given);
  set.set("points", read_waypoint_csv(file));
  set.erase("file");
}

}  // namespace trackbench
