#pragma once
// Encodes a video on its own thread: the caller hands over finished frames
// (Push) and goes on decoding and drawing the next one while the encoder
// converts and compresses this one. A bounded queue keeps memory flat: when
// the encoder falls behind, Push waits. Frames are encoded in the order
// pushed, so the output is the same as writing them one by one.
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "coplanar/video/video_writer.h"

namespace coplanar {

class EncodeQueue {
 public:
  // Takes ownership of `writer`; `capacity` frames may wait (>= 1).
  EncodeQueue(std::unique_ptr<VideoWriter> writer, int capacity = 3);
  // Without Close(): stops the thread; the writer is abandoned (its
  // temporary file removed), as a VideoWriter destroyed without Close().
  ~EncodeQueue();
  EncodeQueue(const EncodeQueue&) = delete;
  EncodeQueue& operator=(const EncodeQueue&) = delete;

  // Queues `bgr` for encoding. The queue keeps this Mat's buffer: the
  // caller must not draw into it again (release it or give a new one).
  // Rethrows an error the encoder thread met.
  void Push(cv::Mat bgr);
  // Encodes what is queued, then closes the writer. Rethrows an encoder
  // error. Idempotent.
  void Close();

  const VideoWriter& writer() const { return *writer_; }

 private:
  void Work();
  void Stop();
  std::unique_ptr<VideoWriter> writer_;
  const size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<cv::Mat> frames_;
  bool closing_ = false;
  bool closed_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace coplanar
