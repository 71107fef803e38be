// Text for the pictures: glyphs rasterised by FreeType from a TrueType font and blended into
// an Image on the CPU, after the GL read-back. Labels are a few hundred pixels each, so this
// costs microseconds and keeps the GL side free of textures. No FreeType type leaks out of
// this header.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "render/image.h"

namespace trackbench::render {

// Where the font is looked up, in order (docs/rendering.md, "Text"):
//   1. the environment variable TRACKBENCH_FONT, a .ttf/.otf file; if it is set and the file
//      does not exist that is an error (no silent fallback to another font);
//   2. DejaVu Sans in the usual system places: /usr/share/fonts/truetype/dejavu (Debian's
//      fonts-dejavu-core), /usr/share/fonts/dejavu, /usr/share/fonts/TTF,
//      /usr/local/share/fonts.
// Throws std::runtime_error with a one-line message naming what was tried and the package.
std::filesystem::path find_font();

// The candidates of step 2, in order (for the error message and the docs).
std::vector<std::filesystem::path> system_font_candidates();

struct TextBox {
  int width = 0;    // [px] advance width of the whole string
  int ascent = 0;   // [px] above the baseline (the font's, not the string's)
  int descent = 0;  // [px] below the baseline, positive
  int height() const { return ascent + descent; }
};

// One face at one pixel size, with a glyph cache. Not thread-safe (the cache fills on use);
// each render thread owns its own.
class Font {
 public:
  // Throws std::runtime_error naming the file if FreeType cannot open it.
  Font(const std::filesystem::path& file, int pixel_height);
  ~Font();
  Font(Font&&) noexcept;
  Font& operator=(Font&&) noexcept;
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  int pixel_height() const;
  // Size of `utf8` set on one line (no wrapping; invalid UTF-8 bytes are drawn as '?').
  TextBox measure(const std::string& utf8);
  // Blends `utf8` into `image` in `colour` with the glyphs' coverage as alpha; (x, top) is
  // the top-left corner of the line box (the baseline is at top + ascent). Pixels outside
  // the image are clipped. Deterministic: integer pen positions, no sub-pixel placement.
  void draw(Image* image, int x, int top, const std::string& utf8, const Eigen::Vector3f& colour);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trackbench::render
