// The PNG writer against an independent decoder (libpng): every filter and level gives back
// the pixels it was given, the same bytes every time, and a file it cannot write is an error
// naming the path, with no .tmp left behind.
#include "render/image.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "tests/render/png_decode.h"
#include "tests/support/test_paths.h"

namespace trackbench::render {
namespace {

// Flat bands (what frames are made of), a gradient and noise from a fixed LCG (what makes the
// filters differ), at an odd size so no row is a multiple of anything.
Image test_image() {
  Image img;
  img.width = 61;
  img.height = 37;
  img.rgb.resize(static_cast<std::size_t>(img.width * img.height * 3));
  std::uint32_t state = 12345;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      auto* p = img.rgb.data() + (static_cast<std::size_t>(y * img.width + x)) * 3;
      state = state * 1664525u + 1013904223u;
      for (int c = 0; c < 3; ++c) {
        if (y < 12)
          p[c] = static_cast<std::uint8_t>(40 * c + 100);  // flat
        else if (y < 24)
          p[c] = static_cast<std::uint8_t>(4 * x + 3 * y + 50 * c);  // gradient
        else
          p[c] = static_cast<std::uint8_t>(state >> (8 * c + 5));  // noise
      }
    }
  return img;
}

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PngWriter, EveryFilterAndLevelDecodesToThePixelsItWasGiven) {
  const Image img = test_image();
  const auto dir = trackbench::testing::scratch_dir("tests/render", "png_round_trip");
  for (const PngFilter filter :
       {PngFilter::kNone, PngFilter::kSub, PngFilter::kUp, PngFilter::kPaeth, PngFilter::kAdaptive})
    for (const int level : {0, 1, 6, 9}) {
      const auto path = dir / ("f" + std::to_string(static_cast<int>(filter)) + "_l" + std::to_string(level) + ".png");
      write_png(path, img, {level, filter});
      const Image back = testing::read_png(path);
      EXPECT_EQ(back.width, img.width);
      EXPECT_EQ(back.height, img.height);
      EXPECT_EQ(back.rgb, img.rgb) << path;
    }
  EXPECT_FALSE(std::filesystem::exists(dir / "f0_l1.png.tmp"));
}

TEST(PngWriter, GivesTheSameBytesForTheSameImageAgainAndAfterAnotherImage) {
  const Image img = test_image();
  Image other = img;
  for (auto& b : other.rgb) b = static_cast<std::uint8_t>(255 - b);
  const auto dir = trackbench::testing::scratch_dir("tests/render", "png_same_bytes");
  PngWriter writer({1, PngFilter::kAdaptive});
  writer.write(dir / "a.png", img);
  writer.write(dir / "other.png", other);  // buffers reused in between
  writer.write(dir / "b.png", img);
  write_png(dir / "c.png", img, {1, PngFilter::kAdaptive});
  EXPECT_EQ(bytes_of(dir / "a.png"), bytes_of(dir / "b.png"));
  EXPECT_EQ(bytes_of(dir / "a.png"), bytes_of(dir / "c.png"));
  EXPECT_NE(bytes_of(dir / "a.png"), bytes_of(dir / "other.png"));
}

TEST(PngWriter, AFileThatCannotBeWrittenIsAnErrorNamingItAndLeavesNoTmp) {
  const auto dir = trackbench::testing::scratch_dir("tests/render", "png_unwritable");
  const auto missing = dir / "no_such_folder" / "frame.png";
  try {
    write_png(missing, test_image());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.parent_path().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
  // /dev/full takes the open and refuses the bytes: the full disk of a long run.
  if (std::filesystem::exists("/dev/full")) {
    std::filesystem::create_symlink("/dev/full", dir / "full.png.tmp");
    try {
      write_png(dir / "full.png", test_image());
      FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "cannot write " + (dir / "full.png").string() + ": No space left on device");
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "full.png"));
    EXPECT_FALSE(std::filesystem::is_symlink(dir / "full.png.tmp"));
  }
}

TEST(PngWriter, RejectsACompressionLevelOutsideZeroToNine) {
  EXPECT_THROW(PngWriter({10, PngFilter::kNone}), std::invalid_argument);
  EXPECT_THROW(PngWriter({-1, PngFilter::kNone}), std::invalid_argument);
}

}  // namespace
}  // namespace trackbench::render
