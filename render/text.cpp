#include "render/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

namespace trackbench::render {

namespace {

std::string ft_error(FT_Error e) {
  const char* s = FT_Error_String(e);  // null unless FreeType was built with error strings
  return s ? std::string(s) : "FreeType error " + std::to_string(e);
}

// Next code point of a UTF-8 string; a malformed byte gives '?' and advances by one.
char32_t next_code_point(const std::string& s, std::size_t* i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(*i);
  int extra = 0;
  char32_t cp = 0;
  if (c < 0x80) {
    ++*i;
    return c;
  } else if ((c & 0xE0) == 0xC0) {
    extra = 1;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    extra = 2;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    extra = 3;
    cp = c & 0x07;
  } else {
    ++*i;
    return U'?';
  }
  if (*i + static_cast<std::size_t>(extra) >= s.size()) {  // truncated sequence
    ++*i;
    return U'?';
  }
  for (int k = 1; k <= extra; ++k) {
    const unsigned char b = byte(*i + static_cast<std::size_t>(k));
    if ((b & 0xC0) != 0x80) {
      ++*i;
      return U'?';
    }
    cp = (cp << 6) | (b & 0x3F);
  }
  *i += static_cast<std::size_t>(extra) + 1;
  return cp;
}

struct Glyph {
  int width = 0, rows = 0;             // [px] bitmap
  int left = 0, top = 0;               // [px] bitmap origin from the pen position (top: up from baseline)
  int advance = 0;                     // [px]
  std::vector<std::uint8_t> coverage;  // rows x width, 0-255
};

}  // namespace

std::vector<std::filesystem::path> system_font_candidates() {
  return {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/dejavu/DejaVuSans.ttf",
          "/usr/share/fonts/TTF/DejaVuSans.ttf", "/usr/local/share/fonts/DejaVuSans.ttf"};
}

std::filesystem::path find_font() {
  if (const char* env = std::getenv("TRACKBENCH_FONT"); env && *env) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(env, ec))
      throw std::runtime_error(std::string("TRACKBENCH_FONT=") + env + ": no such font file");
    return env;
  }
  std::string tried;
  for (const auto& p : system_font_candidates()) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  throw std::runtime_error(
      "no font for the picture labels: install fonts-dejavu-core or set TRACKBENCH_FONT to a "
      ".ttf file (looked for " +
      tried + ")");
}

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int pixel_height = 0;
  int ascent = 0, descent = 0;
  std::unordered_map<char32_t, Glyph> cache;

  ~Impl() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }

  const Glyph& glyph(char32_t cp) {
    if (auto it = cache.find(cp); it != cache.end()) return it->second;
    Glyph g;
    FT_UInt index = FT_Get_Char_Index(face, cp);
    if (index == 0) index = FT_Get_Char_Index(face, U'?');
    // Hinted, grey-scale: the same FreeType version gives the same bytes, so frames stay
    // byte-identical run to run.
    if (FT_Load_Glyph(face, index, FT_LOAD_RENDER | FT_LOAD_TARGET_NORMAL) == 0) {
      const FT_GlyphSlot slot = face->glyph;
      const FT_Bitmap& bm = slot->bitmap;
      g.width = static_cast<int>(bm.width);
      g.rows = static_cast<int>(bm.rows);
      g.left = slot->bitmap_left;
      g.top = slot->bitmap_top;
      g.advance = static_cast<int>((slot->advance.x + 32) >> 6);
      g.coverage.resize(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.rows));
      for (int y = 0; y < g.rows; ++y)
        for (int x = 0; x < g.width; ++x)
          g.coverage[static_cast<std::size_t>(y * g.width + x)] = bm.buffer[y * bm.pitch + x];
    }
    return cache.emplace(cp, std::move(g)).first->second;
  }
};

Font::Font(const std::filesystem::path& file, int pixel_height) : impl_(std::make_unique<Impl>()) {
  if (pixel_height < 4 || pixel_height > 512)
    throw std::invalid_argument("Font: pixel height " + std::to_string(pixel_height) + " outside [4, 512]");
  if (FT_Error e = FT_Init_FreeType(&impl_->library)) throw std::runtime_error("FreeType: " + ft_error(e));
  if (FT_Error e = FT_New_Face(impl_->library, file.c_str(), 0, &impl_->face))
    throw std::runtime_error("cannot load font " + file.string() + ": " + ft_error(e));
  if (FT_Error e = FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(pixel_height)))
    throw std::runtime_error("font " + file.string() + ": cannot set " + std::to_string(pixel_height) +
                             " px: " + ft_error(e));
  impl_->pixel_height = pixel_height;
  const FT_Size_Metrics& m = impl_->face->size->metrics;
  impl_->ascent = static_cast<int>((m.ascender + 63) >> 6);
  impl_->descent = static_cast<int>((-m.descender + 63) >> 6);
}

Font::~Font() = default;
Font::Font(Font&&) noexcept = default;
Font& Font::operator=(Font&&) noexcept = default;

int Font::pixel_height() const { return impl_->pixel_height; }

TextBox Font::measure(const std::string& utf8) {
  TextBox box;
  box.ascent = impl_->ascent;
  box.descent = impl_->descent;
  for (std::size_t i = 0; i < utf8.size();) box.width += impl_->glyph(next_code_point(utf8, &i)).advance;
  return box;
}

void Font::draw(Image* image, int x, int top, const std::string& utf8, const Eigen::Vector3f& colour) {
  const int baseline = top + impl_->ascent;
  const int c[3] = {static_cast<int>(std::lround(colour.x() * 255.0f)),
                    static_cast<int>(std::lround(colour.y() * 255.0f)),
                    static_cast<int>(std::lround(colour.z() * 255.0f))};
  int pen = x;
  for (std::size_t i = 0; i < utf8.size();) {
    const Glyph& g = impl_->glyph(next_code_point(utf8, &i));
    const int x0 = pen + g.left, y0 = baseline - g.top;
    for (int gy = 0; gy < g.rows; ++gy) {
      const int y = y0 + gy;
      if (y < 0 || y >= image->height) continue;
      for (int gx = 0; gx < g.width; ++gx) {
        const int px = x0 + gx;
        if (px < 0 || px >= image->width) continue;
        const int a = g.coverage[static_cast<std::size_t>(gy * g.width + gx)];
        if (a == 0) continue;
        std::uint8_t* p =
            image->rgb.data() +
            (static_cast<std::size_t>(y) * static_cast<std::size_t>(image->width) + static_cast<std::size_t>(px)) * 3;
        // Straight alpha blend of 8-bit values in integers, rounded: exact on every platform.
        for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>((c[k] * a + p[k] * (255 - a) + 127) / 255);
      }
    }
    pen += g.advance;
  }
}

}  // namespace trackbench::render
