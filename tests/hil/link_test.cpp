// The link supervisor on its own: time is a number, so every case is exact.
#include "hil/link.h"

#include <gtest/gtest.h>

#include <cmath>

namespace trackbench::hil {
namespace {

const Endpoint kBoard{0x7F000001u, 47810};

Decoded packet(std::uint32_t seq, const Payload& p) {
  const Datagram d = encode(seq, 0.0, p);
  return decode(d.data(), d.size);
}
Decoded command(std::uint32_t seq, std::uint32_t ack = 0) {
  return packet(seq, WheelCommandMessage{ack, CommandKind::kWheelSpeeds, 1.0, 2.0});
}

LinkSupervisor armed_link(double at_s = 0.0) {
  LinkConfig c;
  c.peer = kBoard;
  c.timeout_s = 0.05;
  LinkSupervisor link(c);
  link.arm(at_s);
  return link;
}

using V = LinkSupervisor::Verdict;

TEST(HilLink, AcceptsNewerPacketsFromThePeer) {
  auto link = armed_link();
  EXPECT_EQ(link.on_datagram(kBoard, command(1), 0.01), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(2), 0.02), V::kAccepted);
  EXPECT_EQ(link.stats().packets_accepted, 2u);
  EXPECT_EQ(link.last_feed_s(), 0.02);
}

// Issue 19: a datagram from the peer's address and port whose session tag is wrong (a forged
// source) is counted and dropped before its sequence number is looked at: a forged number far
// ahead cannot make the real board's next datagram late, nor feed the watchdog.
TEST(HilLink, AnUnauthenticatedDatagramIsCountedAndDoesNotMoveTheWindowOrFeedTheWatchdog) {
  auto link = armed_link();
  EXPECT_EQ(link.on_datagram(kBoard, command(1), 0.01), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(1000), 0.02, false), V::kUnauthenticated);
  EXPECT_EQ(link.stats().unauthenticated, 1u);
  EXPECT_EQ(link.last_feed_s(), 0.01);
  EXPECT_EQ(link.on_datagram(kBoard, command(2), 0.03), V::kAccepted);  // not "late"
  EXPECT_EQ(link.stats().lost, 0u);
  EXPECT_EQ(link.stats().reordered, 0u);
}

TEST(HilLink, DropsAndCountsPacketsFromAnotherPeer) {
  auto link = armed_link();
  const Endpoint stranger{0x7F000001u, 47811};
  EXPECT_EQ(link.on_datagram(stranger, command(1), 0.01), V::kWrongPeer);
  EXPECT_EQ(link.stats().wrong_peer, 1u);
  EXPECT_EQ(link.last_feed_s(), 0.0);  // did not feed the watchdog
}

// The sender is checked before anything else: a stranger's datagram of another version is
// "wrong peer", not a version mismatch that would abort an arm.
TEST(HilLink, AStrangersDatagramOfAnotherVersionIsWrongPeerNotAVersionMismatch) {
  auto link = armed_link();
  Datagram d = encode(1, 0.0, HeartbeatMessage{});
  d.bytes[5] = 3;  // version 3
  const Endpoint stranger{0x7F000001u, 47811};
  EXPECT_EQ(link.on_datagram(stranger, decode(d.data(), d.size), 0.01), V::kWrongPeer);
  EXPECT_EQ(link.stats().version_mismatch, 0u);
  EXPECT_EQ(link.stats().malformed, 0u);
  EXPECT_EQ(link.on_datagram(kBoard, decode(d.data(), d.size), 0.02), V::kVersionMismatch);
  EXPECT_EQ(link.stats().version_mismatch, 1u);
}

// 1, then 1 + 2^31 - 16 (far beyond the 4096 window): counted as an anomaly and dropped; 2 and
// 3 that follow are accepted as ever, with nothing lost or reordered.
TEST(HilLink, ASequenceJumpBeyondTheWindowIsAnAnomalyNotANewBaseline) {
  auto link = armed_link();
  EXPECT_EQ(link.on_datagram(kBoard, command(1), 0.01), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(1u + 0x7FFFFFF0u), 0.015), V::kSequenceAnomaly);
  EXPECT_EQ(link.on_datagram(kBoard, command(1u - 5000u), 0.016), V::kSequenceAnomaly);  // far behind
  EXPECT_EQ(link.on_datagram(kBoard, command(2), 0.02), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(2 + kSequenceJumpLimit), 0.03), V::kAccepted);  // at the limit
  const LinkStats s = link.stats();
  EXPECT_EQ(s.seq_anomalies, 2u);
  EXPECT_EQ(s.reordered, 0u);
  EXPECT_EQ(s.lost, kSequenceJumpLimit - 1);
  EXPECT_EQ(link.last_feed_s(), 0.03);
}

