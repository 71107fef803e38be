#include "render/image.h"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

namespace trackbench::render {

namespace {

int filter_flags(PngFilter f) {
  switch (f) {
    case PngFilter::kNone: return PNG_FILTER_NONE;
    case PngFilter::kSub: return PNG_FILTER_SUB;
    case PngFilter::kUp: return PNG_FILTER_UP;
    case PngFilter::kPaeth: return PNG_FILTER_PAETH;
    case PngFilter::kAdaptive: return PNG_ALL_FILTERS;
  }
  return PNG_FILTER_SUB;
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};

// libpng reports errors by longjmp. Everything with a destructor lives in the caller; this
// function only touches plain pointers, so jumping out of it skips no destructor.
bool encode(std::FILE* file, const Image& image, const PngOptions& options,
            png_bytep* rows, char* error_text, std::size_t error_size) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) {
    std::snprintf(error_text, error_size, "png_create_write_struct failed");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    std::snprintf(error_text, error_size, "libpng error while encoding");
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, options.compression_level);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filter_flags(options.filter));
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

PngFilter png_filter_from(const std::string& name) {
  if (name == "none") return PngFilter::kNone;
  if (name == "sub") return PngFilter::kSub;
  if (name == "up") return PngFilter::kUp;
  if (name == "paeth") return PngFilter::kPaeth;
  if (name == "adaptive") return PngFilter::kAdaptive;
  throw std::invalid_argument("png_filter: expected one of: none, sub, up, paeth, adaptive, got '" + name + "'");
}

void write_png(const std::filesystem::path& path, const Image& image, const PngOptions& options) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3)
    throw std::invalid_argument("write_png " + path.string() + ": image size does not match its pixels");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.pixel(0, y));  // libpng API is not const

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::unique_ptr<std::FILE, FileCloser> file(std::fopen(tmp.c_str(), "wb"));
    if (!file)
      throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    char error_text[128] = {0};
    if (!encode(file.get(), image, options, rows.data(), error_text, sizeof error_text)) {
      file.reset();
      std::filesystem::remove(tmp);
      throw std::runtime_error("cannot write " + path.string() + ": " + error_text);
    }
    // fclose flushes: a full disk shows up here, not in fwrite.
    if (std::fclose(file.release()) != 0) {
      std::filesystem::remove(tmp);
      throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

}  // namespace trackbench::render
