// Link supervision for the HIL bridge: which packets count, the safety watchdog and the link
// statistics. Pure logic: time is passed in (seconds on the caller's monotonic clock), so the
// behaviour is deterministic and unit-tested without sockets or sleeping.
//
// Policy (docs/hil-protocol.md, "Sequence rules" and "Watchdog"):
//  * only datagrams from the configured peer, with a valid CRC and version and a sequence
//    number newer than any seen before, by at most kSequenceJumpLimit, are accepted;
//    duplicates, late/reordered, malformed, wrong-peer datagrams and sequence anomalies are
//    counted and dropped. The peer is checked first: nothing of another sender's datagram is
//    looked at, not even its version;
//  * only accepted datagrams of the "feed" type (the commands, or the encoder readings) feed
//    the watchdog; a heartbeat shows the peer is alive but never keeps the motors running;
//  * when no feed datagram arrived for timeout_s the commands go to zero and a fault latches;
//    only arm() clears it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hil/protocol.h"
#include "hil/udp_socket.h"

namespace trackbench::hil {

// Median, 99th percentile and maximum of a set of samples; NaN when there are none.
struct Distribution {
  std::uint64_t count = 0;
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
// Nearest-rank percentiles (p99 of 100 samples is the 99th smallest). Takes a copy: it sorts.
Distribution summarize(std::vector<double> samples);

struct LinkStats {
  std::uint64_t packets_sent = 0;      // datagrams handed to the socket
  std::uint64_t send_failures = 0;     // the socket refused a datagram
  std::uint64_t packets_received = 0;  // every datagram that arrived, good or bad
  std::uint64_t packets_accepted = 0;  // valid, from the peer, newer sequence
  std::uint64_t lost = 0;              // sequence gaps, less the late and malformed arrivals in them
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;         // arrived after a newer one (dropped: late)
  std::uint64_t malformed = 0;         // bad size, magic, CRC, type or value
  std::uint64_t version_mismatch = 0;  // a peer of another protocol version (also malformed)
  std::uint16_t peer_version = 0;      // last version seen in a mismatching datagram
  std::uint64_t wrong_peer = 0;        // datagrams from another address or port (not decoded)
  std::uint64_t seq_anomalies = 0;     // from the peer, but a sequence jump > kSequenceJumpLimit
  std::uint64_t unauthenticated = 0;   // from the peer's address and port, but a wrong session tag
  // The other direction, from the counts the board reports (ENCODER, WHEEL_COMMAND and the
  // DISARM's ACK carry them): of board_expected datagrams the testbed sent that the report
  // covers, the board accepted board_received. Filled in by the bridge; 0 on the board.
  std::uint64_t board_expected = 0;
  std::uint64_t board_received = 0;
  Distribution rtt_s;                  // send of a request to receipt of the datagram acking it
  Distribution jitter_s;               // |rtt(k) - rtt(k-1)| over consecutive round trips
  std::uint64_t deadline_misses = 0;   // filled in by whoever paces (Pacer::missed_deadlines)
  std::uint64_t ticks = 0;             // bridge exchanges
  std::uint64_t stale_ticks = 0;       // exchanges that got no fresh feed datagram in time
  std::uint64_t faults = 0;            // watchdog trips
  bool fault_latched = false;
  double last_stop_latency_s = -1.0;   // last valid feed datagram -> safe stop, -1: never tripped
  double max_stop_latency_s = -1.0;
};

// The stats as flat metrics.json keys, all prefixed "hil_", times in milliseconds (the key says
// so): {"hil_packets_sent", 1234}, {"hil_rtt_median_ms", 0.08}, ... NaN when not measured.
std::vector<std::pair<std::string, double>> flat_metrics(const LinkStats& stats);
// The same as a JSON object body without braces: "\"hil_packets_sent\": 1234,\n..." (no
// trailing comma), NaN written as null, so it can be spliced into metrics.json.
std::string json_fields(const LinkStats& stats, const std::string& indent = "  ");

struct LinkConfig {
  Endpoint peer;                                   // the only source whose datagrams count
  MessageType feed = MessageType::kWheelCommand;   // the datagrams that feed the watchdog
  double timeout_s = 0.05;                         // 5 periods of 10 ms
};

class LinkSupervisor {
 public:
  enum class Verdict {
    kAccepted,
    kMalformed,
    kVersionMismatch,
    kWrongPeer,
    kDuplicate,
    kReordered,
    kSequenceAnomaly,
    kUnauthenticated,
  };

