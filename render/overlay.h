// What is drawn on top of the scene in image pixels: the legend (a swatch and a name per
// path), the run's name and the simulated time, a scale bar in metres and axis ticks on the
// top view. Laid out here on the CPU (pure, testable without GL); the renderer fills the
// rectangles with GL and blends the text into the read-back image (render/text.h).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/text.h"

namespace trackbench::render {

struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [px] from the top-left corner, x1 and y1 exclusive
  bool intersects(const PixelRect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

struct OverlayRect {
  PixelRect rect;
  Eigen::Vector3f colour;
};

struct OverlayText {
  int x = 0, top = 0;  // [px] top-left corner of the line box
  int font_px = 0;     // which font size (OverlayFonts)
  std::string text;
  Eigen::Vector3f colour;
};

struct LegendEntry {
  std::string label;  // empty: a swatch alone (text off)
  Eigen::Vector3f colour;
};

// The visible ground of a top view: world x to the right, world y up, metres per pixel the
// same on both axes.
struct TopViewFrame {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // [m] world point at the image centre
  double metres_per_pixel = 0.01;
};

struct OverlayInput {
  int width = 640, height = 480;    // [px]
  std::vector<LegendEntry> legend;  // empty: no legend
  std::vector<std::string> title;   // lines at the top right (run name, time); may be empty
  std::optional<TopViewFrame> top;  // set: scale bar and axis ticks
  bool text = true;                 // false: swatches only, no labels, no ticks or scale bar
};

struct Overlay {
  std::vector<OverlayRect> rects;                             // drawn in order
  std::vector<OverlayText> texts;                             // drawn after the rects
  int label_px = 0, tick_px = 0;                              // the two font sizes used
  std::optional<PixelRect> legend_box, title_box, scale_box;  // where they went (tests, docs)
};

// Fonts by pixel size, created on first use.
using FontFor = std::function<Font&(int pixel_height)>;

// Text sizes follow the image height: 13 px labels and 11 px ticks at 480 px (legible in a
// 640x480 frame), scaled linearly above. `font` is only called when input.text is true.
Overlay layout_overlay(const OverlayInput& input, const FontFor& font);

// Fills the rectangles and blends the texts into `image` (CPU, after the GL read-back: the
// overlay is exact pixels, unaffected by the scene's anti-aliasing).
void paint_overlay(const Overlay& overlay, const FontFor& font, Image* image);

// 1, 2 or 5 times a power of ten, the largest not above `at_most` (> 0).
double nice_step_at_most(double at_most);

// The grid and tick spacing of a top view `visible_m` wide: a nice step giving about 4 to
// 10 lines across.
double tick_step(double visible_m);

// "1.5", "-2", "0.25": a tick value with as many decimals as `step` needs.
std::string format_tick(double value, double step);

}  // namespace trackbench::render
