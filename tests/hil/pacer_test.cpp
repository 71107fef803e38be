// The pacer against the real monotonic clock, with margins wide enough for a loaded CI machine.
#include "hil/pacer.h"

#include <gtest/gtest.h>

#include <thread>

namespace trackbench::hil {
namespace {

using namespace std::chrono_literals;

TEST(HilPacer, TicksOnAnAbsoluteGridWithoutDrift) {
  std::vector<std::string> log;
  Pacer pacer(5ms, [&](const std::string& l) { log.push_back(l); });
  const auto t0 = pacer.wait_next();
  Pacer::Clock::time_point last{};
  for (int k = 1; k <= 20; ++k) last = pacer.wait_next();
  // Scheduled starts are exact multiples of the period, whatever the sleep overshoot was.
  EXPECT_EQ(last - t0, 20 * 5ms + 5ms * static_cast<int>(pacer.skipped_slots()));
  EXPECT_GE(Pacer::Clock::now(), t0 + 100ms);
  EXPECT_EQ(pacer.ticks(), 21u);
  // Misses happen on a busy machine; what must hold is that each one was counted and logged.
  EXPECT_EQ(log.size(), pacer.missed_deadlines());
}

TEST(HilPacer, CountsAndLogsAMissedDeadlineAndSkipsLostSlots) {
  std::vector<std::string> log;
  Pacer pacer(5ms, [&](const std::string& l) { log.push_back(l); });
  const auto t0 = pacer.wait_next();
  std::this_thread::sleep_until(t0 + 12ms);  // the tick's work overruns by 7 ms
  const auto start = pacer.wait_next();
  EXPECT_EQ(pacer.missed_deadlines(), 1u);
  EXPECT_GE(pacer.skipped_slots(), 1u);  // slot 1 (5 ms) is gone; the tick runs in slot 2+
  EXPECT_EQ((start - t0) % 5ms, Pacer::Clock::duration::zero());
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("deadline missed"), std::string::npos) << log[0];
  pacer.wait_next();  // back on the grid
  EXPECT_EQ((pacer.tick_start() - t0) % 5ms, Pacer::Clock::duration::zero());
}

}  // namespace
}  // namespace trackbench::hil
