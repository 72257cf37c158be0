#include "sensors/common/png_io.h"

#include <png.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace gvo {
namespace {

// libpng reports errors through a callback that must not return: it records the message and
// long-jumps back to the setjmp in the function that called libpng. The functions that call
// setjmp keep only trivially destructible locals, so the jump skips no destructor; what they
// allocate lives in objects owned by their callers.

void OnError(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  if (text) *text = message ? message : "libpng error";
  png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}  // e.g. "iCCP: known incorrect sRGB profile"

void AppendBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}

void FlushNothing(png_structp) {}

struct MemoryReader {
  const uint8_t* data;
  size_t size, pos;
};

void ReadBytes(png_structp png, png_bytep out, png_size_t length) {
  auto* r = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (length > r->size - r->pos) png_error(png, "truncated (the file ends inside the image)");
  std::memcpy(out, r->data + r->pos, length);
  r->pos += length;
}

int ColorType(int channels) {
  switch (channels) {
    case 1: return PNG_COLOR_TYPE_GRAY;
    case 2: return PNG_COLOR_TYPE_GRAY_ALPHA;
    case 3: return PNG_COLOR_TYPE_RGB;
    default: return PNG_COLOR_TYPE_RGB_ALPHA;
  }
}

bool EncodeRows(const uint8_t* pixels, int width, int height, int channels, size_t stride, int level,
                std::vector<uint8_t>* out, std::string* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, OnError, OnWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, AppendBytes, FlushNothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, ColorType(channels),
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, level);
  png_write_info(png, info);
  if (channels >= 3) png_set_bgr(png);
  for (int y = 0; y < height; ++y) png_write_row(png, pixels + static_cast<size_t>(y) * stride);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

// rows: caller-owned, so that no local with a destructor lives across the setjmp
bool DecodeRows(MemoryReader* reader, PngImage* out, std::vector<png_bytep>* rows, std::string* error) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, OnError, OnWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_user_limits(png, kMaxPngSide, kMaxPngSide);
  png_set_read_fn(png, reader, ReadBytes);
  png_read_info(png, info);
  const int bit_depth = png_get_bit_depth(png, info), color_type = png_get_color_type(png, info);
  if (bit_depth == 16) png_error(png, "16 bits per sample; expected 8");
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out->width = static_cast<int>(png_get_image_width(png, info));
  out->height = static_cast<int>(png_get_image_height(png, info));
  out->channels = png_get_channels(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  if (out->channels < 1 || out->channels > 4 || row_bytes != static_cast<size_t>(out->width) * out->channels)
    png_error(png, "unexpected pixel layout after expansion");
  if (row_bytes * static_cast<size_t>(out->height) > kMaxPngBytes) png_error(png, "image too large");
  out->pixels.resize(row_bytes * static_cast<size_t>(out->height));
  rows->resize(static_cast<size_t>(out->height));
  for (int y = 0; y < out->height; ++y) (*rows)[static_cast<size_t>(y)] = out->pixels.data() + row_bytes * y;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

std::vector<uint8_t> EncodePng(const uint8_t* pixels, int width, int height, int channels, size_t stride_bytes,
                               int zlib_level) {
  if (width < 1 || height < 1 || width > kMaxPngSide || height > kMaxPngSide)
    throw std::invalid_argument("EncodePng: size " + std::to_string(width) + "x" + std::to_string(height) +
                                " out of range");
  if (channels < 1 || channels > 4) throw std::invalid_argument("EncodePng: expected 1 to 4 channels");
  if (stride_bytes < static_cast<size_t>(width) * channels) throw std::invalid_argument("EncodePng: stride too small");
  if (zlib_level < 0 || zlib_level > 9) throw std::invalid_argument("EncodePng: zlib level must be 0..9");
  std::vector<uint8_t> out;
  std::string error;
  if (!EncodeRows(pixels, width, height, channels, stride_bytes, zlib_level, &out, &error))
    throw std::runtime_error("PNG encoding failed: " + error);
  return out;
}

bool DecodePng(const uint8_t* data, size_t size, PngImage* out, std::string* error) {
  *out = PngImage{};
  std::string message;
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) {
    if (error) *error = "not a PNG (bad signature)";
    return false;
  }
  MemoryReader reader{data, size, 0};
  std::vector<png_bytep> rows;
  if (!DecodeRows(&reader, out, &rows, &message)) {
    *out = PngImage{};
    if (error) *error = message.empty() ? "corrupt PNG" : message;
    return false;
  }
  return true;
}

bool ReadPngFile(const std::string& path, PngImage* out, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *out = PngImage{};
    if (error) *error = "cannot open";
    return false;
  }
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return DecodePng(bytes.data(), bytes.size(), out, error);
}

}  // namespace gvo
