#include "render/settings.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace trackbench::render {
namespace {

const ParamSpec& spec(const std::string& key) {
  static const std::vector<ParamSpec> specs = render_param_specs();
  auto it = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.key == key; });
  if (it == specs.end()) throw std::out_of_range(key);
  return *it;
}

TEST(RenderSettings, EveryKeyHasADefaultAndADoc) {
  for (const auto& s : render_param_specs()) {
    EXPECT_TRUE(s.default_value.has_value()) << s.key;
    EXPECT_FALSE(s.doc.empty()) << s.key;
    if (s.default_value) {
      EXPECT_FALSE(check_value(s, *s.default_value).has_value()) << s.key;
    }
  }
}

TEST(RenderSettings, DefaultsGiveTheDefaultStruct) {
  const RenderSettings s = render_settings_from(defaults_of(render_param_specs()));
  const RenderSettings d;
  EXPECT_EQ(s.enabled, false);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
  EXPECT_DOUBLE_EQ(s.every_s, 0.1);
  EXPECT_EQ(s.camera, CameraKind::kTop);
  EXPECT_EQ(s.png_compression, d.png_compression);
  EXPECT_EQ(s.camera_position, d.camera_position);
}

TEST(RenderSettings, RejectsZeroWidthWithTheRule) {
  const auto err = check_value(spec("width"), ParamValue{std::int64_t{0}});
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("16"), std::string::npos) << *err;
  EXPECT_NE(err->find("got 0"), std::string::npos) << *err;
}

TEST(RenderSettings, RejectsUnknownCameraNamingTheChoices) {
  const auto err = check_value(spec("camera"), ParamValue{std::string("sideways")});
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("one of: top, chase, fixed"), std::string::npos) << *err;
  EXPECT_NE(err->find("'sideways'"), std::string::npos) << *err;
}

TEST(RenderSettings, RejectsNonPositiveFrameInterval) {
  EXPECT_TRUE(check_value(spec("every_s"), ParamValue{0.0}).has_value());
  EXPECT_FALSE(check_value(spec("every_s"), ParamValue{0.05}).has_value());
}

TEST(RenderSettings, RejectsCompressionOutsideZlibLevels) {
  EXPECT_TRUE(check_value(spec("png_compression"), ParamValue{std::int64_t{10}}).has_value());
  EXPECT_FALSE(check_value(spec("png_compression"), ParamValue{std::int64_t{9}}).has_value());
}

TEST(RenderSettings, RejectsCameraPositionOfTwoNumbers) {
  EXPECT_TRUE(check_value(spec("camera_position"), ParamValue{NumberList{1.0, 2.0}}).has_value());
}

TEST(RenderSettings, RejectsFixedCameraLookingAtItsOwnPosition) {
  ParamSet p = defaults_of(render_param_specs());
  p.set("camera", std::string("fixed"));
  p.set("camera_position", NumberList{1, 2, 3});
  p.set("camera_target", NumberList{1, 2, 3});
  const std::string err = check_render_params(p);
  EXPECT_EQ(err.rfind("camera_target:", 0), 0u) << err;
  EXPECT_THROW(render_settings_from(p), std::invalid_argument);
}

TEST(RenderSettings, ReadsAFixedCamera) {
  ParamSet p = defaults_of(render_param_specs());
  p.set("camera", std::string("fixed"));
  p.set("camera_position", NumberList{4, 5, 6});
  p.set("width", std::int64_t{1280});
  const RenderSettings s = render_settings_from(p);
  EXPECT_EQ(s.camera, CameraKind::kFixed);
  EXPECT_EQ(s.camera_position, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(s.width, 1280);
}

}  // namespace
}  // namespace trackbench::render
