// What every transport does with a received sample, in one place: validate it, drop it when it
// belongs to another mission, count the verdict. Pure, so a vendor's listener runs it before
// taking its inbox lock.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/messages.hpp"
#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport {

/// What receipt makes of a sample (receipt() below): every implementation decides the same way.
enum class Receipt { kAccepted, kMalformed, kForeign };

/// Samples received per topic: accepted, or dropped because they failed validation (sizes,
/// finiteness, indices) or belong to another mission (TransportOptions::mission).
struct ReceiveCounters {
  std::uint64_t accepted = 0;
  std::uint64_t malformed = 0;
  std::uint64_t foreign = 0;

  /// Counts one verdict; true when the sample is to be delivered.
  bool count(Receipt r) {
    switch (r) {
      case Receipt::kAccepted:
        ++accepted;
        return true;
      case Receipt::kMalformed:
        ++malformed;
        return false;
      case Receipt::kForeign:
        ++foreign;
        return false;
    }
    return false;
  }
};

/// Validation applied on receipt by every implementation; returns "" when valid, else why not.
std::string validate(const SensingMsg& m);
std::string validate(const ObservationMsg& m);
std::string validate(const BeliefMsg& m);
std::string validate(const ProposalMsg& m);
std::string validate(const CommandMsg& m);
std::string validate(const ActuationMsg& m);
std::string validate(const StatusMsg& m);
std::string validate(const ClockMsg& m);
std::string validate(const HeartbeatMsg& m);

/// validate(m), then the mission filter on the topics the table filters by mission.
template <typename Msg>
Receipt receipt(const Msg& m, const std::optional<std::uint64_t>& mission) {
  if (!validate(m).empty()) return Receipt::kMalformed;
  if constexpr (info(topic_of<Msg>).mission_filtered) {
    if (mission.has_value() && m.mission != *mission) return Receipt::kForeign;
  }
  return Receipt::kAccepted;
}

/// What BeliefMsg::digest carries: value i's IEEE-754 bit pattern w_i goes into lane i mod 4,
/// lane = (lane ^ w_i)·0x9E3779B97F4A7C15 (lanes start at 0x243F6A8885A308D3, 0x13198A2E03707344,
/// 0xA4093822299F31D0, 0x082EFA98EC4E6C89); then z = n, z = (z ^ (lane >> 29) ^
/// lane)·0x9E3779B97F4A7C15 for each lane in order, and splitmix64's finaliser of z. Replicas agree
/// bit for bit or not at all.
std::uint64_t belief_digest(const std::vector<double>& values);

}  // namespace beliefguard::transport
