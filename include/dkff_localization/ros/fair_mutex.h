// A mutex that hands the lock over in the order it was asked for (a ticket lock). std::mutex lets the thread
// that just unlocked take it again at once: while the inputs' thread works through a burst of callbacks (a
// link's backlog), each locking briefly, the output thread woken at every unlock found it taken again and
// published nothing for 0.5 s (multihost_link_cut, 18.6 Hz in the worst second against 30 Hz).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace dkff_localization {

class FairMutex {
 public:
  void lock() {
    std::unique_lock<std::mutex> guard(mutex_);
    const std::uint64_t ticket = next_++;
    turn_.wait(guard, [&] { return serving_ == ticket; });
  }
  void unlock() {
    {
      std::lock_guard<std::mutex> guard(mutex_);
      ++serving_;
    }
    turn_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable turn_;
  std::uint64_t next_ = 0, serving_ = 0;  ///< the next ticket to give out, the ticket that holds the lock
};

}  // namespace dkff_localization
