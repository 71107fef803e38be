// An 8-bit RGB image in memory, top row first, and its atomic PNG writer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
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

// PNG row filters (the spec's None, Sub, Up, Paeth, and per row the one whose bytes read as
// signed sum to the least, the spec's suggested heuristic). On rendered frames (long runs of
// one colour) no filter is both the fastest and about the smallest; kAdaptive tries all five
// filters on every row and costs 3-4 times the encoding time.
enum class PngFilter { kNone, kSub, kUp, kPaeth, kAdaptive };

struct PngOptions {
  int compression_level = 1;  // deflate 0 (stored) - 9, see RenderSettings::png_compression
  PngFilter filter = PngFilter::kNone;
};

// "none", "sub", "up", "paeth", "adaptive" (RenderSettings::png_filter); throws
// std::invalid_argument for anything else.
PngFilter png_filter_from(const std::string& name);

// Encodes PNG files (8-bit RGB, one IDAT chunk deflated by libdeflate) and writes each
// atomically: to "<path>.tmp" first, then renamed, so a reader (or a crash) never sees a
// half-written PNG. Keeps its compressor and buffers from one image to the next, so a frame's
// megabyte is not allocated and faulted in again every time. The same image and options give
// the same bytes. One thread at a time: each encoder thread owns one.
class PngWriter {
 public:
  // Throws std::invalid_argument for a compression level outside 0-9.
  explicit PngWriter(PngOptions options = {});
  ~PngWriter();
  PngWriter(PngWriter&&) noexcept;
  PngWriter& operator=(PngWriter&&) noexcept;
  PngWriter(const PngWriter&) = delete;
  PngWriter& operator=(const PngWriter&) = delete;

  // Throws std::runtime_error naming the path (and errno's reason) if it cannot be written;
  // the .tmp file is removed then.
  void write(const std::filesystem::path& path, const Image& image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One image: PngWriter(options).write(path, image).
void write_png(const std::filesystem::path& path, const Image& image, const PngOptions& options = {});

}  // namespace trackbench::render
