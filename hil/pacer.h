// Paces a loop to the wall clock: tick k starts at t0 + k * period on std::chrono::steady_clock
// (absolute deadlines, so sleep overshoot never accumulates into drift).
//
// A missed deadline (the previous tick's work ran past this tick's start) is counted and
// logged, never silently absorbed. The loop then starts at once and, if whole periods were
// lost, skips those slots instead of bursting through them: a burst of back-to-back states
// would tell the board nothing and make it look as if time ran fast.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace trackbench::hil {

class Pacer {
 public:
  using Clock = std::chrono::steady_clock;
  using Log = std::function<void(const std::string&)>;

  // `log` receives one line per missed deadline (rate-limited: the first 20, then every
  // 100th); the default writes to std::cerr.
  explicit Pacer(Clock::duration period, Log log = {});

  // Tick 0 starts at the first call (which returns at once); tick k waits until t0 + k period.
  // Returns the scheduled start of the tick now beginning.
  Clock::time_point wait_next();

  // The scheduled start of the current tick and of the next one.
  Clock::time_point tick_start() const { return start_; }
  Clock::time_point next_tick_start() const { return start_ + period_; }
  Clock::duration period() const { return period_; }

  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t missed_deadlines() const { return missed_; }
  std::uint64_t skipped_slots() const { return skipped_; }
  // Largest delay between a tick's scheduled start and the moment wait_next() returned.
  Clock::duration max_lateness() const { return max_lateness_; }

 private:
  Clock::duration period_;
  Log log_;
  bool started_ = false;
  Clock::time_point t0_{};
  Clock::time_point start_{};
  std::uint64_t slot_ = 0;  // index of the current tick's slot on the t0 + k period grid
  std::uint64_t ticks_ = 0;
  std::uint64_t missed_ = 0;
  std::uint64_t skipped_ = 0;
  Clock::duration max_lateness_{0};
};

}  // namespace trackbench::hil
