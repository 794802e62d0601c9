// Watches the ROS master for the standalone node. roscpp registers its topics and services with the master once,
// at start: after a master restart nobody knows the node, and a lost master is never noticed. The watchdog asks
// the master for its identity (/run_id and pid) twice a second and reports a master that stays unreachable for
// `timeout_s` or that comes back with another identity, so that the node can exit and be respawned.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace dkff_localization {

class MasterWatchdog {
 public:
  using Clock = std::chrono::steady_clock;

  /// The decision alone (no ROS): fed with the outcome of each query, says why to give up ("" = keep going).
  class Judge {
   public:
    explicit Judge(double timeout_s) : timeout_s_(timeout_s) {}
    /// @param[in] identity the master's identity, empty when the query failed
    /// @param[in] now_s    a monotonic time [s]
    std::string update(const std::string& identity, double now_s);
    /// Checks the time since the last answer only (for when a query hangs on an unreachable host).
    std::string check(double now_s) const;

   private:
    double timeout_s_;
    std::string identity_;     ///< the first identity seen
    double last_answer_s_ = -1.0;
    bool started_ = false;
  };

  /// Starts the query thread and the deadline thread; `on_trip(reason)` is called once, from one of them, and
  /// never after the destructor has begun.
  MasterWatchdog(double timeout_s, std::function<void(const std::string&)> on_trip);
  ~MasterWatchdog();
  MasterWatchdog(const MasterWatchdog&) = delete;
  MasterWatchdog& operator=(const MasterWatchdog&) = delete;

  /// "<run_id> pid <pid>" of the current master, or "" when it does not answer.
  static std::string queryIdentity();

 private:
  /// Shared with the threads: a query blocked on an unreachable host may outlive the watchdog.
  struct State {
    explicit State(double timeout_s) : judge(timeout_s) {}
    std::mutex mutex;
    std::condition_variable wake;
    Judge judge;
    bool stopping = false;
    bool tripped = false;
    std::function<void(const std::string&)> on_trip;
    Clock::time_point start = Clock::now();
    double nowS() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
    /// Under the lock: reports `reason` once unless stopping; true when the thread should end.
    bool trip(const std::string& reason);
  };
  static void queryLoop(std::shared_ptr<State> state);
  static void deadlineLoop(std::shared_ptr<State> state);

  std::shared_ptr<State> state_;
  std::thread query_thread_;
  std::thread deadline_thread_;
};

}  // namespace dkff_localization
