// The emulated KRC's round trips (its latency sink, krc_emulator.hpp): every on-time answer's time from the
// measurement's send to the answer's arrival, into storage reserved before the run; and their percentiles.
// Shared by fri-robot-sim and fri-latency.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace coop::fri_sim {

struct RoundTrips {
  std::vector<double> s;  ///< [s]; reserve() before the run: a full vector drops further samples
};

/// KrcEmulator::set_latency_sink(&record_round_trip, &trips)
inline void record_round_trip(void* user, std::size_t, double latency_s) {
  auto* r = static_cast<RoundTrips*>(user);
  if (r->s.size() < r->s.capacity()) r->s.push_back(latency_s);
}

/// The p-quantile (0..1) of sorted samples, nearest rank; 0 when empty.
inline double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  return sorted[std::min(sorted.size() - 1, std::size_t(p * double(sorted.size() - 1) + 0.5))];
}

}  // namespace coop::fri_sim
