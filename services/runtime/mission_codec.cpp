// Converting a mission's values to and from the messages, and checking samples against the model.
#include "mission_codec.hpp"

#include <cstdio>
#include <tuple>
#include <utility>

#include "beliefguard/sim/grid_mission_model.hpp"
#include "beliefguard/transport/transport.hpp"

namespace beliefguard::services {
namespace {

template <typename Msg>
void fill(Msg& m, const sim::LocalObservation& z) {
  if (const auto* index = std::get_if<std::uint32_t>(&z)) {
    m.kind = transport::ObservationKind::kFlat;
    m.observation = *index;
    return;
  }
  const auto& o = std::get<grid::RobotObservation>(z);
  m.kind = transport::ObservationKind::kGrid;
  m.position_reading = o.position_reading;
  for (const grid::CellReading& r : o.sample) {
    m.sample_cells.push_back(r.cell);
    m.sample_positive.push_back(r.positive ? 1 : 0);
  }
  for (const grid::CellReading& r : o.habitability) {
    m.habitability_cells.push_back(r.cell);
    m.habitability_positive.push_back(r.positive ? 1 : 0);
  }
}

// BeliefMsg's grid shape (cells, robots); 0, 0 for a flat model.
std::pair<std::uint32_t, std::uint32_t> belief_shape(const sim::MissionModel& model) {
  const auto* grid = dynamic_cast<const sim::GridMissionModel*>(&model);
  if (!grid) return {0, 0};
  return {static_cast<std::uint32_t>(grid->grid().map().num_cells()),
          static_cast<std::uint32_t>(grid->grid().num_robots())};
}

}  // namespace

transport::SensingMsg to_sensing(const sim::MissionModel& model,
                                 std::uint32_t step,
                                 std::uint32_t agent,
                                 const sim::LocalObservation& z) {
  transport::SensingMsg m;
  m.step = step;
  m.agent = agent;
  m.mission = model.identity();
  fill(m, z);
  return m;
}

transport::ObservationMsg to_observation(const transport::SensingMsg& s) {
  transport::ObservationMsg m;
  m.step = s.step;
  m.agent = s.agent;
  m.mission = s.mission;
  m.kind = s.kind;
  m.observation = s.observation;
  m.position_reading = s.position_reading;
  m.sample_cells = s.sample_cells;
  m.sample_positive = s.sample_positive;
  m.habitability_cells = s.habitability_cells;
  m.habitability_positive = s.habitability_positive;
  return m;
}

std::optional<sim::LocalObservation> local_observation(const sim::MissionModel& model,
                                                       const transport::ObservationMsg& m,
                                                       std::string* why) {
  auto refuse = [why](std::string reason) -> std::optional<sim::LocalObservation> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  const bool flat = model.kind() == sim::ModelKind::kFlat;
  if ((m.kind == transport::ObservationKind::kFlat) != flat)
    return refuse(std::string(flat ? "grid readings" : "a flat observation index") + " in a " +
                  sim::to_string(model.kind()) + " mission");
  sim::LocalObservation z;
  if (flat) {
    z = m.observation;
  } else {
    if (m.sample_cells.size() != m.sample_positive.size() ||
        m.habitability_cells.size() != m.habitability_positive.size())
      return refuse("cells and readings differ in number");
    grid::RobotObservation o;
    o.position_reading = m.position_reading;
    for (std::size_t i = 0; i < m.sample_cells.size(); ++i)
      o.sample.push_back({m.sample_cells[i], m.sample_positive[i] != 0});
    for (std::size_t i = 0; i < m.habitability_cells.size(); ++i)
      o.habitability.push_back({m.habitability_cells[i], m.habitability_positive[i] != 0});
    z = std::move(o);
  }
  if (std::string reason = model.check_observation(m.agent, z); !reason.empty())
    return refuse(std::move(reason));
  return z;
}

transport::BeliefMsg make_belief_msg(const sim::MissionModel& model,
                                     const sim::BeliefState& b,
                                     std::uint32_t step,
                                     std::int32_t last_command,
                                     std::uint32_t replica) {
  transport::BeliefMsg m;
  m.step = step;
  m.mission = model.identity();
  m.last_command = last_command;
  m.replica = replica;
  std::tie(m.cells, m.robots) = belief_shape(model);
  m.values = b.values();
  m.digest = transport::belief_digest(m.values);
  return m;
}

std::unique_ptr<sim::BeliefState> belief_of(const sim::MissionModel& model,
                                            const transport::BeliefMsg& m,
                                            std::string* why) {
  const auto [cells, robots] = belief_shape(model);
  if (m.cells != cells || m.robots != robots) {
    if (why)
      *why = "belief of " + std::to_string(m.robots) + " robots on " + std::to_string(m.cells) +
             " cells; the " + sim::to_string(model.kind()) + " mission has " +
             std::to_string(robots) + " on " + std::to_string(cells);
    return nullptr;
  }
  return model.from_values(m.values, why);
}

std::vector<std::uint32_t> local_actions(const sim::MissionModel& model, std::size_t joint_action) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < model.num_agents(); ++i)
    out.push_back(static_cast<std::uint32_t>(model.local_action(joint_action, i)));
  return out;
}

}  // namespace beliefguard::services
