// Seeded fault injection on a send path: loss, delay and jitter, duplication, reordering,
// corruption (bit flips), and a stall or a stop after some time. Pure logic with injected
// time: submit() the datagrams to send, take_due() the ones whose release time has come.
//
// Determinism: one std::mt19937_64 seeded by the caller, and the distributions written out
// here (the standard's distributions may differ between library implementations). The same
// seed and the same sequence of submit() calls give the same faults on every platform.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "hil/protocol.h"

namespace trackbench::hil {

struct FaultConfig {
  double loss_fraction = 0.0;       // [0, 1] probability a datagram is dropped
  double delay_s = 0.0;             // fixed extra latency [s]
  double jitter_s = 0.0;            // extra latency uniform in [0, jitter_s] [s]
  double duplicate_fraction = 0.0;  // probability a datagram is sent twice
  double reorder_fraction = 0.0;    // probability a datagram is held back by reorder_delay_s
  double reorder_delay_s = 0.015;   // long enough for the next 10 ms datagram to overtake it
  double corrupt_fraction = 0.0;    // probability of 1 to 3 bit flips
  double stall_after_s = -1.0;      // < 0: never. From then on for stall_duration_s, drop all
  double stall_duration_s = 0.5;
  double stop_after_s = -1.0;       // < 0: never. From then on drop everything, for good
  bool any() const;
};

struct FaultCounts {
  std::uint64_t submitted = 0, dropped = 0, duplicated = 0, reordered = 0, corrupted = 0,
                stalled = 0, stopped = 0;
};

class FaultInjector {
 public:
  // start_s: the time (on the caller's clock) that stall_after_s and stop_after_s count from.
  FaultInjector(const FaultConfig& config, std::uint64_t seed, double start_s);

  void submit(const Datagram& datagram, double now_s);
  // Moves the datagrams due at or before now_s into `out` (in release order, ties in submit
  // order); returns how many.
  std::size_t take_due(double now_s, std::vector<Datagram>& out);
  // Earliest pending release time; +infinity when nothing is pending.
  double next_release_s() const;
  std::size_t pending() const { return queue_.size(); }
  const FaultCounts& counts() const { return counts_; }

  // Deterministic draws, public for the tests.
  double uniform01();  // [0, 1) with 53 random bits
  bool chance(double p) { return p > 0.0 && uniform01() < p; }

 private:
  struct Pending {
    double release_s;
    std::uint64_t order;
    Datagram datagram;
  };
  void enqueue(const Datagram& d, double release_s);

  FaultConfig config_;
  std::mt19937_64 rng_;
  double start_s_;
  std::vector<Pending> queue_;  // small (a few datagrams in flight): a sorted vector is enough
  std::uint64_t order_ = 0;
  FaultCounts counts_;
};

}  // namespace trackbench::hil