  explicit LinkSupervisor(const LinkConfig& config);

  // Every datagram that arrived. Only kAccepted may be acted on. `authentic`: the caller's check
  // of the session tag (hil/auth.h); false makes a well-formed datagram from the peer
  // kUnauthenticated, counted and dropped before its sequence number is looked at.
  Verdict on_datagram(const Endpoint& from, const Decoded& decoded, double now_s, bool authentic = true);
  // A datagram this side sent (for the counters and for the round-trip time of its answer).
  void on_sent(std::uint32_t sequence, double now_s);
  void on_send_failure() { ++stats_.send_failures; }

  // Advances the watchdog to now_s; returns true when the commands must be zero.
  bool update(double now_s);
  // The instant at which the watchdog trips if nothing is fed (infinite when not armed or
  // already tripped): a caller waiting for a datagram should not wait past it.
  double watchdog_deadline_s() const;

  // The explicit (re-)arm: clears the latch and gives the peer timeout_s to deliver the first
  // feed datagram.
  void arm(double now_s);
  // Forgets the peer's sequence history, so a board that restarted (and counts from 1 again)
  // is heard. Called when an arm handshake starts, before its ACK can arrive.
  void forget_sequence();
  void disarm();

  bool armed() const { return armed_; }
  bool faulted() const { return faulted_; }
  // Commands must be zero: not armed, or the fault is latched.
  bool safe_stop() const { return !armed_ || faulted_; }
  double last_feed_s() const { return last_feed_s_; }

  std::uint64_t version_mismatches() const { return stats_.version_mismatch; }
  void count_tick(bool fresh);
  void set_deadline_misses(std::uint64_t n) { stats_.deadline_misses = n; }
  LinkStats stats() const;
  const LinkConfig& config() const { return config_; }
  // For a board that learns its peer from the first ARM, and takes the ARM's timeout.
  void set_peer(const Endpoint& peer) { config_.peer = peer; }
  void set_timeout_s(double timeout_s) { config_.timeout_s = timeout_s; }

 private:
  Verdict classify_sequence(std::uint32_t sequence);
  void match_ack(std::uint32_t ack_sequence, double now_s);

  LinkConfig config_;
  LinkStats stats_;
  bool armed_ = false;
  bool faulted_ = false;
  double last_feed_s_ = 0.0;

  // Sequence window (as in IPsec anti-replay): newest sequence seen and a bitmap of the 64
  // before it, bit i set when (newest - i) arrived.
  bool have_sequence_ = false;
  std::uint32_t newest_ = 0;
  std::uint64_t seen_ = 0;
  // Malformed datagrams from the peer not yet matched with a gap: each did arrive (its number
  // was unreadable), so the next gap it falls in is not counted as lost for it.
  std::uint64_t unclaimed_malformed_ = 0;

  // Send times of our recent datagrams by sequence, to time the answers that ack them.
  struct Sent {
    std::uint32_t sequence = 0;
    double time_s = 0.0;
    bool pending = false;
  };
  std::array<Sent, 256> sent_{};
  std::vector<double> rtt_samples_;
  std::vector<double> jitter_samples_;
  double previous_rtt_s_ = -1.0;
};

const char* to_string(LinkSupervisor::Verdict verdict);

// The largest sequence step, forwards or backwards, a datagram may take from the newest one
// accepted. A peer sends about 110 datagrams/s (100 answers or readings, 10 heartbeats), so
// 4096 is 37 s of its traffic: longer than any loss the watchdog (at most 10 s) lets a run
// survive, so a real gap is never mistaken for an anomaly. A bigger jump is a sender that is
// not the peer's counter (a stray or forged datagram): it is counted (hil_seq_anomalies) and
// dropped, and never becomes the new baseline that would make every later datagram "late".
inline constexpr std::uint32_t kSequenceJumpLimit = 4096;

}  // namespace trackbench::hil
