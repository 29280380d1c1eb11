#include "coplanar/pipeline/encode_queue.h"

#include <stdexcept>

namespace coplanar {

EncodeQueue::EncodeQueue(std::unique_ptr<VideoWriter> writer, int capacity)
    : writer_(std::move(writer)),
      capacity_(static_cast<size_t>(capacity < 1 ? 1 : capacity)) {
  if (!writer_) throw std::invalid_argument("EncodeQueue: no writer");
  thread_ = std::thread([this] { Work(); });
}

EncodeQueue::~EncodeQueue() { Stop(); }

void EncodeQueue::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
    frames_.clear();  // abandoned: nothing more to encode
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void EncodeQueue::Push(cv::Mat bgr) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return frames_.size() < capacity_ || error_; });
  if (error_) std::rethrow_exception(error_);
  if (closing_) throw std::logic_error("EncodeQueue: Push after Close");
  frames_.push_back(std::move(bgr));
  lock.unlock();
  changed_.notify_all();
}

void EncodeQueue::Work() {
  for (;;) {
    cv::Mat frame;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !frames_.empty() || closing_; });
      if (frames_.empty()) return;  // closing and drained
      frame = std::move(frames_.front());
      frames_.pop_front();
    }
    changed_.notify_all();
    try {
      writer_->Write(frame);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      frames_.clear();
      changed_.notify_all();
      return;
    }
  }
}

void EncodeQueue::Close() {
  if (closed_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;  // the worker drains the queue, then returns
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (error_) std::rethrow_exception(error_);
  writer_->Close();
  closed_ = true;
}

}  // namespace coplanar
