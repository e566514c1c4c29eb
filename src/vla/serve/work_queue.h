// WorkQueue: a fixed pool of worker threads with a bounded queue, for the handlers that block
// (policy inference). A full queue refuses new work at once (the server answers 503) instead of
// letting latency grow without bound. stop() drops the waiting jobs and joins the workers.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vla::serve {

class WorkQueue {
 public:
  WorkQueue(int threads, std::size_t capacity);
  ~WorkQueue();
  WorkQueue(const WorkQueue&) = delete;
  WorkQueue& operator=(const WorkQueue&) = delete;

  // False when the queue is full or stopped; the job then never runs.
  bool try_submit(std::function<void()> job);
  void stop();
  std::size_t queued() const;

 private:
  void run();
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace vla::serve
