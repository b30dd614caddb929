// libFuzzer target: the validation every transport runs on a received sample (receipt(),
// validate()), over every message type (the ROS 2 views too), with fields drawn from the input.
#include <fuzzer/FuzzedDataProvider.h>

#include "beliefguard/transport/receipt.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace beliefguard::transport;

template <typename T>
std::vector<T> some(FuzzedDataProvider& in) {
  std::vector<T> out(in.ConsumeIntegralInRange<std::size_t>(0, 64));
  for (T& v : out) v = in.ConsumeIntegral<T>();
  return out;
}

ros::Time stamp(FuzzedDataProvider& in) {
  return {in.ConsumeIntegral<std::int32_t>(), in.ConsumeIntegral<std::uint32_t>()};
}

double number(FuzzedDataProvider& in) {
  return in.ConsumeBool() ? in.ConsumeFloatingPointInRange<double>(-100.0, 100.0)
                          : in.ConsumeFloatingPoint<double>();
}

ros::Header header(FuzzedDataProvider& in) { return {stamp(in), in.ConsumeRandomLengthString(16)}; }

ros::Pose pose(FuzzedDataProvider& in) {
  ros::Pose p;
  p.position = {number(in), number(in), number(in)};
  p.orientation = {number(in), number(in), number(in), number(in)};
  return p;
}

OccupancyGridMsg occupancy_grid(FuzzedDataProvider& in) {
  OccupancyGridMsg m;
  m.header = header(in);
  m.info.map_load_time = stamp(in);
  m.info.resolution = in.ConsumeFloatingPoint<float>();
  m.info.width = in.ConsumeIntegralInRange<std::uint32_t>(0, 9);
  m.info.height = in.ConsumeIntegralInRange<std::uint32_t>(0, 9);
  m.info.origin = pose(in);
  m.data = some<std::int8_t>(in);
  return m;
}

MarkerArrayMsg marker_array(FuzzedDataProvider& in) {
  MarkerArrayMsg m;
  m.markers.resize(in.ConsumeIntegralInRange<std::size_t>(0, 4));
  for (ros::Marker& marker : m.markers) {
    marker.header = header(in);
    marker.id = in.ConsumeIntegral<std::int32_t>();
    marker.type = in.ConsumeIntegral<std::int32_t>();
    marker.pose = pose(in);
    marker.scale = {number(in), number(in), number(in)};
    marker.lifetime = {in.ConsumeIntegral<std::int32_t>(), in.ConsumeIntegral<std::uint32_t>()};
    marker.points.resize(in.ConsumeIntegralInRange<std::size_t>(0, 3));
    for (ros::Point& p : marker.points) p = {number(in), number(in), number(in)};
    marker.text = in.ConsumeRandomLengthString(8192);
  }
  return m;
}

DiagnosticArrayMsg diagnostic_array(FuzzedDataProvider& in) {
  DiagnosticArrayMsg m;
  m.header = header(in);
  m.status.resize(in.ConsumeIntegralInRange<std::size_t>(0, 3));
  for (ros::DiagnosticStatus& s : m.status) {
    s.level = in.ConsumeIntegral<std::uint8_t>();
    s.name = in.ConsumeRandomLengthString(64);
    s.message = in.ConsumeRandomLengthString(8192);
    s.values.resize(in.ConsumeIntegralInRange<std::size_t>(0, 3));
    for (ros::KeyValue& kv : s.values)
      kv = {in.ConsumeRandomLengthString(64), in.ConsumeRandomLengthString(4200)};
  }
  return m;
}

template <typename M>
M readings(FuzzedDataProvider& in) {
  M m;
  m.step = in.ConsumeIntegral<std::uint32_t>();
  m.agent = in.ConsumeIntegral<std::uint32_t>();
  m.mission = in.ConsumeIntegral<std::uint64_t>();
  m.kind = static_cast<ObservationKind>(in.ConsumeIntegral<std::uint8_t>());
  m.observation = in.ConsumeIntegral<std::uint32_t>();
  m.position_reading = in.ConsumeIntegral<std::uint32_t>();
  m.sample_cells = some<std::uint32_t>(in);
  m.sample_positive = some<std::uint8_t>(in);
  m.habitability_cells = some<std::uint32_t>(in);
  m.habitability_positive = some<std::uint8_t>(in);
  m.stamp = stamp(in);
  return m;
}