// 1, a corrupted datagram (the board's 2, its CRC broken), 3: the gap at 2 is the corrupted
// one, which arrived: malformed 1, lost 0.
TEST(HilLink, AMalformedDatagramFromThePeerIsNotCountedLost) {
  auto link = armed_link();
  link.on_datagram(kBoard, command(1), 0.01);
  Datagram bad = encode(2, 0.0, WheelCommandMessage{});
  bad.bytes[30] ^= 0x10;
  EXPECT_EQ(link.on_datagram(kBoard, decode(bad.data(), bad.size), 0.02), V::kMalformed);
  link.on_datagram(kBoard, command(3), 0.03);
  link.on_datagram(kBoard, command(5), 0.05);  // 4 really lost
  const LinkStats s = link.stats();
  EXPECT_EQ(s.malformed, 1u);
  EXPECT_EQ(s.lost, 1u);
}

TEST(HilLink, DropsAndCountsDuplicates) {
  auto link = armed_link();
  link.on_datagram(kBoard, command(1), 0.01);
  link.on_datagram(kBoard, command(2), 0.02);
  EXPECT_EQ(link.on_datagram(kBoard, command(2), 0.025), V::kDuplicate);
  EXPECT_EQ(link.on_datagram(kBoard, command(1), 0.026), V::kDuplicate);  // older and seen
  EXPECT_EQ(link.stats().duplicated, 2u);
  EXPECT_EQ(link.last_feed_s(), 0.02);
}

TEST(HilLink, DropsReorderedPacketsAndTakesThemOffTheLostCount) {
  auto link = armed_link();
  link.on_datagram(kBoard, command(1), 0.01);
  link.on_datagram(kBoard, command(3), 0.03);  // 2 missing: lost 1 for now
  EXPECT_EQ(link.stats().lost, 1u);
  EXPECT_EQ(link.on_datagram(kBoard, command(2), 0.031), V::kReordered);
  const LinkStats s = link.stats();
  EXPECT_EQ(s.reordered, 1u);
  EXPECT_EQ(s.lost, 0u);  // it arrived, late
  EXPECT_EQ(link.last_feed_s(), 0.03);
}

TEST(HilLink, CountsSequenceGapsAsLost) {
  auto link = armed_link();
  link.on_datagram(kBoard, command(10), 0.01);
  link.on_datagram(kBoard, command(14), 0.02);  // 11, 12, 13 lost
  EXPECT_EQ(link.stats().lost, 3u);
}

TEST(HilLink, TreatsPacketsOlderThanTheWindowAsLate) {
  auto link = armed_link();
  link.on_datagram(kBoard, command(1000), 0.01);
  EXPECT_EQ(link.on_datagram(kBoard, command(100), 0.02), V::kReordered);
  EXPECT_EQ(link.on_datagram(kBoard, command(1000 - 63), 0.02), V::kReordered);
}

TEST(HilLink, SequenceNumbersWrapAround) {
  auto link = armed_link();
  EXPECT_EQ(link.on_datagram(kBoard, command(0xFFFFFFFFu), 0.01), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(0), 0.02), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(1), 0.03), V::kAccepted);
  EXPECT_EQ(link.on_datagram(kBoard, command(0xFFFFFFFFu), 0.04), V::kDuplicate);
  EXPECT_EQ(link.stats().lost, 0u);
}

TEST(HilLink, WatchdogTripsExactlyAtTheTimeoutAndLatches) {
  auto link = armed_link(0.0);
  link.on_datagram(kBoard, command(1), 0.010);
  // Last valid command at 10 ms, timeout 50 ms: commands stay until 60 ms, zero from then on.
  EXPECT_DOUBLE_EQ(link.watchdog_deadline_s(), 0.060);
  EXPECT_FALSE(link.update(0.0599));
  EXPECT_FALSE(link.update(link.watchdog_deadline_s() - 1e-9));
  EXPECT_TRUE(link.update(link.watchdog_deadline_s()));
  EXPECT_TRUE(link.safe_stop());
  EXPECT_TRUE(link.faulted());
  const LinkStats s = link.stats();
  EXPECT_EQ(s.faults, 1u);
  EXPECT_TRUE(s.fault_latched);
  EXPECT_NEAR(s.last_stop_latency_s, 0.050, 1e-12);
}

