#include "render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trackbench::render {

namespace {

const Eigen::Vector3f kText{0.10f, 0.10f, 0.12f};
const Eigen::Vector3f kCard{1.0f, 1.0f, 1.0f};
const Eigen::Vector3f kCardBorder{0.55f, 0.55f, 0.55f};
const Eigen::Vector3f kTickCard{0.96f, 0.96f, 0.94f};  // the ground's colour: a label box that hides the grid

int scaled(double px, double u) { return std::max(1, static_cast<int>(std::lround(px * u))); }

// A card (1 px grey border, white inside) around `r`.
void add_card(Overlay& o, const PixelRect& r, int border) {
  o.rects.push_back({{r.x0 - border, r.y0 - border, r.x1 + border, r.y1 + border}, kCardBorder});
  o.rects.push_back({r, kCard});
}

bool inside(const PixelRect& r, int w, int h) { return r.x0 >= 0 && r.y0 >= 0 && r.x1 <= w && r.y1 <= h; }

}  // namespace

void paint_overlay(const Overlay& overlay, const FontFor& font, Image* image) {
  for (const auto& r : overlay.rects) {
    const std::uint8_t c[3] = {static_cast<std::uint8_t>(std::lround(r.colour.x() * 255.0f)),
                               static_cast<std::uint8_t>(std::lround(r.colour.y() * 255.0f)),
                               static_cast<std::uint8_t>(std::lround(r.colour.z() * 255.0f))};
    const int x0 = std::max(r.rect.x0, 0), x1 = std::min(r.rect.x1, image->width);
    const int y0 = std::max(r.rect.y0, 0), y1 = std::min(r.rect.y1, image->height);
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* p = image->rgb.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(image->width) +
                                             static_cast<std::size_t>(std::max(x0, 0))) *
                                                3;
      for (int x = x0; x < x1; ++x, p += 3) std::copy(c, c + 3, p);
    }
  }
  for (const auto& t : overlay.texts) font(t.font_px).draw(image, t.x, t.top, t.text, t.colour);
}

double nice_step_at_most(double at_most) {
  if (!(at_most > 0.0) || !std::isfinite(at_most)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(at_most)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= at_most * (1.0 + 1e-9)) return m * p;
  return p;
}

double tick_step(double visible_m) { return nice_step_at_most(visible_m / 4.0); }

