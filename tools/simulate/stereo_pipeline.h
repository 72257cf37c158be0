// Rendered stereo pairs handed from the renderer to their consumers (PNG writer,
// visual odometry) on worker threads, so that rendering, encoding and VO overlap
// on a multi-core machine instead of running one after the other.
//
// A StereoWorker runs one consumer function on its own thread over the pairs
// pushed to it, in push order, through a bounded queue (Push blocks while the
// queue is full, so memory stays at `capacity` pairs). The images are copied on
// Push: the renderer may reuse its buffers. An exception thrown by the consumer
// is kept and rethrown by the next Push or by Finish; the destructor stops the
// thread without waiting for queued pairs (the error path).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

namespace gvo::tools {

// A consumer of the rendered pairs of a run (implemented by `gvo run` for VO).
class StereoSink {
 public:
  virtual ~StereoSink() = default;
  // Called once before the first pair: the stereo/ folder of the staged DATASET,
  // which already holds calib.yaml and frames.csv for `n_frames` pairs.
  virtual void Begin(const std::string& stereo_dir, size_t n_frames) = 0;
  // Pair k (0, 1, 2, ... in order), 8-bit grayscale; the images are valid only during the call.
  virtual void Push(size_t k, const cv::Mat& left, const cv::Mat& right) = 0;
  // After the last pair: returns when every pair has been consumed (rethrows the consumer's error).
  virtual void Finish() = 0;
};

class StereoWorker {
 public:
  using Consume = std::function<void(size_t k, const cv::Mat& left, const cv::Mat& right)>;
  StereoWorker(Consume consume, size_t capacity = 8);
  ~StereoWorker();
  StereoWorker(const StereoWorker&) = delete;
  StereoWorker& operator=(const StereoWorker&) = delete;

  void Push(size_t k, const cv::Mat& left, const cv::Mat& right);
  void Finish();
  // Seconds the consumer spent in `consume` (valid after Finish).
  double busy_s() const { return busy_s_; }

 private:
  struct Item {
    size_t k;
    cv::Mat left, right;
  };
  void Loop();
  void RethrowIfFailed();

  Consume consume_;
  size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  std::deque<Item> queue_;
  bool closed_ = false, stop_ = false;
  std::exception_ptr error_;
  double busy_s_ = 0.0;
  std::thread thread_;
};

}  // namespace gvo::tools
