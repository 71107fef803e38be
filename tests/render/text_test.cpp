// Text in the pictures: the font lookup, the overlay layout and, in rendered frames, each
// label found pixel for pixel where it belongs (rendered alone with the same font and
// matched), the scale bar's length and the robot's colour.
#include "render/text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>

#include "render/overlay.h"
#include "render/renderer.h"
#include "tests/render/test_scene.h"
#include "tests/render/text_match.h"
#include "tests/support/test_paths.h"

namespace trackbench::render {
namespace {

using testing::find_label;
using testing::render_label;

const Eigen::Vector3f kWhite{1.0f, 1.0f, 1.0f};

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

Renderer& text_renderer() {
  static Renderer r(testing::demo_robot(), 0, 1, find_font());
  return r;
}

Font& font(int px) {
  static std::map<int, Font> fonts;
  if (auto it = fonts.find(px); it != fonts.end()) return it->second;
  return fonts.emplace(px, Font(find_font(), px)).first->second;
}

// The paper's circle (1 m radius) half driven, the robot at the half-way point: a 4 m x 3 m
// top view centred on (0, 1), 160 px per metre in 640 x 480.
SceneFrame circle_frame(double t_s) {
  SceneFrame f;
  f.t_s = t_s;
  for (int i = 0; i <= 100; ++i) {
    const double a = 2.0 * M_PI * i / 100 - M_PI / 2;
    f.reference_path.emplace_back(std::cos(a), 1.0 + std::sin(a));
    if (i <= 50) f.driven_path.emplace_back(0.97 * std::cos(a), 1.0 + 0.97 * std::sin(a));
  }
  f.link_poses = testing::link_poses(-0.97, 1.0, -M_PI / 2);
  return f;
}

Image render_circle(const std::string& run_name, double t_s = 12.3) {
  DrawOptions opts;
  opts.run_name = run_name;
  return text_renderer().render(circle_frame(t_s), Camera::top({0.0, 1.0}, 2.0, 1.5), 640, 480, opts);
}

TEST(FindFont, NamesTheVariableWhenTrackbenchFontPointsNowhere) {
  ScopedEnv env("TRACKBENCH_FONT", "/nonexistent/font.ttf");
  try {
    (void)find_font();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "TRACKBENCH_FONT=/nonexistent/font.ttf: no such font file");
  }
}

TEST(FindFont, FindsDejaVuSansFromFontsDejavuCore) {
  unsetenv("TRACKBENCH_FONT");
  EXPECT_EQ(find_font().filename(), "DejaVuSans.ttf");
}

TEST(Font, RejectsAFileThatIsNoFont) {
  EXPECT_THROW(Font(trackbench::testing::source_dir() + "/README.md", 13), std::runtime_error);
}

TEST(Overlay, NiceStepsAndTickLabels) {
  EXPECT_DOUBLE_EQ(nice_step_at_most(0.8), 0.5);
  EXPECT_DOUBLE_EQ(nice_step_at_most(2.0), 2.0);
  EXPECT_DOUBLE_EQ(nice_step_at_most(49.0), 20.0);
  EXPECT_DOUBLE_EQ(tick_step(4.0), 1.0);   // 4 lines across
  EXPECT_DOUBLE_EQ(tick_step(30.0), 5.0);  // 6 lines
  EXPECT_EQ(format_tick(-1.0, 1.0), "-1");
  EXPECT_EQ(format_tick(0.5, 0.5), "0.5");
  EXPECT_EQ(format_tick(-1e-17, 0.2), "0.0");
}

TEST(Overlay, TicksStayBoundedForHugeCoordinates) {
  // A view 4 m wide at x = 1e15 m: the step follows the view, so about four ticks per axis,
  // not 1e15 loop iterations.
  OverlayInput in;
  in.top = TopViewFrame{{1e15, -3e14}, 4.0 / 640};
  const Overlay o = layout_overlay(in, font);
  EXPECT_LT(o.rects.size(), 60u);
  EXPECT_LT(o.texts.size(), 20u);
}

TEST(RendererText, LegendNamesTheReferenceAndTheRunTopLeft) {
  const Image img = render_circle("polar");
  for (const char* label : {"reference", "polar", "robot"}) {
    const auto m = find_label(img, render_label(font(13), label, kWhite), 0, 0, 200, 120);
    EXPECT_TRUE(m.has_value()) << "no '" << label << "' in the legend";
  }
  // The legend's rows go reference, run, robot from the top.
  const auto ref = find_label(img, render_label(font(13), "reference", kWhite), 0, 0, 200, 120);
  const auto run = find_label(img, render_label(font(13), "polar", kWhite), 0, 0, 200, 120);
  ASSERT_TRUE(ref && run);
  EXPECT_LT(ref->y, run->y);
}

TEST(RendererText, FrameShowsTheRunNameAndSimulatedTimeTopRight) {
  const Image img = render_circle("kanayama", 12.3);
  const auto name = find_label(img, render_label(font(13), "kanayama", kWhite), 400, 0, 640, 80);
  const auto time = find_label(img, render_label(font(13), "t = 12.30 s", kWhite), 400, 0, 640, 80);
  ASSERT_TRUE(name.has_value());
  ASSERT_TRUE(time.has_value());
  EXPECT_GT(time->y, name->y);
  // A later frame says so: the old time is gone.
  const Image later = render_circle("kanayama", 12.4);
  EXPECT_FALSE(find_label(later, render_label(font(13), "t = 12.30 s", kWhite), 400, 0, 640, 80));
  EXPECT_TRUE(find_label(later, render_label(font(13), "t = 12.40 s", kWhite), 400, 0, 640, 80));
}

TEST(RendererText, ScaleBarIsHalfAMetreEightyPixelsLongBottomRight) {
  // 4 m across 640 px: a bar of at most 4 / 5 = 0.8 m rounds down to 0.5 m = 80 px.
  const Image img = render_circle("polar");
  const auto label = find_label(img, render_label(font(13), "0.5 m", kWhite), 480, 340, 640, 480);
  ASSERT_TRUE(label.has_value());
  // Below the label: a dark horizontal run of 80 px (the bar, text colour (26, 26, 31)).
  int longest = 0;
  for (int y = label->y; y < label->y + 40 && y < img.height; ++y) {
    int run = 0;
    for (int x = 440; x < img.width; ++x) {
      const auto* p = img.pixel(x, y);
      run = (p[0] < 40 && p[1] < 40 && p[2] < 45) ? run + 1 : 0;
      longest = std::max(longest, run);
    }
  }
  EXPECT_EQ(longest, 80);
}

TEST(RendererText, AxisTicksLabelTheGridLinesAlongTheBottomAndLeftEdges) {
  // World x = 0 is image column 320, x = -1 column 160; world y = 0 is row 240 + 160 = 400
  // (the view is centred on y = 1). The labels sit on a ground-coloured box.
  const Image img = render_circle("polar");
  const Eigen::Vector3f ground = palette::kGround;
  const auto zero = find_label(img, render_label(font(11), "0", ground), 300, 440, 340, 480);
  ASSERT_TRUE(zero.has_value());
  EXPECT_NEAR(zero->x + render_label(font(11), "0", ground).width / 2.0, 320.0, 2.0);
  EXPECT_TRUE(find_label(img, render_label(font(11), "-1", ground), 120, 440, 200, 480));
  EXPECT_TRUE(find_label(img, render_label(font(11), "1 m", ground), 440, 440, 520, 480));
  const auto y0 = find_label(img, render_label(font(11), "0", ground), 0, 380, 40, 420);
  ASSERT_TRUE(y0.has_value());
  EXPECT_NEAR(y0->y + render_label(font(11), "0", ground).height / 2.0, 400.0, 3.0);
}

TEST(RendererText, RobotColourDiffersFromEveryPathEvenWhenItsUrdfSaysBlue) {
  // The project's URDF paints the deck (0.15, 0.35, 0.75), 0.09 from the reference's blue.
  RobotVisual blue = testing::demo_robot();
  blue.shapes[0].rgba = {0.15f, 0.35f, 0.75f, 1.0f};
  Renderer r(blue, 0, 1, find_font());
  for (const auto& path : {palette::kReference, palette::kDriven})
    EXPECT_GT((r.robot_colour() - path).norm(), palette::kRobotMinDistance);
  // In the picture: the chassis centre against the path pixels of the same image.
  SceneFrame f;
  f.link_poses = testing::link_poses(0.0, 0.0, 0.0);
  f.reference_path = {{-1.5, 1.0}, {1.5, 1.0}};
  f.driven_path = {{-1.5, -1.0}, {1.5, -1.0}};
  DrawOptions opts;
  opts.text = false;
  const Image img = r.render(f, Camera::top({0.0, 0.0}, 2.0, 1.5), 640, 480, opts);
  // World (X, Y) -> pixel (320 + 160 X, 240 - 160 Y); chassis centre at X = -0.08.
  const auto* body = img.pixel(307, 240);
  const auto* ref = img.pixel(320, 80);
  const auto* drv = img.pixel(320, 400);
  const auto dist = [](const std::uint8_t* a, const std::uint8_t* b) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  };
  EXPECT_GT(dist(body, ref), 60.0);
  EXPECT_GT(dist(body, drv), 60.0);
}

TEST(RendererText, WithoutTextNoFontIsNeededAndWithTextAMissingOneIsAnError) {
  ScopedEnv env("TRACKBENCH_FONT", "/nonexistent/font.ttf");
  Renderer r(testing::demo_robot(), 0, 1);  // no font given: looked up on the first label
  DrawOptions off;
  off.text = false;
  EXPECT_NO_THROW(r.render(circle_frame(1.0), Camera::top({0.0, 1.0}, 2.0, 1.5), 160, 120, off));
  EXPECT_THROW(r.render(circle_frame(1.0), Camera::top({0.0, 1.0}, 2.0, 1.5), 160, 120, DrawOptions{}),
               std::runtime_error);
}

}  // namespace
}  // namespace trackbench::render
