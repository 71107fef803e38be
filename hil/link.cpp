#include "hil/link.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

namespace trackbench::hil {

namespace {

// Bounds the memory of a long run: 2^20 samples is three hours at 100 Hz; past that the
// percentiles describe the first three hours, which the count makes visible.
constexpr std::size_t kMaxSamples = std::size_t{1} << 20;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The sequence of the datagram a received one answers, if its type carries one.
std::optional<std::uint32_t> ack_of(const Payload& p) {
  if (const auto* c = std::get_if<WheelCommandMessage>(&p)) return c->ack_sequence;
  if (const auto* e = std::get_if<EncoderMessage>(&p)) return e->ack_sequence;
  if (const auto* a = std::get_if<AckMessage>(&p)) return a->acked_sequence;
  return std::nullopt;
}

}  // namespace

Distribution summarize(std::vector<double> samples) {
  Distribution d;
  d.count = samples.size();
  if (samples.empty()) {
    d.median = d.p99 = d.max = kNaN;
    return d;
  }
  std::sort(samples.begin(), samples.end());
  const auto rank = [&](double q) {
    // Nearest rank: the smallest sample with at least q of the samples at or below it.
    const auto n = static_cast<double>(samples.size());
    auto k = static_cast<std::size_t>(std::ceil(q * n));
    if (k < 1) k = 1;
    return samples[std::min(k, samples.size()) - 1];
  };
  d.median = rank(0.5);
  d.p99 = rank(0.99);
  d.max = samples.back();
  return d;
}

std::vector<std::pair<std::string, double>> flat_metrics(const LinkStats& s) {
  const auto ms = [](double seconds) { return seconds * 1e3; };
  const auto count = [](std::uint64_t n) { return static_cast<double>(n); };
  const auto latency = [&](double seconds) { return seconds < 0.0 ? kNaN : ms(seconds); };
  return {
      {"hil_packets_sent", count(s.packets_sent)},
      {"hil_send_failures", count(s.send_failures)},
      {"hil_packets_received", count(s.packets_received)},
      {"hil_packets_accepted", count(s.packets_accepted)},
      {"hil_packets_lost", count(s.lost)},
      {"hil_packets_duplicated", count(s.duplicated)},
      {"hil_packets_reordered", count(s.reordered)},
      {"hil_packets_malformed", count(s.malformed)},
      {"hil_version_mismatch", count(s.version_mismatch)},
      {"hil_packets_wrong_peer", count(s.wrong_peer)},
      {"hil_seq_anomalies", count(s.seq_anomalies)},
      {"hil_packets_unauthenticated", count(s.unauthenticated)},
      {"hil_board_received", count(s.board_received)},
      {"hil_commands_lost_on_board",
       count(s.board_expected > s.board_received ? s.board_expected - s.board_received : 0)},
      {"hil_board_loss_pct",
       s.board_expected > 0
           ? 100.0 * count(s.board_expected > s.board_received ? s.board_expected - s.board_received : 0) /
                 count(s.board_expected)
           : 0.0},
      {"hil_rtt_count", count(s.rtt_s.count)},
      {"hil_rtt_median_ms", ms(s.rtt_s.median)},
      {"hil_rtt_p99_ms", ms(s.rtt_s.p99)},
      {"hil_rtt_max_ms", ms(s.rtt_s.max)},
      {"hil_jitter_median_ms", ms(s.jitter_s.median)},
      {"hil_jitter_p99_ms", ms(s.jitter_s.p99)},
      {"hil_jitter_max_ms", ms(s.jitter_s.max)},
      {"hil_deadline_misses", count(s.deadline_misses)},
      {"hil_ticks", count(s.ticks)},
      {"hil_stale_ticks", count(s.stale_ticks)},
      {"hil_faults", count(s.faults)},
      {"hil_fault_latched", s.fault_latched ? 1.0 : 0.0},
      {"hil_stop_latency_last_ms", latency(s.last_stop_latency_s)},
      {"hil_stop_latency_max_ms", latency(s.max_stop_latency_s)},
  };
}

std::string json_fields(const LinkStats& stats, const std::string& indent) {
  std::ostringstream out;
  out << std::setprecision(9);
  bool first = true;
  for (const auto& [key, value] : flat_metrics(stats)) {
    if (!first) out << ",\n";
    first = false;
    out << indent << '"' << key << "\": ";
    if (std::isfinite(value))
      out << value;
    else
      out << "null";  // JSON has no NaN
  }
  return out.str();
}

const char* to_string(LinkSupervisor::Verdict v) {
  switch (v) {
    case LinkSupervisor::Verdict::kAccepted: return "accepted";
    case LinkSupervisor::Verdict::kMalformed: return "malformed";
    case LinkSupervisor::Verdict::kVersionMismatch: return "version mismatch";
    case LinkSupervisor::Verdict::kWrongPeer: return "wrong peer";
    case LinkSupervisor::Verdict::kDuplicate: return "duplicate";
    case LinkSupervisor::Verdict::kReordered: return "reordered";
    case LinkSupervisor::Verdict::kSequenceAnomaly: return "sequence anomaly";
    case LinkSupervisor::Verdict::kUnauthenticated: return "unauthenticated";
  }
  return "?";
}

LinkSupervisor::LinkSupervisor(const LinkConfig& config) : config_(config) {}

LinkSupervisor::Verdict LinkSupervisor::classify_sequence(std::uint32_t seq) {
  if (!have_sequence_) {
    have_sequence_ = true;
    newest_ = seq;
    seen_ = 1;
    return Verdict::kAccepted;
  }
  // Serial-number arithmetic (RFC 1982): correct across the 2^32 wrap.
  const auto ahead = static_cast<std::int32_t>(seq - newest_);
  constexpr auto kLimit = static_cast<std::int32_t>(kSequenceJumpLimit);
  if (ahead > kLimit || ahead < -kLimit) {
    ++stats_.seq_anomalies;  // not the peer's counter: the baseline stays where it was
    return Verdict::kSequenceAnomaly;
  }
  if (ahead > 0) {
    const auto step = static_cast<std::uint32_t>(ahead);
    // The ones skipped, until (if ever) they turn up late; a malformed datagram that arrived in
    // the meantime was one of them.
    const std::uint64_t absorbed = std::min<std::uint64_t>(step - 1, unclaimed_malformed_);
    unclaimed_malformed_ -= absorbed;
    stats_.lost += step - 1 - absorbed;
    seen_ = step >= 64 ? 0 : seen_ << step;
    seen_ |= 1;
    newest_ = seq;
    return Verdict::kAccepted;
  }
  if (ahead == 0) {
    ++stats_.duplicated;
    return Verdict::kDuplicate;
  }
  const auto behind = static_cast<std::uint32_t>(-static_cast<std::int64_t>(ahead));
  if (behind < 64) {
    const std::uint64_t bit = std::uint64_t{1} << behind;
    if (seen_ & bit) {
      ++stats_.duplicated;
      return Verdict::kDuplicate;
    }
    seen_ |= bit;
    // It was counted lost when the gap opened; it arrived after all, only too late to use.
    if (stats_.lost > 0) --stats_.lost;
  }
  ++stats_.reordered;
  return Verdict::kReordered;
}

void LinkSupervisor::match_ack(std::uint32_t ack, double now_s) {
  Sent& s = sent_[ack % sent_.size()];
  if (!s.pending || s.sequence != ack) return;
  s.pending = false;  // a second answer to the same request is not a second round trip
  const double rtt = now_s - s.time_s;
  if (rtt < 0.0) return;
  if (rtt_samples_.size() < kMaxSamples) rtt_samples_.push_back(rtt);
  if (previous_rtt_s_ >= 0.0 && jitter_samples_.size() < kMaxSamples)
    jitter_samples_.push_back(std::abs(rtt - previous_rtt_s_));
  previous_rtt_s_ = rtt;
}

LinkSupervisor::Verdict LinkSupervisor::on_datagram(const Endpoint& from, const Decoded& d,
                                                    double now_s, bool authentic) {
  ++stats_.packets_received;
  // The sender first: another process's datagram is dropped unread, whatever version or
  // sequence number it claims, so it cannot abort an arm or move the sequence window.
  if (from != config_.peer) {
    ++stats_.wrong_peer;
    return Verdict::kWrongPeer;
  }
  if (!d.ok()) {
    ++stats_.malformed;
    // It arrived, so the gap it leaves in the peer's numbering is not a loss. Bounded by the
    // window: a burst of garbage cannot hide more losses than a window's worth.
    if (unclaimed_malformed_ < kSequenceJumpLimit) ++unclaimed_malformed_;
    if (d.status == DecodeStatus::kBadVersion) {
      ++stats_.version_mismatch;
      stats_.peer_version = d.peer_version;
      return Verdict::kVersionMismatch;
    }
    return Verdict::kMalformed;
  }
  // A forged datagram (a raw socket can fake the peer's address and port) must not move the
  // sequence window either.
  if (!authentic) {
    ++stats_.unauthenticated;
    return Verdict::kUnauthenticated;
  }
  const Verdict v = classify_sequence(d.message.header.sequence);
  if (v != Verdict::kAccepted) return v;
  ++stats_.packets_accepted;
  if (const auto ack = ack_of(d.message.payload)) match_ack(*ack, now_s);
  if (d.message.header.type == config_.feed && armed_ && !faulted_) last_feed_s_ = now_s;
  return v;
}

void LinkSupervisor::on_sent(std::uint32_t sequence, double now_s) {
  ++stats_.packets_sent;
  sent_[sequence % sent_.size()] = Sent{sequence, now_s, true};
}

bool LinkSupervisor::update(double now_s) {
  if (armed_ && !faulted_ && now_s >= last_feed_s_ + config_.timeout_s) {
    faulted_ = true;
    ++stats_.faults;
    stats_.last_stop_latency_s = now_s - last_feed_s_;
    stats_.max_stop_latency_s = std::max(stats_.max_stop_latency_s, stats_.last_stop_latency_s);
  }
  return safe_stop();
}

double LinkSupervisor::watchdog_deadline_s() const {
  if (!armed_ || faulted_) return std::numeric_limits<double>::infinity();
  return last_feed_s_ + config_.timeout_s;
}

void LinkSupervisor::arm(double now_s) {
  armed_ = true;
  faulted_ = false;
  last_feed_s_ = now_s;
}

void LinkSupervisor::forget_sequence() {
  have_sequence_ = false;
  seen_ = 0;
  unclaimed_malformed_ = 0;
}

void LinkSupervisor::disarm() { armed_ = false; }

void LinkSupervisor::count_tick(bool fresh) {
  ++stats_.ticks;
  if (!fresh) ++stats_.stale_ticks;
}

LinkStats LinkSupervisor::stats() const {
  LinkStats s = stats_;
  s.rtt_s = summarize(rtt_samples_);
  s.jitter_s = summarize(jitter_samples_);
  s.fault_latched = faulted_;
  return s;
}

}  // namespace trackbench::hil
