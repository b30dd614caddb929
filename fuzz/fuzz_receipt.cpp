// libFuzzer target: the validation every transport runs on a received sample (receipt(),
// validate()), over every message type, with fields drawn from the input.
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
  switch (in.ConsumeIntegralInRange<int>(0, 8)) {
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
                        in.ConsumeIntegral<std::uint32_t>(), in.ConsumeRandomLengthString(8192)},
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
      judge(m, mission);
      break;
    }
    case 5:
      judge(ActuationMsg{in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint64_t>(),
                         in.ConsumeIntegral<std::uint32_t>(), in.ConsumeIntegral<std::uint32_t>(),
                         in.ConsumeIntegral<std::uint64_t>()},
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
      judge(m, mission);
      break;
    }
    default: {
      HeartbeatMsg m;
      m.mission = in.ConsumeIntegral<std::uint64_t>();
      m.process = in.ConsumeRandomLengthString(8192);
      m.state = static_cast<HeartbeatState>(in.ConsumeIntegral<std::uint8_t>());
      m.incarnation = in.ConsumeIntegral<std::uint64_t>();
      judge(m, mission);
      break;
    }
  }
  return 0;
}
