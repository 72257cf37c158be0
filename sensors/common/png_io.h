// PNG encoding and decoding with libpng, for 8-bit images in OpenCV's channel order.
//
// Why not cv::imread/imencode: OpenCV's imgcodecs module pulls GDAL, poppler, GDCM and about
// 110 other shared libraries into every process that links it, which costs 0.15 s of start-up
// per `gvo` run (measured: a program linking opencv_core + imgcodecs starts in 0.18 s, one with
// core, imgproc, features2d, video and calib3d in 0.03 s). libpng is what imgcodecs uses for PNG.
//
// Pixels are interleaved rows, 1 (grey), 2 (grey + alpha), 3 (B, G, R) or 4 (B, G, R, A)
// channels of 8 bits, as in a cv::Mat of type CV_8UC1..4. Decoding expands palettes, grey of 1,
// 2 or 4 bits and tRNS transparency, and refuses 16-bit samples (they would need a choice of
// scaling that the callers do not want). No gamma or colour-space conversion is applied: the
// samples come back as stored, as imread(IMREAD_UNCHANGED) gives them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gvo {

struct PngImage {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> pixels;  // height rows of width * channels bytes, no padding
};

// Encodes; zlib_level 0 (none) .. 9 (smallest). stride_bytes: the distance between rows.
// Throws std::invalid_argument on a bad size or channel count, std::runtime_error if libpng fails.
std::vector<uint8_t> EncodePng(const uint8_t* pixels, int width, int height, int channels, size_t stride_bytes,
                               int zlib_level = 6);

// The largest width or height, and the most pixel bytes, accepted when decoding: a corrupt
// header cannot make it allocate more.
constexpr int kMaxPngSide = 16384;
constexpr size_t kMaxPngBytes = size_t{1} << 28;

// Decodes a whole PNG held in memory. False, with *error saying why (bad signature, truncated,
// CRC error, 16-bit samples, too large, ...), when it cannot; *out is then left empty.
bool DecodePng(const uint8_t* data, size_t size, PngImage* out, std::string* error);

// Reads and decodes a file; false with *error when the file cannot be read or decoded.
bool ReadPngFile(const std::string& path, PngImage* out, std::string* error);

}  // namespace gvo
