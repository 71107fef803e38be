#include "sim/output_path.h"

#include <climits>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace trackbench {

std::string output_folder_problem(const std::string& dir) {
  std::error_code ec;
  const fs::path whole = fs::absolute(dir, ec);
  if (ec) return "";  // no working folder: the folder's creation says what is wrong
  for (const auto& part : whole) {
    const std::string name = part.string();
    if (name.size() > NAME_MAX)
      return "the name '" + name.substr(0, 24) + "...' is " + std::to_string(name.size()) +
             " bytes; a folder name holds at most " + std::to_string(NAME_MAX);
  }
  // The longest name a run writes in its folder (sim/run.cpp's temporaries).
  const std::size_t longest = whole.string().size() + 1 + std::strlen(".scenario.resolved.yaml.tmp");
  if (longest >= PATH_MAX)
    return "the paths of its files would be " + std::to_string(longest) + " bytes, beyond PATH_MAX (" +
           std::to_string(PATH_MAX) + ")";
  return "";
}

}  // namespace trackbench