BeliefMsg belief(FuzzedDataProvider& in) {
  BeliefMsg m;
  m.step = in.ConsumeIntegral<std::uint32_t>();
  m.mission = in.ConsumeIntegral<std::uint64_t>();
  m.last_command = in.ConsumeIntegral<std::int32_t>();
  m.replica = in.ConsumeIntegral<std::uint32_t>();
  m.cells = in.ConsumeIntegralInRange<std::uint32_t>(0, 8);
  m.robots = in.ConsumeIntegralInRange<std::uint32_t>(0, 3);
  m.values.resize(in.ConsumeIntegralInRange<std::size_t>(0, 64));
  for (double& v : m.values)
    v = in.ConsumeBool() ? in.ConsumeProbability<double>() : in.ConsumeFloatingPoint<double>();
  m.digest = in.ConsumeBool() ? belief_digest(m.values) : in.ConsumeIntegral<std::uint64_t>();
  m.stamp = stamp(in);
  return m;
}

template <typename Msg>
void judge(const Msg& m, std::optional<std::uint64_t> mission) {
  const std::string why = validate(m);
  beliefguard::fuzz::require_good_message(why);
  const Receipt r = receipt(m, mission);
  beliefguard::fuzz::require((r == Receipt::kMalformed) == !why.empty(), "receipt agrees");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const std::optional<std::uint64_t> mission =
      in.ConsumeBool() ? std::optional(in.ConsumeIntegral<std::uint64_t>()) : std::nullopt;
  switch (in.ConsumeIntegralInRange<int>(0, 11)) {
    case 0:
      judge(readings<SensingMsg>(in), mission);
      break;
    case 1:
      judge(readings<ObservationMsg>(in), mission);
      break;
    case 2:
      judge(belief(in), mission);
      break;
    case 3:
      judge(ProposalMsg{in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint64_t>(),
                        in.ConsumeIntegral<std::uint32_t>(), in.ConsumeRandomLengthString(8192),
                        stamp(in)},
            mission);
      break;
    case 4: {
      CommandMsg m;
      m.step = in.ConsumeIntegral<std::uint32_t>();
      m.mission = in.ConsumeIntegral<std::uint64_t>();
      m.joint_action = in.ConsumeIntegral<std::uint32_t>();
      m.local_actions = some<std::uint32_t>(in);
      m.proposed = in.ConsumeIntegral<std::int32_t>();
      m.h = in.ConsumeFloatingPoint<double>();
      m.margin = in.ConsumeFloatingPoint<double>();
      m.filtered = in.ConsumeBool();
      m.feasible = in.ConsumeBool();
      m.fallback = in.ConsumeBool();
      m.reason = in.ConsumeRandomLengthString(8192);
      m.stamp = stamp(in);
      judge(m, mission);
      break;
    }
    case 5:
      judge(ActuationMsg{in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint64_t>(),
                         in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint32_t>(),
                         in.ConsumeIntegral<std::uint64_t>(), stamp(in)},
            mission);
      break;
    case 6:
      judge(StatusMsg{in.ConsumeRandomLengthString(8192)}, mission);
      break;
    case 7: {
      ClockMsg m;
      m.mission = in.ConsumeIntegral<std::uint64_t>();
      m.event = static_cast<ClockEvent>(in.ConsumeIntegral<std::uint8_t>());
      m.step = in.ConsumeIntegral<std::uint32_t>();
      m.outcome = static_cast<ClockOutcome>(in.ConsumeIntegral<std::uint8_t>());
      m.process = in.ConsumeRandomLengthString(8192);
      m.theirs = in.ConsumeIntegral<std::uint64_t>();
      m.agent_incarnations = some<std::uint64_t>(in);
      m.stamp = stamp(in);
      judge(m, mission);
      break;
    }
    case 9:
      judge(occupancy_grid(in), mission);
      break;
    case 10:
      judge(marker_array(in), mission);
      break;
    case 11:
      judge(diagnostic_array(in), mission);
      break;
    default: {
      HeartbeatMsg m;
      m.mission = in.ConsumeIntegral<std::uint64_t>();
      m.process = in.ConsumeRandomLengthString(8192);
      m.state = static_cast<HeartbeatState>(in.ConsumeIntegral<std::uint8_t>());
      m.incarnation = in.ConsumeIntegral<std::uint64_t>();
      m.stamp = stamp(in);
      judge(m, mission);
      break;
    }
  }
  return 0;
}
