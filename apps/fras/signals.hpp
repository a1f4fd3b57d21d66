#pragma once
// Ctrl-C (SIGINT) and SIGTERM while the console serves: the handler only sets a flag, which the
// monitor checks every tick and while it waits; the previous handlers come back on destruction.

#include <atomic>
#include <csignal>

namespace fras::cli {

class InterruptGuard {
 public:
  InterruptGuard() {
    flag_store().store(false);
    previous_int_ = std::signal(SIGINT, &InterruptGuard::handle);
    previous_term_ = std::signal(SIGTERM, &InterruptGuard::handle);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  const std::atomic<bool>& flag() const { return flag_store(); }

 private:
  static std::atomic<bool>& flag_store() {
    static std::atomic<bool> interrupted{false};
    return interrupted;
  }
  static void handle(int /*signal*/) { flag_store().store(true); }

  using Handler = void (*)(int);
  Handler previous_int_ = SIG_DFL;
  Handler previous_term_ = SIG_DFL;
};

}  // namespace fras::cli
