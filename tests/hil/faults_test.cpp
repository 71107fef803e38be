// The fault injector: seeded, deterministic, and each fault does what it says.
#include "hil/faults.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace trackbench::hil {
namespace {

Datagram heartbeat(std::uint32_t seq) { return encode(seq, 0.0, HeartbeatMessage{}); }

std::vector<std::uint32_t> released_sequences(FaultInjector& f, double until_s) {
  std::vector<Datagram> out;
  f.take_due(until_s, out);
  std::vector<std::uint32_t> seqs;
  for (const auto& d : out) {
    const Decoded r = decode(d.data(), d.size);
    seqs.push_back(r.ok() ? r.message.header.sequence : 0);
  }
  return seqs;
}

TEST(HilFaults, PassesEverythingThroughWhenNoFaultIsSet) {
  FaultInjector f(FaultConfig{}, 1, 0.0);
  for (std::uint32_t k = 1; k <= 5; ++k) f.submit(heartbeat(k), 0.01 * k);
  EXPECT_EQ(released_sequences(f, 1.0), (std::vector<std::uint32_t>{1, 2, 3, 4, 5}));
}

TEST(HilFaults, SameSeedGivesTheSameFaults) {
  FaultConfig c;
  c.loss_fraction = 0.3;
  c.jitter_s = 0.002;
  FaultInjector a(c, 42, 0.0), b(c, 42, 0.0), other(c, 43, 0.0);
  for (std::uint32_t k = 1; k <= 200; ++k) {
    a.submit(heartbeat(k), 0.01 * k);
    b.submit(heartbeat(k), 0.01 * k);
    other.submit(heartbeat(k), 0.01 * k);
  }
  const auto sa = released_sequences(a, 10.0);
  EXPECT_EQ(sa, released_sequences(b, 10.0));
  EXPECT_NE(sa, released_sequences(other, 10.0));
}

TEST(HilFaults, LosesTheRequestedFraction) {
  FaultConfig c;
  c.loss_fraction = 0.1;
  FaultInjector f(c, 7, 0.0);
  const int n = 20000;
  for (int k = 0; k < n; ++k) f.submit(heartbeat(static_cast<std::uint32_t>(k)), 0.0);
  // Binomial(20000, 0.1): sd = sqrt(n p (1 - p)) = 42 datagrams; 5 sd = 212.
  EXPECT_NEAR(static_cast<double>(f.counts().dropped), 0.1 * n, 212.0);
}

TEST(HilFaults, DelaysWithinDelayPlusJitter) {
  FaultConfig c;
  c.delay_s = 0.003;
  c.jitter_s = 0.002;
  FaultInjector f(c, 3, 0.0);
  for (std::uint32_t k = 1; k <= 100; ++k) {
    f.submit(heartbeat(k), 1.0);
    EXPECT_GE(f.next_release_s(), 1.003);
  }
  EXPECT_TRUE(released_sequences(f, 1.00299).empty());
  EXPECT_EQ(released_sequences(f, 1.005).size(), 100u);
}

TEST(HilFaults, DuplicatesSendTwoIdenticalCopies) {
  FaultConfig c;
  c.duplicate_fraction = 1.0;
  FaultInjector f(c, 3, 0.0);
  f.submit(heartbeat(9), 0.0);
  EXPECT_EQ(released_sequences(f, 0.0), (std::vector<std::uint32_t>{9, 9}));
}

TEST(HilFaults, ReorderingLetsTheNextDatagramOvertake) {
  // Datagrams 10 ms apart; a held one waits 15 ms more, so the next one overtakes it.
  FaultConfig c;
  c.reorder_fraction = 0.5;
  c.reorder_delay_s = 0.015;
  FaultInjector f(c, 11, 0.0);
  for (std::uint32_t k = 1; k <= 50; ++k) f.submit(heartbeat(k), 0.01 * k);
  const auto seqs = released_sequences(f, 10.0);
  ASSERT_EQ(seqs.size(), 50u);
  EXPECT_FALSE(std::is_sorted(seqs.begin(), seqs.end()));
  EXPECT_GT(f.counts().reordered, 10u);
}

TEST(HilFaults, CorruptionIsCaughtByTheDecoder) {
  FaultConfig c;
  c.corrupt_fraction = 1.0;
  FaultInjector f(c, 5, 0.0);
  for (std::uint32_t k = 1; k <= 200; ++k) f.submit(heartbeat(k), 0.0);
  std::vector<Datagram> out;
  f.take_due(0.0, out);
  ASSERT_EQ(out.size(), 200u);
  for (const auto& d : out) EXPECT_FALSE(decode(d.data(), d.size).ok());
  EXPECT_EQ(f.counts().corrupted, 200u);
}

TEST(HilFaults, StallDropsEverythingForAWhileThenResumes) {
  FaultConfig c;
  c.stall_after_s = 1.0;
  c.stall_duration_s = 0.5;
  FaultInjector f(c, 5, 10.0);  // times count from 10 s
  f.submit(heartbeat(1), 10.9);
  f.submit(heartbeat(2), 11.0);
  f.submit(heartbeat(3), 11.4);
  f.submit(heartbeat(4), 11.5);
  EXPECT_EQ(released_sequences(f, 20.0), (std::vector<std::uint32_t>{1, 4}));
  EXPECT_EQ(f.counts().stalled, 2u);
}

TEST(HilFaults, StopDropsEverythingForGood) {
  FaultConfig c;
  c.stop_after_s = 1.0;
  FaultInjector f(c, 5, 0.0);
  f.submit(heartbeat(1), 0.99);
  f.submit(heartbeat(2), 1.0);
  f.submit(heartbeat(3), 100.0);
  EXPECT_EQ(released_sequences(f, 200.0), (std::vector<std::uint32_t>{1}));
}

TEST(HilFaults, UniformDrawsStayInTheUnitInterval) {
  FaultInjector f(FaultConfig{}, 99, 0.0);
  double lo = 1.0, hi = 0.0, sum = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double u = f.uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);  // sd of the mean: 0.289 / sqrt(1e5) = 0.0009
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
}

}  // namespace
}  // namespace trackbench::hil
