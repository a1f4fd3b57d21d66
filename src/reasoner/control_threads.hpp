#pragma once
/// Internals of the reasoner (reasoner.hpp): the two threads a Reasoner keeps beside the caller's,
/// the watchdog that interrupts a solve at its deadline and the builder of the next plan's Control.

#include "reasoner/program.hpp"

#include <clingo.hh>

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace fras::reasoner::detail {

/// Interrupts a solve at its deadline. One thread per Reasoner, asleep between plans: starting a
/// thread per plan was a measurable share of a re-plan (BENCHMARKS.md, "Figures behind code
/// choices").
class Watchdog {
 public:
  Watchdog() : thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  /// Watches `ctl` until `deadline` while alive; once destroyed, `ctl` is never touched again.
  class Armed {
   public:
    Armed(Watchdog& dog, Clingo::Control& ctl, Clock::time_point deadline) : dog_(dog) {
      {
        const std::lock_guard<std::mutex> lock(dog_.mutex_);
        dog_.target_ = &ctl;
        dog_.deadline_ = deadline;
      }
      dog_.cv_.notify_all();
    }
    ~Armed() {
      const std::lock_guard<std::mutex> lock(dog_.mutex_);
      dog_.target_ = nullptr;
    }
    Armed(const Armed&) = delete;
    Armed& operator=(const Armed&) = delete;

   private:
    Watchdog& dog_;
  };

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      if (target_ == nullptr) {
        cv_.wait(lock);
      } else if (Clock::now() >= deadline_) {
        target_->interrupt();  // thread-safe in clingo; the lock keeps the Control alive
        target_ = nullptr;
      } else {
        cv_.wait_until(lock, deadline_);
      }
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  Clingo::Control* target_ = nullptr;
  Clock::time_point deadline_;
  bool stop_ = false;
  std::thread thread_;  // last: started once the members above exist
};

/// Builds the fresh Control of the next plan in its own thread, after each plan (while the arms
/// move): a Control with the knowledge base added and its steps ground, ready for the observation
/// (Reasoner::Impl::prepared_control). The build takes clingo_mutex() like every use of clingo, so it never
/// runs during a plan; a plan that finds none ready builds its own.
class Prepared {
 public:
  explicit Prepared(std::function<std::unique_ptr<Clingo::Control>()> build)
      : build_(std::move(build)), thread_([this] { work(); }) {}
  ~Prepared() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
    const std::lock_guard<std::mutex> lock(clingo_mutex());
    ready_.reset();
    retired_.clear();
  }
  Prepared(const Prepared&) = delete;
  Prepared& operator=(const Prepared&) = delete;

  /// The prepared Control, or null when none is ready. The caller holds clingo_mutex().
  std::unique_ptr<Clingo::Control> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::move(ready_);
  }
  /// Asks for the next one; `used`, the Control of the plan just made, is destroyed by the thread
  /// too (a quarter of a millisecond that the caller no longer waits for). The caller holds
  /// clingo_mutex().
  void request(std::unique_ptr<Clingo::Control> used) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (used) retired_.push_back(std::move(used));
      wanted_ = true;
    }
    cv_.notify_all();
  }
  /// Returns once no Control is being or waiting to be built. The caller holds no clingo lock.
  void await() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !wanted_ && !building_; });
  }
  double last_build_ms() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return build_ms_;
  }

 private:
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || wanted_; });
      if (stop_) return;
      wanted_ = false;
      building_ = true;
      lock.unlock();
      std::unique_ptr<Clingo::Control> ctl;
      double ms = 0.0;
      {
        const std::lock_guard<std::mutex> clingo(clingo_mutex());
        std::vector<std::unique_ptr<Clingo::Control>> used;
        {
          const std::lock_guard<std::mutex> relock(mutex_);
          used.swap(retired_);
        }
        used.clear();
        const auto start = Clock::now();
        ctl = build_();
        ms = ms_since(start);
        if (ctl && ready_) ready_.reset();  // not taken: replaced (under the clingo lock)
      }
      lock.lock();
      ready_ = std::move(ctl);
      build_ms_ = ms;
      building_ = false;
      cv_.notify_all();
    }
  }

  std::function<std::unique_ptr<Clingo::Control>()> build_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::unique_ptr<Clingo::Control> ready_;
  std::vector<std::unique_ptr<Clingo::Control>> retired_;  ///< used ones, to destroy
  bool wanted_ = false;
  bool building_ = false;
  bool stop_ = false;
  double build_ms_ = 0.0;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace fras::reasoner::detail
