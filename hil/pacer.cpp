#include "hil/pacer.h"

#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace trackbench::hil {

Pacer::Pacer(Clock::duration period, Log log) : period_(period), log_(std::move(log)) {
  if (period_ <= Clock::duration::zero()) throw std::invalid_argument("hil pacer: period must be > 0");
  if (!log_) log_ = [](const std::string& line) { std::cerr << line << '\n'; };
}

Pacer::Clock::time_point Pacer::wait_next() {
  const auto now = Clock::now();
  if (!started_) {
    started_ = true;
    t0_ = start_ = now;
    slot_ = 0;
    ++ticks_;
    return start_;
  }
  ++slot_;
  auto deadline = t0_ + static_cast<Clock::rep>(slot_) * period_;
  if (now > deadline) {
    ++missed_;
    const auto late = now - deadline;
    // Whole periods already gone are skipped; the tick starts now, in the slot it is in.
    const auto whole = static_cast<std::uint64_t>(late / period_);
    skipped_ += whole;
    slot_ += whole;
    deadline = t0_ + static_cast<Clock::rep>(slot_) * period_;
    if (missed_ <= 20 || missed_ % 100 == 0) {
      std::ostringstream line;
      line << "hil pacer: deadline missed at tick " << ticks_ << ", "
           << std::chrono::duration<double, std::milli>(late).count() << " ms late, " << whole
           << " slot(s) skipped (" << missed_ << " missed so far)";
      log_(line.str());
    }
    start_ = deadline;
  } else {
    std::this_thread::sleep_until(deadline);
    start_ = deadline;
  }
  const auto lateness = Clock::now() - start_;
  if (lateness > max_lateness_) max_lateness_ = lateness;
  ++ticks_;
  return start_;
}

}  // namespace trackbench::hil
