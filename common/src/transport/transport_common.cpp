// Receipt validation and the belief digest, shared by every transport.
#include <cmath>
#include <cstring>
#include <optional>

#include "beliefguard/transport/receipt.hpp"

namespace beliefguard::transport {
namespace {

// Bounds a well-formed sample can never exceed (a 256×256 grid, 16 robots): anything larger is
// a corrupt or hostile sample and is dropped before it reaches a service.
constexpr std::size_t kMaxCells = 65536;
constexpr std::size_t kMaxReadings = 4096;
constexpr std::size_t kMaxRobots = 16;
constexpr std::size_t kMaxText = 4096;
constexpr std::size_t kMaxFlatStates = std::size_t{1}
                                       << 20;  // config::kMaxFlatStates: load_mission refuses more

std::string check_stamp(const ros::Time& stamp) {
  return stamp.nanosec >= 1000000000U
             ? "stamp: nanosec " + std::to_string(stamp.nanosec) + " is not below 1e9"
             : std::string();
}

std::string check_readings(const std::vector<std::uint32_t>& cells,
                           const std::vector<std::uint8_t>& positive,
                           const char* what) {
  if (cells.size() != positive.size())
    return std::string(what) + ": " + std::to_string(cells.size()) + " cells but " +
           std::to_string(positive.size()) + " readings";
  if (cells.size() > kMaxReadings)
    return std::string(what) + ": " + std::to_string(cells.size()) + " readings";
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] >= kMaxCells)
      return std::string(what) + ": cell " + std::to_string(cells[i]) + " out of range";
    if (positive[i] > 1)
      return std::string(what) + ": reading " + std::to_string(positive[i]) + " is not 0 or 1";
    if (i > 0 && cells[i] <= cells[i - 1])
      return std::string(what) + ": cells not strictly increasing";
  }
  return {};
}

template <typename M>
std::string check_readings_of(const M& m) {
  if (m.agent >= kMaxRobots) return "agent " + std::to_string(m.agent) + " out of range";
  // Each kind fills its own fields only; the flat observation index is the receiver's to check,
  // against its model.
  if (m.kind == ObservationKind::kFlat) {
    if (m.position_reading != 0 || !m.sample_cells.empty() || !m.sample_positive.empty() ||
        !m.habitability_cells.empty() || !m.habitability_positive.empty())
      return "kind flat (0) with a position reading or cell readings";
  } else if (m.kind == ObservationKind::kGrid) {
    if (m.observation != 0)
      return "kind grid (1) with observation " + std::to_string(m.observation) + " (must be 0)";
  } else {
    return "kind " + std::to_string(static_cast<unsigned>(m.kind)) +
           " is neither flat (0) nor grid (1)";
  }
  if (m.position_reading >= kMaxCells)
    return "position reading " + std::to_string(m.position_reading) + " out of range";
  if (std::string why = check_readings(m.sample_cells, m.sample_positive, "sample"); !why.empty())
    return why;
  return check_readings(m.habitability_cells, m.habitability_positive, "habitability");
}

}  // namespace