TEST(HilLink, LatchHoldsWhenTheLinkComesBackUntilReArmed) {
  auto link = armed_link(0.0);
  link.on_datagram(kBoard, command(1), 0.01);
  ASSERT_TRUE(link.update(0.07));
  // The board answers again: the packets are accepted, but the robot must not lurch.
  EXPECT_EQ(link.on_datagram(kBoard, command(2), 0.08), V::kAccepted);
  EXPECT_TRUE(link.update(0.08));
  EXPECT_TRUE(link.update(10.0));
  EXPECT_EQ(link.stats().faults, 1u);  // one trip, however long it stays latched
  link.arm(10.0);
  EXPECT_FALSE(link.update(10.0));
  link.on_datagram(kBoard, command(3), 10.01);
  EXPECT_FALSE(link.update(10.05));
  EXPECT_FALSE(link.stats().fault_latched);
}

TEST(HilLink, HeartbeatsDoNotKeepTheMotorsRunning) {
  auto link = armed_link(0.0);
  for (std::uint32_t k = 1; k <= 10; ++k)
    EXPECT_EQ(link.on_datagram(kBoard, packet(k, HeartbeatMessage{ArmState::kArmed, 0}), 0.01 * k),
              V::kAccepted);
  EXPECT_TRUE(link.update(0.1));
}

TEST(HilLink, IsInSafeStopUntilArmed) {
  LinkConfig c;
  c.peer = kBoard;
  LinkSupervisor link(c);
  EXPECT_TRUE(link.safe_stop());
  link.on_datagram(kBoard, command(1), 0.01);
  EXPECT_TRUE(link.update(0.01));
  EXPECT_EQ(link.stats().faults, 0u);  // not armed is not a fault
}

TEST(HilLink, ArmGivesTheBoardOneTimeoutForItsFirstCommand) {
  auto link = armed_link(1.0);
  EXPECT_FALSE(link.update(1.049));
  EXPECT_TRUE(link.update(1.05));
}

TEST(HilLink, MeasuresRoundTripTimeFromAcks) {
  auto link = armed_link(0.0);
  link.on_sent(5, 1.000);
  link.on_sent(6, 1.010);
  link.on_datagram(kBoard, command(1, 5), 1.002);   // 2 ms
  link.on_datagram(kBoard, command(2, 5), 1.003);   // a second answer to 5: not a round trip
  link.on_datagram(kBoard, command(3, 6), 1.0135);  // 3.5 ms
  const LinkStats s = link.stats();
  EXPECT_EQ(s.packets_sent, 2u);
  EXPECT_EQ(s.rtt_s.count, 2u);
  EXPECT_NEAR(s.rtt_s.max, 0.0035, 1e-12);
  EXPECT_EQ(s.jitter_s.count, 1u);
  EXPECT_NEAR(s.jitter_s.median, 0.0015, 1e-12);
}

TEST(HilLink, SummarizesWithNearestRankPercentiles) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const Distribution d = summarize(v);
  EXPECT_EQ(d.count, 100u);
  EXPECT_EQ(d.median, 50.0);  // ceil(0.5 * 100) = 50th smallest
  EXPECT_EQ(d.p99, 99.0);
  EXPECT_EQ(d.max, 100.0);
  EXPECT_TRUE(std::isnan(summarize({}).median));
}

TEST(HilLink, WritesFlatPrefixedJsonWithNullForUnmeasured) {
  LinkStats s;
  s.packets_sent = 12;
  s.rtt_s = summarize({});
  s.jitter_s = summarize({});
  const std::string j = json_fields(s);
  EXPECT_NE(j.find("\"hil_packets_sent\": 12"), std::string::npos) << j;
  EXPECT_NE(j.find("\"hil_rtt_median_ms\": null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"hil_stop_latency_max_ms\": null"), std::string::npos) << j;
  for (const auto& [key, value] : flat_metrics(s)) EXPECT_EQ(key.rfind("hil_", 0), 0u) << key;
}

}  // namespace
}  // namespace trackbench::hil
