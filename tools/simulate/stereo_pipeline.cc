#include "tools/simulate/stereo_pipeline.h"

#include <chrono>
#include <stdexcept>
#include <utility>

namespace gvo::tools {

StereoWorker::StereoWorker(Consume consume, size_t capacity)
    : consume_(std::move(consume)), capacity_(capacity < 1 ? 1 : capacity) {
  thread_ = std::thread([this] { Loop(); });
}

StereoWorker::~StereoWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    closed_ = true;
  }
  not_empty_.notify_all();
  not_full_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void StereoWorker::RethrowIfFailed() {
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void StereoWorker::Push(size_t k, const cv::Mat& left, const cv::Mat& right) {
  Item item{k, left.clone(), right.clone()};
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) throw std::logic_error("StereoWorker::Push after Finish");
  not_full_.wait(lock, [&] { return queue_.size() < capacity_ || error_ || stop_; });
  RethrowIfFailed();
  queue_.push_back(std::move(item));
  lock.unlock();
  not_empty_.notify_one();
}

void StereoWorker::Finish() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    closed_ = true;
  }
  not_empty_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  RethrowIfFailed();
}

void StereoWorker::Loop() {
  for (;;) {
    Item item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      not_empty_.wait(lock, [&] { return !queue_.empty() || closed_ || stop_; });
      if (stop_ || error_ || queue_.empty()) return;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    not_full_.notify_one();
    try {
      const auto t0 = std::chrono::steady_clock::now();
      consume_(item.k, item.left, item.right);
      busy_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      queue_.clear();
      not_full_.notify_all();
      return;
    }
  }
}

}  // namespace gvo::tools
