#include "render/image.h"

#include <libdeflate.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace trackbench::render {

namespace {

constexpr std::size_t kBytesPerPixel = 3;

// The filter type byte that starts each row of a PNG's image data (PNG spec, section 9).
enum RowFilter : std::uint8_t { kRowNone = 0, kRowSub = 1, kRowUp = 2, kRowAverage = 3, kRowPaeth = 4 };

std::uint8_t paeth_predictor(int left, int up, int up_left) {
  const int p = left + up - up_left;
  const int pa = std::abs(p - left), pb = std::abs(p - up), pc = std::abs(p - up_left);
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(left);
  return static_cast<std::uint8_t>(pb <= pc ? up : up_left);
}

// One row of n bytes filtered into out; prior is the row above (null for the first row, whose
// "row above" is zeros).
void filter_row(RowFilter type, const std::uint8_t* row, const std::uint8_t* prior, std::size_t n, std::uint8_t* out) {
  const auto left = [&](std::size_t i) { return i >= kBytesPerPixel ? row[i - kBytesPerPixel] : 0; };
  const auto up = [&](std::size_t i) { return prior ? prior[i] : 0; };
  const auto up_left = [&](std::size_t i) { return prior && i >= kBytesPerPixel ? prior[i - kBytesPerPixel] : 0; };
  switch (type) {
    case kRowNone:
      std::memcpy(out, row, n);
      return;
    case kRowSub:
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - left(i));
      return;
    case kRowUp:
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - up(i));
      return;
    case kRowAverage:
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - ((left(i) + up(i)) >> 1));
      return;
    case kRowPaeth:
      for (std::size_t i = 0; i < n; ++i)
        out[i] = static_cast<std::uint8_t>(row[i] - paeth_predictor(left(i), up(i), up_left(i)));
      return;
  }
}

// The spec's heuristic for choosing a row's filter: the least sum of the bytes read as signed.
std::uint64_t signed_sum(const std::uint8_t* bytes, std::size_t n) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += static_cast<std::uint64_t>(std::abs(static_cast<std::int8_t>(bytes[i])));
  return sum;
}

RowFilter fixed_filter(PngFilter f) {
  switch (f) {
    case PngFilter::kSub:
      return kRowSub;
    case PngFilter::kUp:
      return kRowUp;
    case PngFilter::kPaeth:
      return kRowPaeth;
    case PngFilter::kNone:
    case PngFilter::kAdaptive:
      break;
  }
  return kRowNone;
}

void put_u32(std::uint8_t* out, std::uint32_t v) {
  out[0] = static_cast<std::uint8_t>(v >> 24);
  out[1] = static_cast<std::uint8_t>(v >> 16);
  out[2] = static_cast<std::uint8_t>(v >> 8);
  out[3] = static_cast<std::uint8_t>(v);
}

// A chunk's length, type, data (already at out + 8) and CRC over type and data; returns its size.
std::size_t finish_chunk(std::uint8_t* out, const char type[4], std::size_t data_size) {
  put_u32(out, static_cast<std::uint32_t>(data_size));
  std::memcpy(out + 4, type, 4);
  put_u32(out + 8 + data_size, libdeflate_crc32(0, out + 4, 4 + data_size));
  return 12 + data_size;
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

struct PngWriter::Impl {
  PngOptions options;
  libdeflate_compressor* compressor = nullptr;
  std::vector<std::uint8_t> filtered;  // the image data: a filter byte and the filtered bytes per row
  std::vector<std::uint8_t> trials;    // kAdaptive: the row under each of the five filters
  std::vector<std::uint8_t> file;

  ~Impl() {
    if (compressor) libdeflate_free_compressor(compressor);
  }

  void filter_image(const Image& image) {
    const std::size_t n = static_cast<std::size_t>(image.width) * kBytesPerPixel;
    filtered.resize((n + 1) * static_cast<std::size_t>(image.height));
    if (options.filter == PngFilter::kAdaptive) trials.resize(5 * n);
    for (int y = 0; y < image.height; ++y) {
      const std::uint8_t* row = image.pixel(0, y);
      const std::uint8_t* prior = y > 0 ? image.pixel(0, y - 1) : nullptr;
      std::uint8_t* out = filtered.data() + static_cast<std::size_t>(y) * (n + 1);
      if (options.filter != PngFilter::kAdaptive) {
        out[0] = fixed_filter(options.filter);
        filter_row(static_cast<RowFilter>(out[0]), row, prior, n, out + 1);
        continue;
      }
      std::uint64_t best = UINT64_MAX;
      for (std::uint8_t f = kRowNone; f <= kRowPaeth; ++f) {
        std::uint8_t* trial = trials.data() + f * n;
        filter_row(static_cast<RowFilter>(f), row, prior, n, trial);
        if (const std::uint64_t sum = signed_sum(trial, n); sum < best) {
          best = sum;
          out[0] = f;
        }
      }
      std::memcpy(out + 1, trials.data() + out[0] * n, n);
    }
  }

  // The whole file in `file`: signature, IHDR, one IDAT, IEND.
  void encode(const Image& image) {
    filter_image(image);
    static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    const std::size_t bound = libdeflate_zlib_compress_bound(compressor, filtered.size());
    file.resize(8 + 25 + 12 + bound + 12);
    std::uint8_t* p = file.data();
    std::memcpy(p, kSignature, 8);
    p += 8;
    put_u32(p + 8, static_cast<std::uint32_t>(image.width));
    put_u32(p + 12, static_cast<std::uint32_t>(image.height));
    const std::uint8_t ihdr_tail[5] = {8, 2, 0, 0, 0};  // 8 bits, RGB, deflate, filter method 0, no interlace
    std::memcpy(p + 16, ihdr_tail, 5);
    p += finish_chunk(p, "IHDR", 13);
    const std::size_t z = libdeflate_zlib_compress(compressor, filtered.data(), filtered.size(), p + 8, bound);
    if (z == 0) throw std::runtime_error("libdeflate could not compress the image");  // cannot happen within the bound
    p += finish_chunk(p, "IDAT", z);
    p += finish_chunk(p, "IEND", 0);
    file.resize(static_cast<std::size_t>(p - file.data()));
  }
};

PngWriter::PngWriter(PngOptions options) : impl_(std::make_unique<Impl>()) {
  if (options.compression_level < 0 || options.compression_level > 9)
    throw std::invalid_argument("png compression level " + std::to_string(options.compression_level) +
                                ": expected 0 to 9");
  impl_->options = options;
  impl_->compressor = libdeflate_alloc_compressor(options.compression_level);
  if (!impl_->compressor) throw std::runtime_error("libdeflate_alloc_compressor: out of memory");
}

PngWriter::~PngWriter() = default;
PngWriter::PngWriter(PngWriter&&) noexcept = default;
PngWriter& PngWriter::operator=(PngWriter&&) noexcept = default;

void PngWriter::write(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3)
    throw std::invalid_argument("write_png " + path.string() + ": image size does not match its pixels");
  impl_->encode(image);

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (!file) throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
  const bool written = std::fwrite(impl_->file.data(), 1, impl_->file.size(), file) == impl_->file.size();
  const int write_errno = errno;
  // fclose flushes: a full disk shows up here as often as in fwrite.
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    const int e = !written ? write_errno : errno;
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(e ? e : EIO));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

void write_png(const std::filesystem::path& path, const Image& image, const PngOptions& options) {
  PngWriter(options).write(path, image);
}

}  // namespace trackbench::render
