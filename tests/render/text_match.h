// Finding a label in a picture: the label is rendered alone with the same font onto the
// colour it sits on, cropped to its ink, and searched for pixel by pixel. Text is blended on
// the CPU with integer arithmetic, so where the label is, the match is exact.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>

#include "render/image.h"
#include "render/overlay.h"
#include "render/text.h"

namespace trackbench::render::testing {

inline const Eigen::Vector3f kTextColour{0.10f, 0.10f, 0.12f};  // the overlay's text colour

// `text` alone on `background`, cropped to the pixels the glyphs changed.
inline Image render_label(Font& font, const std::string& text, const Eigen::Vector3f& background) {
  const TextBox box = font.measure(text);
  Image canvas;
  canvas.width = box.width + 8;
  canvas.height = box.height() + 8;
  canvas.rgb.resize(static_cast<std::size_t>(canvas.width * canvas.height * 3));
  const std::uint8_t bg[3] = {static_cast<std::uint8_t>(std::lround(background.x() * 255.0f)),
                              static_cast<std::uint8_t>(std::lround(background.y() * 255.0f)),
                              static_cast<std::uint8_t>(std::lround(background.z() * 255.0f))};
  for (std::size_t i = 0; i < canvas.rgb.size(); ++i) canvas.rgb[i] = bg[i % 3];
  font.draw(&canvas, 4, 4, text, kTextColour);
  int x0 = canvas.width, y0 = canvas.height, x1 = -1, y1 = -1;
  for (int y = 0; y < canvas.height; ++y)
    for (int x = 0; x < canvas.width; ++x) {
      const auto* p = canvas.pixel(x, y);
      if (p[0] != bg[0] || p[1] != bg[1] || p[2] != bg[2]) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
    }
  Image crop;
  if (x1 < 0) return crop;
  crop.width = x1 - x0 + 1;
  crop.height = y1 - y0 + 1;
  for (int y = y0; y <= y1; ++y)
    crop.rgb.insert(crop.rgb.end(), canvas.pixel(x0, y), canvas.pixel(x0, y) + crop.width * 3);
  return crop;
}

struct Match {
  int x = 0, y = 0;  // top-left corner of the label's ink in the picture
};

// Every position where `label` appears exactly within [x0, x1) x [y0, y1) of `image`; the
// first one, or nothing.
inline std::optional<Match> find_label(const Image& image, const Image& label, int x0, int y0, int x1, int y1) {
  if (label.width == 0) return std::nullopt;
  x1 = std::min(x1, image.width - label.width + 1);
  y1 = std::min(y1, image.height - label.height + 1);
  for (int y = std::max(y0, 0); y < y1; ++y)
    for (int x = std::max(x0, 0); x < x1; ++x) {
      bool same = true;
      for (int ly = 0; ly < label.height && same; ++ly)
        same = std::equal(label.pixel(0, ly), label.pixel(0, ly) + label.width * 3, image.pixel(x, y + ly));
      if (same) return Match{x, y};
    }
  return std::nullopt;
}

}  // namespace trackbench::render::testing
