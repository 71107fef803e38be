#include "core/input_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "core/error.h"

namespace trackbench {

std::string bytes_text(std::uintmax_t bytes) {
  constexpr std::uintmax_t kKiB = 1024, kMiB = 1024 * 1024;
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kKiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " kiB";
  return std::to_string(bytes) + " bytes";
}

std::string read_input_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError(path + ": no such file");
  const auto too_large = [&](const std::string& size) {
    return ConfigError(path + ": " + size + " is larger than " + what + " may be (at most " + bytes_text(max_bytes) +
                       "; docs/outputs.md, Limits)");
  };
  // The size on disk refuses a large file before reading a byte; files under /proc say 0 and
  // are bounded while reading.
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes) throw too_large(std::to_string(size) + " bytes");
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw ConfigError(path + ": cannot be read (" + std::strerror(errno) + ")");
  std::string text;
  char buffer[64 * 1024];
  for (;;) {
    errno = 0;
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, file.get());
    if (n == 0) {
      if (std::ferror(file.get()))
        throw ConfigError(path + ": cannot be read (" + std::strerror(errno ? errno : EIO) + ")");
      return text;
    }
    text.append(buffer, n);
    if (text.size() > max_bytes) throw too_large("more than " + bytes_text(max_bytes));
  }
}

}  // namespace trackbench
