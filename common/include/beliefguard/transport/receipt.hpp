// What every transport does with a received sample, in one place: validate it, drop it when it
// belongs to another mission, count the verdict. Pure, so a vendor's listener runs it before
// taking its inbox lock.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/messages.hpp"
#include "beliefguard/transport/security.hpp"
#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport {

/// What receipt makes of a sample (receipt() below): every implementation decides the same way.
/// kRefused: under DDS Security, the authenticated writer may not say what the sample says (a
/// command not from the arbiter, an observation in another agent's name) or is no identity of the
/// mission.
enum class Receipt { kAccepted, kMalformed, kForeign, kRefused };

/// Samples received per topic: accepted, or dropped because they failed validation (sizes,
/// finiteness, indices), belong to another mission (TransportOptions::mission) or were refused by
/// the sender rules of a secure mission (security.hpp).
struct ReceiveCounters {
  std::uint64_t accepted = 0;
  std::uint64_t malformed = 0;
  std::uint64_t foreign = 0;
  std::uint64_t refused = 0;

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
      case Receipt::kRefused:
        ++refused;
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
std::string validate(const OccupancyGridMsg& m);
std::string validate(const MarkerArrayMsg& m);
std::string validate(const DiagnosticArrayMsg& m);

/// validate(m), then the mission filter on the topics the table filters by mission, then (in a
/// secure mission, `writers` non-null) the sender rules for the authenticated writer `writer`
/// (nullptr: the vendor could not name it).
template <typename Msg>
Receipt receipt(const Msg& m,
                const std::optional<std::uint64_t>& mission,
                const std::map<ParticipantKey, Identity>* writers = nullptr,
                const ParticipantKey* writer = nullptr) {
  if (!validate(m).empty()) return Receipt::kMalformed;
  if constexpr (info(topic_of<Msg>).mission_filtered) {
    if (mission.has_value() && m.mission != *mission) return Receipt::kForeign;
  }
  if (writers != nullptr) {
    if (writer == nullptr) return Receipt::kRefused;
    const auto who = writers->find(*writer);
    if (who == writers->end() || !may_write(who->second, m)) return Receipt::kRefused;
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
