// Flattening beliefs, converting observations, and checking samples against the grid model.
#include "grid_codec.hpp"

#include <cstdio>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::services {
namespace {

void append(std::vector<double>& out, const Eigen::VectorXd& v) {
  out.insert(out.end(), v.data(), v.data() + v.size());
}

Eigen::VectorXd slice(const std::vector<double>& values, std::size_t offset, std::size_t n) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) v[static_cast<Eigen::Index>(i)] = values[offset + i];
  return v;
}

template <typename Msg>
void fill_readings(Msg& m, const grid::RobotObservation& z) {
  m.position_reading = z.position_reading;
  for (const grid::CellReading& r : z.sample) {
    m.sample_cells.push_back(r.cell);
    m.sample_positive.push_back(r.positive ? 1 : 0);
  }
  for (const grid::CellReading& r : z.habitability) {
    m.habitability_cells.push_back(r.cell);
    m.habitability_positive.push_back(r.positive ? 1 : 0);
  }
}

std::string check_cells(const grid::GridModel& model, const std::vector<std::uint32_t>& cells, const char* what) {
  for (std::uint32_t c : cells) {
    if (c >= model.map().num_cells())
      return std::string(what) + " cell " + std::to_string(c) + " is off the " + std::to_string(model.map().num_cells()) +
             "-cell grid";
    if (model.map().is_wall(c)) return std::string(what) + " cell " + std::to_string(c) + " is a wall";
  }
  return {};
}

}  // namespace

std::vector<double> flatten(const grid::GridBelief& b) {
  std::vector<double> out;
  for (const Eigen::VectorXd& p : b.position) append(out, p);
  append(out, b.habitable);
  append(out, b.sample);
  return out;
}

std::optional<grid::GridBelief> unflatten(const grid::GridModel& model, const transport::BeliefMsg& m, std::string* why) {
  const std::size_t cells = model.map().num_cells();
  const std::size_t robots = model.num_robots();
  if (m.cells != cells || m.robots != robots || m.values.size() != (robots + 2) * cells) {
    if (why)
      *why = "belief of " + std::to_string(m.robots) + " robots on " + std::to_string(m.cells) +
             " cells; the scenario has " + std::to_string(robots) + " on " + std::to_string(cells);
    return std::nullopt;
  }
  grid::GridBelief b;
  for (std::size_t r = 0; r < robots; ++r) b.position.push_back(slice(m.values, r * cells, cells));
  b.habitable = slice(m.values, robots * cells, cells);
  b.sample = slice(m.values, (robots + 1) * cells, cells);
  return b;
}

transport::BeliefMsg make_belief_msg(const grid::GridModel& model,
                                     const grid::GridBelief& b,
                                     std::uint32_t step,
                                     std::int32_t last_command,
                                     std::uint32_t replica) {
  transport::BeliefMsg m;
  m.step = step;
  m.last_command = last_command;
  m.replica = replica;
  m.cells = static_cast<std::uint32_t>(model.map().num_cells());
  m.robots = static_cast<std::uint32_t>(model.num_robots());
  m.values = flatten(b);
  m.digest = transport::belief_digest(m.values);
  return m;
}

transport::SensingMsg to_sensing(std::uint32_t step, std::uint32_t agent, const grid::RobotObservation& z) {
  transport::SensingMsg m;
  m.step = step;
  m.agent = agent;
  fill_readings(m, z);
  return m;
}

transport::ObservationMsg to_observation(const transport::SensingMsg& s) {
  transport::ObservationMsg m;
  m.step = s.step;
  m.agent = s.agent;
  m.position_reading = s.position_reading;
  m.sample_cells = s.sample_cells;
  m.sample_positive = s.sample_positive;
  m.habitability_cells = s.habitability_cells;
  m.habitability_positive = s.habitability_positive;
  return m;
}

grid::RobotObservation to_robot_observation(const transport::ObservationMsg& m) {
  grid::RobotObservation z;
  z.position_reading = m.position_reading;
  for (std::size_t i = 0; i < m.sample_cells.size(); ++i) z.sample.push_back({m.sample_cells[i], m.sample_positive[i] != 0});
  for (std::size_t i = 0; i < m.habitability_cells.size(); ++i)
    z.habitability.push_back({m.habitability_cells[i], m.habitability_positive[i] != 0});
  return z;
}

std::string check_observation(const grid::GridModel& model, const transport::ObservationMsg& m) {
  if (m.agent >= model.num_robots())
    return "agent " + std::to_string(m.agent) + " out of range (" + std::to_string(model.num_robots()) + " robots)";
  if (m.sample_cells.size() != m.sample_positive.size() || m.habitability_cells.size() != m.habitability_positive.size())
    return "cells and readings differ in number";
  if (m.position_reading >= model.map().num_cells() || model.map().is_wall(m.position_reading))
    return "position reading " + std::to_string(m.position_reading) + " is not a free cell";
  if (std::string why = check_cells(model, m.sample_cells, "sample"); !why.empty()) return why;
  if (std::string why = check_cells(model, m.habitability_cells, "habitability"); !why.empty()) return why;
  const grid::RobotSpec& robot = model.params().robots[m.agent];
  if (!robot.sample_sensor && !m.sample_cells.empty()) return "sample readings from a robot without a sample sensor";
  if (!robot.habitability_sensor && !m.habitability_cells.empty())
    return "habitability readings from a robot without a habitability sensor";
  return {};
}

std::optional<std::size_t> robot_index(const grid::GridModel& model, const std::string& name) {
  for (std::size_t i = 0; i < model.num_robots(); ++i)
    if (model.params().robots[i].name == name) return i;
  return std::nullopt;
}

std::size_t compose_joint_action(const std::vector<grid::Move>& moves) {
  std::size_t a = 0;
  for (grid::Move m : moves) a = a * grid::kNumMoves + static_cast<std::size_t>(m);
  return a;
}

std::string hex_digest(std::uint64_t digest) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(digest));
  return buf;
}

}  // namespace beliefguard::services
