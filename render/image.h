// An 8-bit RGB image in memory, top row first, and its atomic PNG writer (libpng).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace trackbench::render {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3 bytes, top row first

  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                         static_cast<std::size_t>(x)) * 3;
  }
};

// PNG row filters (libpng's PNG_FILTER_*). On rendered frames (long runs of one colour) no
// filter is both the fastest and the smallest at zlib levels 1-6; kAdaptive tries all five
// per row and is 4-5x slower.
enum class PngFilter { kNone, kSub, kUp, kPaeth, kAdaptive };

struct PngOptions {
  int compression_level = 1;  // zlib 0-9, see RenderSettings::png_compression
  PngFilter filter = PngFilter::kNone;
};

// "none", "sub", "up", "paeth", "adaptive" (RenderSettings::png_filter); throws
// std::invalid_argument for anything else.
PngFilter png_filter_from(const std::string& name);

// Writes `image` to `path` atomically: to "<path>.tmp" first, then renamed, so a reader (or
// a crash) never sees a half-written PNG. Throws std::runtime_error naming the path.
void write_png(const std::filesystem::path& path, const Image& image, const PngOptions& options = {});

}  // namespace trackbench::render
