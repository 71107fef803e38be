#include "hil/faults.h"

#include <algorithm>
#include <limits>

namespace trackbench::hil {

bool FaultConfig::any() const {
  return loss_fraction > 0.0 || delay_s > 0.0 || jitter_s > 0.0 || duplicate_fraction > 0.0 ||
         reorder_fraction > 0.0 || corrupt_fraction > 0.0 || stall_after_s >= 0.0 ||
         stop_after_s >= 0.0;
}

FaultInjector::FaultInjector(const FaultConfig& config, std::uint64_t seed, double start_s)
    : config_(config), rng_(seed), start_s_(start_s) {}

double FaultInjector::uniform01() {
  // The top 53 bits of one 64-bit draw, scaled by 2^-53: exactly representable, in [0, 1).
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

void FaultInjector::enqueue(const Datagram& d, double release_s) {
  Pending p{release_s, order_++, d};
  // Keep the queue sorted by (release, order): insert after every element not later than it.
  const auto at = std::upper_bound(queue_.begin(), queue_.end(), p, [](const Pending& a, const Pending& b) {
    return a.release_s < b.release_s || (a.release_s == b.release_s && a.order < b.order);
  });
  queue_.insert(at, p);
}

void FaultInjector::submit(const Datagram& datagram, double now_s) {
  ++counts_.submitted;
  const double elapsed = now_s - start_s_;
  if (config_.stop_after_s >= 0.0 && elapsed >= config_.stop_after_s) {
    ++counts_.stopped;
    return;
  }
  if (config_.stall_after_s >= 0.0 && elapsed >= config_.stall_after_s &&
      elapsed < config_.stall_after_s + config_.stall_duration_s) {
    ++counts_.stalled;
    return;
  }
  // Every decision draws in the same order whatever the outcome, so one fault's probability
  // does not shift the random stream of another.
  const bool lose = chance(config_.loss_fraction);
  const double jitter = config_.jitter_s > 0.0 ? uniform01() * config_.jitter_s : 0.0;
  const bool duplicate = chance(config_.duplicate_fraction);
  const bool reorder = chance(config_.reorder_fraction);
  const bool corrupt = chance(config_.corrupt_fraction);
  if (lose) {
    ++counts_.dropped;
    return;
  }
  Datagram d = datagram;
  if (corrupt && d.size > 0) {
    ++counts_.corrupted;
    const auto flips = 1 + static_cast<int>(rng_() % 3);
    for (int i = 0; i < flips; ++i) {
      const auto bit = rng_() % (d.size * 8);
      d.bytes[bit / 8] = static_cast<std::uint8_t>(d.bytes[bit / 8] ^ (1u << (bit % 8)));
    }
  }
  double release = now_s + config_.delay_s + jitter;
  if (reorder) {
    ++counts_.reordered;
    release += config_.reorder_delay_s;
  }
  enqueue(d, release);
  if (duplicate) {
    ++counts_.duplicated;
    enqueue(d, release);
  }
}

std::size_t FaultInjector::take_due(double now_s, std::vector<Datagram>& out) {
  std::size_t n = 0;
  while (n < queue_.size() && queue_[n].release_s <= now_s) {
    out.push_back(queue_[n].datagram);
    ++n;
  }
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(n));
  return n;
}

double FaultInjector::next_release_s() const {
  return queue_.empty() ? std::numeric_limits<double>::infinity() : queue_.front().release_s;
}

}  // namespace trackbench::hil