namespace {

// The digest of BeliefMsg::digest (receipt.hpp). kCheckRange: also whether every value is in
// [0, 1] (so finite), in the same pass — a reader's receipt check is one read of the values, not
// two; nullopt when one is not.
template <bool kCheckRange>
std::optional<std::uint64_t> digest_of(const std::vector<double>& values) {
  // Four independent lanes, each xor-then-multiply over a value's 64-bit pattern, so the multiplies
  // of neighbouring values overlap (byte-wise FNV-1a over 2025 doubles cost ~4.6 belief updates).
  // The lanes are folded with the count and finished with splitmix64's mixer.
  constexpr std::uint64_t kMultiplier = 0x9E3779B97F4A7C15ULL;
  std::uint64_t lane[4] = {0x243F6A8885A308D3ULL, 0x13198A2E03707344ULL, 0xA4093822299F31D0ULL,
                           0x082EFA98EC4E6C89ULL};
  const std::size_t n = values.size();
  const double* v = values.data();
  bool in_range = true;
  auto bits = [v](std::size_t k) {
    std::uint64_t w = 0;
    std::memcpy(&w, &v[k], sizeof w);
    return w;
  };
  // `!(x >= 0 && x <= 1)` is true for NaN as well; `&=` keeps the loop free of branches.
  auto check = [&](std::size_t k) {
    if constexpr (kCheckRange) in_range &= v[k] >= 0.0 && v[k] <= 1.0;
  };
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (std::size_t k = 0; k < 4; ++k) {
      check(i + k);
      lane[k] = (lane[k] ^ bits(i + k)) * kMultiplier;
    }
  for (std::size_t k = 0; i < n; ++i, ++k) {
    check(i);
    lane[k] = (lane[k] ^ bits(i)) * kMultiplier;
  }
  if (!in_range) return std::nullopt;
  std::uint64_t z = static_cast<std::uint64_t>(n);
  for (std::uint64_t l : lane) z = (z ^ (l >> 29) ^ l) * kMultiplier;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

ros::Time stamp_to_write(const ros::Time& own) {
  return own == ros::Time{} ? ros::wall_clock_now() : own;
}

std::string validate(const SensingMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  return check_readings_of(m);
}
std::string validate(const ObservationMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  return check_readings_of(m);
}

std::string validate(const BeliefMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  // A flat model's belief has no grid shape (cells = robots = 0): one value per state.
  const bool flat = m.cells == 0 && m.robots == 0;
  if (flat) {
    if (m.values.empty() || m.values.size() > kMaxFlatStates)
      return std::to_string(m.values.size()) + " values: a flat belief has 1 to " +
             std::to_string(kMaxFlatStates);
  } else {
    if (m.cells == 0 || m.cells > kMaxCells)
      return "cells " + std::to_string(m.cells) + " out of range";
    if (m.robots == 0 || m.robots > kMaxRobots)
      return "robots " + std::to_string(m.robots) + " out of range";
    const std::size_t expected = (static_cast<std::size_t>(m.robots) + 2) * m.cells;
    if (m.values.size() != expected)
      return std::to_string(m.values.size()) + " values, expected " + std::to_string(expected);
  }
  const std::optional<std::uint64_t> digest = digest_of<true>(m.values);
  if (!digest) return "a value outside [0, 1] or not finite";
  if (*digest != m.digest) return "digest does not match the values";
  return {};
}

std::string validate(const ProposalMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  if (m.source.size() > kMaxText) return "source too long";
  return {};
}

std::string validate(const CommandMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  if (!std::isfinite(m.h) || !std::isfinite(m.margin)) return "h or margin not finite";
  if (m.reason.size() > kMaxText) return "reason too long";
  // Whether each index is an action of the model is the receiver's to check.
  if (m.local_actions.size() > kMaxRobots)
    return std::to_string(m.local_actions.size()) + " local actions, at most " +
           std::to_string(kMaxRobots);
  return {};
}

std::string validate(const ActuationMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  // Whether `action` is one of the agent's actions is the receiver's to check, against its model.
  if (m.agent >= kMaxRobots) return "agent " + std::to_string(m.agent) + " out of range";
  return {};
}

std::string validate(const StatusMsg& m) {
  return m.data.size() > kMaxText ? "status too long" : std::string();
}

const char* to_string(ClockOutcome o) {
  switch (o) {
    case ClockOutcome::kCompleted:
      return "completed";
    case ClockOutcome::kSuccess:
      return "success";
    case ClockOutcome::kFailure:
      return "failure";
    case ClockOutcome::kTimeout:
      return "timeout";
    case ClockOutcome::kAborted:
      return "aborted";
  }
  return "?";
}

std::string validate(const ClockMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  switch (m.event) {
    case ClockEvent::kStep:
      break;
    case ClockEvent::kEnd:
      if (m.outcome > ClockOutcome::kAborted)
        return "outcome " + std::to_string(static_cast<unsigned>(m.outcome)) + " is not 0..4";
      break;
    case ClockEvent::kRefused:
      if (m.process.empty()) return "a refusal naming no process";
      break;
    default:
      return "event " + std::to_string(static_cast<unsigned>(m.event)) + " is not 0..2";
  }
  if (m.process.size() > kMaxText) return "process name too long";
  if (m.agent_incarnations.size() > kMaxRobots)
    return std::to_string(m.agent_incarnations.size()) + " agent incarnations, at most " +
           std::to_string(kMaxRobots);
  return {};
}

std::string validate(const HeartbeatMsg& m) {
  if (std::string why = check_stamp(m.stamp); !why.empty()) return why;
  if (m.process.empty() || m.process.size() > kMaxText)
    return "process name of " + std::to_string(m.process.size()) + " characters";
  if (m.state > HeartbeatState::kAlive)
    return "state " + std::to_string(static_cast<unsigned>(m.state)) + " is not 0 or 1";
  if (m.incarnation == 0) return "incarnation 0";
  return {};
}

namespace {

// Bounds of the views for ROS 2 tools that the project writes (a marker per robot and reason, a
// status per process); larger ones are corrupt or hostile.
constexpr std::size_t kMaxMarkers = 1024;
constexpr std::size_t kMaxMarkerPoints = 4096;
constexpr std::size_t kMaxStatuses = 256;
constexpr std::size_t kMaxKeyValues = 256;

std::string check_time(std::uint32_t nanosec, const char* what) {
  return nanosec >= 1000000000U
             ? std::string(what) + ": nanosec " + std::to_string(nanosec) + " is not below 1e9"
             : std::string();
}

std::string check_text(const std::string& text, const char* what) {
  return text.size() > kMaxText ? std::string(what) + " of " + std::to_string(text.size()) +
                                      " characters, at most " + std::to_string(kMaxText)
                                : std::string();
}

std::string check_header(const ros::Header& h) {
  if (std::string why = check_time(h.stamp.nanosec, "header stamp"); !why.empty()) return why;
  return check_text(h.frame_id, "frame_id");
}

bool finite(const ros::Pose& p) {
  const ros::Point& x = p.position;
  const ros::Quaternion& q = p.orientation;
  return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) && std::isfinite(q.x) &&
         std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}

std::string check_marker(const ros::Marker& m) {
  if (std::string why = check_header(m.header); !why.empty()) return why;
  if (std::string why = check_time(m.lifetime.nanosec, "lifetime"); !why.empty()) return why;
  for (const std::string* text : {&m.ns, &m.text, &m.texture_resource, &m.mesh_resource})
    if (std::string why = check_text(*text, "marker text"); !why.empty()) return why;
  if (m.points.size() > kMaxMarkerPoints || m.colors.size() > kMaxMarkerPoints ||
      m.uv_coordinates.size() > kMaxMarkerPoints)
    return "marker " + std::to_string(m.id) + " with more than " +
           std::to_string(kMaxMarkerPoints) + " points";
  if (m.texture.data.size() > kMaxText || m.mesh_file.data.size() > kMaxText)
    return "marker " + std::to_string(m.id) + " with an embedded texture or mesh";
  if (!finite(m.pose) || !std::isfinite(m.scale.x) || !std::isfinite(m.scale.y) ||
      !std::isfinite(m.scale.z))
    return "marker " + std::to_string(m.id) + " with a non-finite pose or scale";
  for (const ros::Point& p : m.points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return "marker " + std::to_string(m.id) + " with a non-finite point";
  return {};
}

}  // namespace

std::string validate(const OccupancyGridMsg& m) {
  if (std::string why = check_header(m.header); !why.empty()) return why;
  if (std::string why = check_time(m.info.map_load_time.nanosec, "map_load_time"); !why.empty())
    return why;
  const std::uint64_t cells = std::uint64_t{m.info.width} * m.info.height;
  if (cells > kMaxCells)
    return std::to_string(m.info.width) + "×" + std::to_string(m.info.height) + " cells, at most " +
           std::to_string(kMaxCells);
  if (m.data.size() != cells)
    return std::to_string(m.data.size()) + " cells of data for a " + std::to_string(m.info.width) +
           "×" + std::to_string(m.info.height) + " map";
  if (!(m.info.resolution > 0.0F) || !std::isfinite(m.info.resolution))
    return "resolution " + std::to_string(m.info.resolution) + " is not a positive number";
  if (!finite(m.info.origin)) return "a non-finite origin";
  for (const std::int8_t v : m.data)
    if (v < -1 || v > 100) return "cell value " + std::to_string(v) + " is not -1..100";
  return {};
}

std::string validate(const MarkerArrayMsg& m) {
  if (m.markers.size() > kMaxMarkers)
    return std::to_string(m.markers.size()) + " markers, at most " + std::to_string(kMaxMarkers);
  for (const ros::Marker& marker : m.markers)
    if (std::string why = check_marker(marker); !why.empty()) return why;
  return {};
}

std::string validate(const DiagnosticArrayMsg& m) {
  if (std::string why = check_header(m.header); !why.empty()) return why;
  if (m.status.size() > kMaxStatuses)
    return std::to_string(m.status.size()) + " statuses, at most " + std::to_string(kMaxStatuses);
  for (const ros::DiagnosticStatus& s : m.status) {
    if (s.level > ros::DiagnosticStatus::kStale)
      return "level " + std::to_string(s.level) + " is not 0..3";
    for (const std::string* text : {&s.name, &s.message, &s.hardware_id})
      if (std::string why = check_text(*text, "status text"); !why.empty()) return why;
    if (s.values.size() > kMaxKeyValues)
      return std::to_string(s.values.size()) + " values, at most " + std::to_string(kMaxKeyValues);
    for (const ros::KeyValue& kv : s.values)
      if (kv.key.size() + kv.value.size() > kMaxText) return "a value too long";
  }
  return {};
}

std::uint64_t belief_digest(const std::vector<double>& values) { return *digest_of<false>(values); }

}  // namespace beliefguard::transport
