#include "sim/package_path.h"

#include <tinyxml.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace trackbench {

namespace {

void add_list(PackagePath& out, const char* list, const std::string& from) {
  if (!list) return;
  std::stringstream ss(list);
  for (std::string dir; std::getline(ss, dir, ':');)
    if (!dir.empty()) out.entries.push_back({fs::absolute(dir).lexically_normal().string(), from});
}

// The <name> of DIR/package.xml, empty when there is none or it cannot be read (a broken
// package.xml of some other package must not stop the search).
std::string package_xml_name(const fs::path& dir) {
  std::error_code ec;
  const fs::path file = dir / "package.xml";
  if (!fs::is_regular_file(file, ec)) return "";
  const auto size = fs::file_size(file, ec);
  if (ec || size > 1024 * 1024) return "";
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  TiXmlDocument doc;
  doc.Parse(text.str().c_str());
  const TiXmlElement* package = doc.Error() ? nullptr : doc.RootElement();
  if (!package || std::string(package->Value()) != "package") return "";
  const TiXmlElement* name = package->FirstChildElement("name");
  const char* value = name ? name->GetText() : nullptr;
  if (!value) return "";
  std::string s = value;
  s.erase(0, s.find_first_not_of(" \t\r\n"));
  s.erase(s.find_last_not_of(" \t\r\n") + 1);
  return s;
}

std::string find_below(const std::string& name, const fs::path& entry) {
  std::deque<std::pair<fs::path, int>> queue{{entry, 0}};
  int visited = 0;
  while (!queue.empty() && visited < kMaxPackageSearchFolders) {
    const auto [dir, depth] = queue.front();
    queue.pop_front();
    ++visited;
    if (depth > 0) {
      const std::string found = package_xml_name(dir);
      if (found == name) return dir.string();
      if (!found.empty()) continue;  // ROS does not look inside a package for others
    }
    if (depth == kMaxPackageSearchDepth) continue;
    std::vector<fs::path> children;
    std::error_code ec;
    for (fs::directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
         it.increment(ec)) {
      const std::string leaf = it->path().filename().string();
      std::error_code type_ec;
      if (!leaf.empty() && leaf[0] != '.' && it->is_directory(type_ec)) children.push_back(it->path());
    }
    std::sort(children.begin(), children.end());  // the same folder wins on every machine
    for (auto& c : children) queue.emplace_back(std::move(c), depth + 1);
  }
  return "";
}

std::string percent_decoded(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace

PackagePath package_path_from(const std::vector<std::string>& scenario_dirs, const char* trackbench_package_path,
                              const char* ros_package_path) {
  PackagePath out;
  for (const auto& d : scenario_dirs) out.entries.push_back({d, "robot.package_path"});
  add_list(out, trackbench_package_path, "TRACKBENCH_PACKAGE_PATH");
  add_list(out, ros_package_path, "ROS_PACKAGE_PATH");
  return out;
}

PackagePath package_path_from_environment(const std::vector<std::string>& scenario_dirs) {
  return package_path_from(scenario_dirs, std::getenv("TRACKBENCH_PACKAGE_PATH"), std::getenv("ROS_PACKAGE_PATH"));
}

std::string find_package(const std::string& name, const PackagePath& path) {
  for (const auto& e : path.entries) {
    std::error_code ec;
    const fs::path entry(e.dir);
    if (!fs::is_directory(entry, ec)) continue;
    if (fs::is_directory(entry / name, ec)) return (entry / name).string();
    if (package_xml_name(entry) == name) return entry.string();
    if (std::string found = find_below(name, entry); !found.empty()) return found;
  }
  return "";
}

std::string resolve_uri(const std::string& uri, const std::string& urdf_dir, const PackagePath& path) {
  if (uri.empty()) throw ConfigError("empty file name");
  const std::string package_scheme = "package://", file_scheme = "file://";
  if (uri.rfind(package_scheme, 0) == 0) {
    const std::string rest = uri.substr(package_scheme.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    if (name.empty() || slash == std::string::npos || slash + 1 == rest.size())
      throw ConfigError("expected package://NAME/path/in/package");
    if (name == "." || name == "..") throw ConfigError("'" + name + "' is not a package name");
    // The path stays inside the package: "pkg/../../x" or "pkg//etc/x" would name any file.
    const fs::path inside = fs::path(rest.substr(slash + 1)).lexically_normal();
    if (inside.is_absolute() || inside.empty() || *inside.begin() == "..")
      throw ConfigError("'" + rest.substr(slash + 1) + "' leads out of package '" + name +
                        "' (a package:// path names a file inside its package)");
    const std::string dir = find_package(name, path);
    if (dir.empty()) {
      if (path.entries.empty())
        throw ConfigError("no package '" + name +
                          "': the package path is empty (set robot.package_path, TRACKBENCH_PACKAGE_PATH or "
                          "ROS_PACKAGE_PATH)");
      std::string looked;
      for (const auto& e : path.entries) looked += (looked.empty() ? "" : ", ") + e.dir + " (" + e.from + ")";
      throw ConfigError("no package '" + name + "' in the package path: looked for a folder '" + name +
                        "' or a package.xml named '" + name + "' up to " + std::to_string(kMaxPackageSearchDepth) +
                        " levels below " + looked);
    }
    return (fs::path(dir) / inside).lexically_normal().string();
  }
  if (uri.rfind(file_scheme, 0) == 0) {
    const std::string rest = percent_decoded(uri.substr(file_scheme.size()));
    // "m.stl%00.obj" would pass as an OBJ by its name and then open m.stl: the system ends a
    // file name at the NUL.
    if (rest.find('\0') != std::string::npos)
      throw ConfigError("a file:// URI that decodes to a NUL byte (%00) names no file");
    if (rest.empty() || rest[0] != '/')
      throw ConfigError("a file:// URI names an absolute path: file:///path/to/file (no host)");
    return fs::path(rest).lexically_normal().string();
  }
  const auto scheme_end = uri.find("://");
  if (scheme_end != std::string::npos && uri.find('/') > scheme_end)
    throw ConfigError("the scheme '" + uri.substr(0, scheme_end) +
                      "://' is not supported (package://, file:// or a path relative to the URDF)");
  const fs::path p(uri);
  return (p.is_absolute() ? p : fs::path(urdf_dir) / p).lexically_normal().string();
}

}  // namespace trackbench
