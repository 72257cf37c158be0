// The render-to-consumer hand-off: pairs arrive in order and intact, a bounded
// queue blocks the producer rather than growing, a consumer's error reaches the
// producer, and destroying a worker mid-stream returns without consuming the rest.
#include "tools/simulate/stereo_pipeline.h"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace gvo::tools {
namespace {

cv::Mat Pattern(size_t k, int seed) {
  cv::Mat m(4, 6, CV_8UC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<uint8_t>(r, c) = static_cast<uint8_t>((k * 7 + r * 6 + c + seed) & 0xff);
  return m;
}

TEST(StereoWorkerTest, ConsumesEveryPairInOrderWithCopiesOfTheImages) {
  std::vector<size_t> seen;
  bool intact = true;
  StereoWorker w([&](size_t k, const cv::Mat& l, const cv::Mat& r) {
    seen.push_back(k);
    intact = intact && cv::countNonZero(l != Pattern(k, 0)) == 0 && cv::countNonZero(r != Pattern(k, 1)) == 0;
  }, 2);
  cv::Mat l, r;  // one buffer reused by the producer, as the renderer does
  for (size_t k = 0; k < 50; ++k) {
    Pattern(k, 0).copyTo(l);
    Pattern(k, 1).copyTo(r);
    w.Push(k, l, r);
    l.setTo(0);  // overwritten right after the push
    r.setTo(0);
  }
  w.Finish();
  ASSERT_EQ(seen.size(), 50u);
  for (size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k], k);
  EXPECT_TRUE(intact);
}

TEST(StereoWorkerTest, TheQueueIsBounded) {
  std::atomic<bool> release{false};
  std::atomic<int> consumed{0};
  StereoWorker w([&](size_t, const cv::Mat&, const cv::Mat&) {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ++consumed;
  }, 3);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (size_t k = 0; k < 10; ++k) {
      w.Push(k, Pattern(k, 0), Pattern(k, 1));
      ++pushed;
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // one pair held by the consumer and three queued: the fifth push waits
  EXPECT_LE(pushed.load(), 4);
  release = true;
  producer.join();
  w.Finish();
  EXPECT_EQ(consumed.load(), 10);
}

TEST(StereoWorkerTest, AConsumerErrorReachesTheProducer) {
  StereoWorker w([&](size_t k, const cv::Mat&, const cv::Mat&) {
    if (k == 3) throw std::runtime_error("frame 3: broken");
  }, 1);
  bool thrown = false;
  try {
    for (size_t k = 0; k < 100; ++k) w.Push(k, Pattern(k, 0), Pattern(k, 1));
    w.Finish();
  } catch (const std::runtime_error& e) {
    thrown = true;
    EXPECT_STREQ(e.what(), "frame 3: broken");
  }
  EXPECT_TRUE(thrown);
}

TEST(StereoWorkerTest, DestroyingAWorkerMidStreamStopsIt) {
  std::atomic<int> consumed{0};
  const auto t0 = std::chrono::steady_clock::now();
  {
    StereoWorker w([&](size_t, const cv::Mat&, const cv::Mat&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ++consumed;
    }, 8);
    for (size_t k = 0; k < 8; ++k) w.Push(k, Pattern(k, 0), Pattern(k, 1));
  }  // the error path: no Finish
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(consumed.load(), 8);
  EXPECT_LT(s, 2.0);
}

}  // namespace
}  // namespace gvo::tools