std::string format_tick(double value, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  double v = std::round(value / step) * step;
  if (std::abs(v) < step * 1e-6) v = 0.0;  // no "-0"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

Overlay layout_overlay(const OverlayInput& in, const FontFor& font) {
  Overlay o;
  const double u = std::max(1.0, in.height / 480.0);
  o.label_px = scaled(13.0, u);
  o.tick_px = scaled(11.0, u);
  const int pad = scaled(6.0, u), margin = scaled(8.0, u), border = scaled(1.0, u);
  std::vector<PixelRect> taken;  // boxes a tick label must not overlap

  // Legend, top left: a swatch and a name per path.
  if (!in.legend.empty()) {
    const int swatch_w = scaled(24.0, u), swatch_h = scaled(4.0, u);
    int label_w = 0, row_h = scaled(13.0, u);
    if (in.text) {
      Font& f = font(o.label_px);
      for (const auto& e : in.legend) label_w = std::max(label_w, f.measure(e.label).width);
      row_h = f.measure("Ag").height() + scaled(2.0, u);
    }
    const int card_w = pad + swatch_w + (label_w > 0 ? pad + label_w : 0) + pad;
    const int card_h = 2 * pad + static_cast<int>(in.legend.size()) * row_h - (in.text ? scaled(2.0, u) : 0);
    const PixelRect card{margin, margin, margin + card_w, margin + card_h};
    add_card(o, card, border);
    for (std::size_t i = 0; i < in.legend.size(); ++i) {
      const int top = card.y0 + pad + static_cast<int>(i) * row_h;
      const int mid = top + (row_h - (in.text ? scaled(2.0, u) : 0)) / 2;
      o.rects.push_back({{card.x0 + pad, mid - swatch_h / 2, card.x0 + pad + swatch_w, mid - swatch_h / 2 + swatch_h},
                         in.legend[i].colour});
      if (in.text && !in.legend[i].label.empty())
        o.texts.push_back({card.x0 + pad + swatch_w + pad, top, o.label_px, in.legend[i].label, kText});
    }
    o.legend_box = PixelRect{card.x0 - border, card.y0 - border, card.x1 + border, card.y1 + border};
    taken.push_back(*o.legend_box);
  }
  if (!in.text) return o;
  Font& label_font = font(o.label_px);

  // Run name and time, top right, right-aligned.
  if (!in.title.empty()) {
    int w = 0;
    const int line_h = label_font.measure("Ag").height();
    for (const auto& line : in.title) w = std::max(w, label_font.measure(line).width);
    const PixelRect card{in.width - margin - w - 2 * pad, margin, in.width - margin,
                         margin + 2 * pad + static_cast<int>(in.title.size()) * line_h};
    add_card(o, card, border);
    for (std::size_t i = 0; i < in.title.size(); ++i) {
      const int lw = label_font.measure(in.title[i]).width;
      o.texts.push_back(
          {card.x1 - pad - lw, card.y0 + pad + static_cast<int>(i) * line_h, o.label_px, in.title[i], kText});
    }
    o.title_box = PixelRect{card.x0 - border, card.y0 - border, card.x1 + border, card.y1 + border};
    taken.push_back(*o.title_box);
  }
  if (!in.top) return o;

  const TopViewFrame& view = *in.top;
  const double mpp = view.metres_per_pixel;
  const double visible_w = in.width * mpp, visible_h = in.height * mpp;
  const double x_left = view.centre.x() - visible_w / 2.0, y_top = view.centre.y() + visible_h / 2.0;
  Font& tick_font = font(o.tick_px);
  const int tick_len = scaled(6.0, u), tick_text_h = tick_font.measure("0").height();
  const int bottom_strip = tick_len + scaled(2.0, u) + tick_text_h;

  // Scale bar, bottom right above the x tick labels: a nice length of at most a fifth of the
  // width, with its length written above it.
  {
    const double length_m = nice_step_at_most(visible_w / 5.0);
    const int bar_px = std::max(1, static_cast<int>(std::lround(length_m / mpp)));
    const std::string label = format_tick(length_m, length_m) + " m";
    const TextBox box = label_font.measure(label);
    const int bar_h = scaled(3.0, u), end_h = scaled(8.0, u);
    const int inner_w = std::max(bar_px, box.width);
    const PixelRect card{in.width - margin - inner_w - 2 * pad,
                         in.height - bottom_strip - margin - 2 * pad - box.height() - scaled(2.0, u) - end_h,
                         in.width - margin, in.height - bottom_strip - margin};
    add_card(o, card, border);
    const int bar_x0 = card.x0 + pad + (inner_w - bar_px) / 2, bar_bottom = card.y1 - pad;
    o.rects.push_back(
        {{bar_x0, bar_bottom - end_h / 2 - bar_h / 2, bar_x0 + bar_px, bar_bottom - end_h / 2 - bar_h / 2 + bar_h},
         kText});
    o.rects.push_back({{bar_x0, bar_bottom - end_h, bar_x0 + bar_h, bar_bottom}, kText});
    o.rects.push_back({{bar_x0 + bar_px - bar_h, bar_bottom - end_h, bar_x0 + bar_px, bar_bottom}, kText});
    o.texts.push_back({card.x0 + pad + (inner_w - box.width) / 2, card.y0 + pad, o.label_px, label, kText});
    o.scale_box = PixelRect{card.x0 - border, card.y0 - border, card.x1 + border, card.y1 + border};
    taken.push_back(*o.scale_box);
  }

  // Axis ticks at the grid lines: x along the bottom edge, y along the left edge. A label
  // that would overlap the legend, the title, the scale bar or another label is left out
  // (its tick mark stays). The count is bounded by the step (about 4-10 across).
  const double step = tick_step(visible_w);
  const int tick_w = scaled(1.0, u);
  const auto place = [&](const std::string& text, int x, int top) {
    const TextBox b = tick_font.measure(text);
    const PixelRect r{x - 1, top, x + b.width + 1, top + b.height()};
    if (!inside(r, in.width, in.height)) return false;
    for (const auto& t : taken)
      if (r.intersects(t)) return false;
    o.rects.push_back({r, kTickCard});
    o.texts.push_back({x, top, o.tick_px, text, kText});
    taken.push_back(r);
    return true;
  };
  // Loops count integers, so huge coordinates (where k + 1 == k in doubles) still stop.
  // The last tick is the one left of the right edge (pixel width - 1), which gets the unit.
  const double first_x = std::ceil(x_left / step), last_x = std::floor((x_left + visible_w - mpp) / step);
  for (int i = 0; i < 64 && first_x + i <= last_x; ++i) {
    const double k = first_x + i;
    const int px = static_cast<int>(std::lround((k * step - x_left) / mpp));
    if (px < 0 || px >= in.width) continue;
    o.rects.push_back({{px, in.height - tick_len, px + tick_w, in.height}, kText});
    const std::string text = format_tick(k * step, step) + (k + 1.0 > last_x ? " m" : "");
    const int w = tick_font.measure(text).width;
    place(text, px - w / 2, in.height - tick_len - scaled(2.0, u) - tick_text_h);
  }
  const double first_y = std::floor(y_top / step), last_y = std::ceil((y_top - visible_h) / step);
  bool y_unit = false;  // the top-most y label that finds room gets the unit
  for (int i = 0; i < 64 && first_y - i >= last_y; ++i) {
    const double k = first_y - i;
    const int py = static_cast<int>(std::lround((y_top - k * step) / mpp));
    if (py < 0 || py >= in.height) continue;
    o.rects.push_back({{0, py, tick_len, py + tick_w}, kText});
    const std::string value = format_tick(k * step, step);
    const int x = tick_len + scaled(2.0, u), top = py - tick_text_h / 2;
    if (!y_unit)
      y_unit = place(value + " m", x, top);
    else
      place(value, x, top);
  }
  return o;
}

}  // namespace trackbench::render
