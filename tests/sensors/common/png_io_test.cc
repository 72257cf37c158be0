// sensors/common/png_io against OpenCV's imgcodecs, an independent PNG implementation (its own
// use of libpng, with its own choice of transforms and channel order): what one writes the
// other reads back sample for sample, in the same channel order.
#include "sensors/common/png_io.h"

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include "sensors/common/rng.h"

namespace gvo {
namespace {

cv::Mat RandomImage(int rows, int cols, int channels, uint64_t seed) {
  Rng rng(seed);
  cv::Mat m(rows, cols, CV_8UC(channels));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols * channels; ++c) m.ptr<uint8_t>(r)[c] = static_cast<uint8_t>(rng.UniformInt(0, 255));
  return m;
}

cv::Mat AsMat(const PngImage& p) {
  return cv::Mat(p.height, p.width, CV_8UC(p.channels), const_cast<uint8_t*>(p.pixels.data())).clone();
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

std::vector<uint8_t> Encode(const cv::Mat& m, int level = 6) {
  return EncodePng(m.data, m.cols, m.rows, m.channels(), m.step, level);
}

TEST(PngIo, RoundTripsEveryChannelCountAndLevel) {
  for (int ch = 1; ch <= 4; ++ch)
    for (int level : {0, 1, 6, 9}) {
      const cv::Mat img = RandomImage(37, 53, ch, 10 * ch + level);
      PngImage back;
      std::string why;
      ASSERT_TRUE(DecodePng(Encode(img, level).data(), Encode(img, level).size(), &back, &why)) << why;
      EXPECT_TRUE(Same(AsMat(back), img)) << ch << " channels, level " << level;
    }
}

TEST(PngIo, OpenCvReadsWhatItWritesInTheSameChannelOrder) {
  for (int ch : {1, 3, 4}) {
    const cv::Mat img = RandomImage(24, 31, ch, 100 + ch);
    const std::vector<uint8_t> ours = Encode(img);
    const cv::Mat by_opencv = cv::imdecode(ours, cv::IMREAD_UNCHANGED);
    EXPECT_TRUE(Same(by_opencv, img)) << ch << " channels: OpenCV decodes our PNG";
    std::vector<uint8_t> theirs;
    ASSERT_TRUE(cv::imencode(".png", img, theirs));
    PngImage back;
    std::string why;
    ASSERT_TRUE(DecodePng(theirs.data(), theirs.size(), &back, &why)) << why;
    EXPECT_TRUE(Same(AsMat(back), img)) << ch << " channels: we decode OpenCV's PNG";
  }
  // a pure blue pixel stays blue: B is channel 0 both ways
  cv::Mat blue(2, 2, CV_8UC3, cv::Scalar(255, 0, 0));
  const cv::Mat decoded = cv::imdecode(Encode(blue), cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 0, 0));
}

TEST(PngIo, RowsWithPaddingAreEncodedWithoutIt) {
  const cv::Mat big = RandomImage(40, 60, 3, 7);
  const cv::Mat roi = big(cv::Rect(5, 3, 21, 17));  // step = 180 bytes, rows of 63
  ASSERT_GT(roi.step, static_cast<size_t>(roi.cols * 3));
  PngImage back;
  std::string why;
  const auto bytes = Encode(roi);
  ASSERT_TRUE(DecodePng(bytes.data(), bytes.size(), &back, &why)) << why;
  EXPECT_TRUE(Same(AsMat(back), roi));
}

TEST(PngIo, ExpandsBilevelGrey) {
  // OpenCV writes a 1-bit grey PNG with IMWRITE_PNG_BILEVEL; samples come back as 0 and 255
  cv::Mat img(9, 13, CV_8UC1);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) img.at<uint8_t>(r, c) = (r + c) % 3 ? 255 : 0;
  std::vector<uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", img, png, {cv::IMWRITE_PNG_BILEVEL, 1}));
  PngImage back;
  std::string why;
  ASSERT_TRUE(DecodePng(png.data(), png.size(), &back, &why)) << why;
  EXPECT_TRUE(Same(AsMat(back), img));
}

TEST(PngIo, RefusesWhatItCannotRepresent) {
  PngImage out;
  std::string why;
  const cv::Mat deep(4, 4, CV_16UC1, cv::Scalar(40000));
  std::vector<uint8_t> png16;
  ASSERT_TRUE(cv::imencode(".png", deep, png16));
  EXPECT_FALSE(DecodePng(png16.data(), png16.size(), &out, &why));
  EXPECT_NE(why.find("16 bits"), std::string::npos) << why;
  EXPECT_TRUE(out.pixels.empty());

  const std::string text = "P5\n4 4\n255\n";
  EXPECT_FALSE(DecodePng(reinterpret_cast<const uint8_t*>(text.data()), text.size(), &out, &why));
  EXPECT_NE(why.find("signature"), std::string::npos) << why;

  const uint8_t px[4] = {1, 2, 3, 4};
  EXPECT_THROW(EncodePng(px, 0, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(EncodePng(px, 2, 2, 5, 10), std::invalid_argument);
  EXPECT_THROW(EncodePng(px, 4, 1, 1, 3), std::invalid_argument);  // stride below a row
  EXPECT_THROW(EncodePng(px, 2, 2, 1, 2, 10), std::invalid_argument);
  EXPECT_FALSE(ReadPngFile("/nonexistent/frame.png", &out, &why));
  EXPECT_EQ(why, "cannot open");
}

TEST(PngIo, TruncatedOrDamagedFilesAreErrorsNotCrashes) {
  const cv::Mat img = RandomImage(30, 40, 1, 3);
  const std::vector<uint8_t> good = Encode(img);
  PngImage out;
  std::string why;
  int rejected = 0;
  for (size_t n = 0; n < good.size(); n += 7) {
    if (!DecodePng(good.data(), n, &out, &why)) ++rejected;
    EXPECT_FALSE(why.empty());
  }
  EXPECT_EQ(rejected, static_cast<int>((good.size() + 6) / 7));  // every cut is refused
  // one flipped byte in the image data: the chunk's CRC no longer matches
  std::vector<uint8_t> bad = good;
  bad[bad.size() / 2] ^= 0x40;
  EXPECT_FALSE(DecodePng(bad.data(), bad.size(), &out, &why));
  EXPECT_FALSE(why.empty());
  // a header declaring a huge image is refused before anything is allocated
  const cv::Mat tiny(1, 1, CV_8UC1, cv::Scalar(0));
  std::vector<uint8_t> huge = Encode(tiny);
  // IHDR: width at bytes 16..19 (big-endian), the chunk's CRC (over bytes 12..28) at 29..32.
  // A width of 20000 with a correct CRC: refused by the size limit, not by the CRC
  huge[16] = 0;
  huge[17] = 0;
  huge[18] = 20000 >> 8;
  huge[19] = 20000 & 0xff;
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), huge.data() + 12, 17);
  for (int i = 0; i < 4; ++i) huge[29 + i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
  EXPECT_FALSE(DecodePng(huge.data(), huge.size(), &out, &why));
  // (libpng warns "Image width exceeds user limit", then fails "Invalid IHDR data"; a CRC
  // failure would read "IHDR: CRC error")
  EXPECT_NE(why.find("Invalid IHDR"), std::string::npos) << why;
  EXPECT_TRUE(out.pixels.empty());
}

}  // namespace
}  // namespace gvo
