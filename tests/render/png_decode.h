// Decodes a PNG with libpng for the tests (the simplified read API: no setjmp needed).
#pragma once

#include <png.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "render/image.h"

namespace trackbench::render::testing {

inline Image read_png(const std::filesystem::path& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw std::runtime_error("cannot read " + path.string() + ": " + png.message);
  png.format = PNG_FORMAT_RGB;
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr))
    throw std::runtime_error("cannot decode " + path.string() + ": " + png.message);
  return img;
}

}  // namespace trackbench::render::testing
