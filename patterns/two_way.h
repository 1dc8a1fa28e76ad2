// Runs one job on two threads at once: the caller's and one helper thread kept for the
// object's lifetime. For loops of tens of microseconds, repeated thousands of times (the
// UPGMA scans), where starting a thread per loop would cost more than the loop.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>

namespace fapx {

class TwoWay {
 public:
  TwoWay() : helper_([this] { serve(); }) {}
  ~TwoWay() {
    stop_.store(true, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_one();
    helper_.join();
  }
  TwoWay(const TwoWay&) = delete;
  TwoWay& operator=(const TwoWay&) = delete;

  // Calls job(0) on this thread and job(1) on the helper; returns when both have returned.
  template <class Job>
  void run(Job& job) {
    call_ = [](void* context, int part) { (*static_cast<Job*>(context))(part); };
    context_ = &job;
    done_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_one();
    job(0);
    // The helper's half takes about as long as ours: spin briefly, then sleep.
    for (int spin = 0; done_.load(std::memory_order_acquire) == 0; ++spin) {
      if (spin > 4096) done_.wait(0, std::memory_order_acquire);
    }
  }

 private:
  void serve() {
    std::uint32_t seen = 0;
    while (true) {
      for (int spin = 0; generation_.load(std::memory_order_acquire) == seen; ++spin) {
        if (spin > 4096) generation_.wait(seen, std::memory_order_acquire);
      }
      seen = generation_.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_relaxed)) return;
      call_(context_, 1);
      done_.store(1, std::memory_order_release);
      done_.notify_one();
    }
  }

  void (*call_)(void*, int) = nullptr;
  void* context_ = nullptr;
  std::atomic<std::uint32_t> generation_{0};
  std::atomic<std::uint32_t> done_{0};
  std::atomic<bool> stop_{false};
  std::thread helper_;  // last: starts after the members it reads are initialised
};

}  // namespace fapx
