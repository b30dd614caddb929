// The grid behind the MissionModel interface: every call goes to the functions run_mission uses.
#include "beliefguard/sim/grid_mission_model.hpp"

#include <cassert>
#include <stdexcept>

#include "beliefguard/sim/grid_step.hpp"
#include "beliefguard/sim/grid_truth.hpp"
#include "beliefguard/synthesis/fallback_policy.hpp"

namespace beliefguard::sim {
namespace {

class GridBeliefState final : public BeliefState {
 public:
  explicit GridBeliefState(grid::GridBelief b) : b_(std::move(b)) {}
  std::unique_ptr<BeliefState> clone() const override {
    return std::make_unique<GridBeliefState>(b_);
  }
  std::vector<double> values() const override {
    std::vector<double> out;
    auto append = [&out](const Eigen::VectorXd& v) {
      out.insert(out.end(), v.data(), v.data() + v.size());
    };
    for (const Eigen::VectorXd& p : b_.position) append(p);
    append(b_.habitable);
    append(b_.sample);
    return out;
  }
  const grid::GridBelief& belief() const { return b_; }

 private:
  grid::GridBelief b_;
};

class GridMissionTruth final : public MissionTruth {
 public:
  GridMissionTruth(const grid::GridModel& model, std::uint64_t seed) : truth_(model, seed) {
    sense();
  }
  const std::optional<JointObservation>& observation() const override { return z_; }
  void execute(std::size_t joint_action) override {
    truth_.move(joint_action);
    sense();
  }
  std::optional<Outcome> outcome() const override { return truth_.outcome(); }

 private:
  void sense() {
    const grid::GridObservation z = truth_.sense();
    z_ = JointObservation(z.robots.begin(), z.robots.end());
  }
  GridTruth truth_;
  std::optional<JointObservation> z_;
};

grid::GridObservation grid_observation(const JointObservation& z) {
  grid::GridObservation out;
  for (const LocalObservation& o : z) out.robots.push_back(std::get<grid::RobotObservation>(o));
  return out;
}

std::string check_cells(const grid::GridModel& model,
                        const std::vector<grid::CellReading>& readings,
                        const char* what) {
  for (const grid::CellReading& r : readings) {
    if (r.cell >= model.map().num_cells())
      return std::string(what) + " cell " + std::to_string(r.cell) + " is off the " +
             std::to_string(model.map().num_cells()) + "-cell grid";
    if (model.map().is_wall(r.cell))
      return std::string(what) + " cell " + std::to_string(r.cell) + " is a wall";
  }
  return {};
}

}  // namespace

GridMissionModel::GridMissionModel(grid::GridParams params,
                                   MissionSettings settings,
                                   Algorithm algorithm,
                                   std::uint64_t identity)
    : MissionModel(identity),
      model_(std::move(params)),
      settings_(settings),
      algorithm_(algorithm),
      planner_(model_, settings_.planner) {
  (void)LinearClassK(settings_.alpha0);  // throws std::invalid_argument outside (0, 1)
  (void)FallbackPolicy(settings_.fallback, model_.joint_actions().size());  // throws out of range
  check_search(model_, settings_.search);
  if (algorithm_ == Algorithm::kGreedy && model_.params().carriers().size() > 1)
    throw std::invalid_argument(
        "algorithm greedy needs one carrier (Algorithm 1 judges one barrier); this scenario has " +
        std::to_string(model_.params().carriers().size()) + ": use per-agent or filter");
  for (const grid::RobotSpec& r : model_.params().robots) names_.push_back(r.name);
}

const grid::GridBelief& GridMissionModel::grid_belief(const BeliefState& b) {
  assert(dynamic_cast<const GridBeliefState*>(&b) != nullptr);
  return static_cast<const GridBeliefState&>(b).belief();
}

std::unique_ptr<BeliefState> GridMissionModel::wrap(grid::GridBelief b) {
  return std::make_unique<GridBeliefState>(std::move(b));
}

std::size_t GridMissionModel::local_action(std::size_t joint_action, std::size_t agent) const {
  return static_cast<std::size_t>(model_.move_of(joint_action, agent));
}

std::string GridMissionModel::local_action_name(std::size_t, std::size_t local_action) const {
  return local_action < grid::kNumMoves ? grid::to_string(static_cast<grid::Move>(local_action))
                                        : "?";
}

std::string GridMissionModel::check_observation(std::size_t agent,
                                                const LocalObservation& z) const {
  if (agent >= model_.num_robots())
    return "agent " + std::to_string(agent) + " out of range (" +
           std::to_string(model_.num_robots()) + " robots)";
  const auto* o = std::get_if<grid::RobotObservation>(&z);
  if (!o) return "a flat model's observation index in a grid mission";
  if (o->position_reading >= model_.map().num_cells() || model_.map().is_wall(o->position_reading))
    return "position reading " + std::to_string(o->position_reading) + " is not a free cell";
  if (std::string why = check_cells(model_, o->sample, "sample"); !why.empty()) return why;
  if (std::string why = check_cells(model_, o->habitability, "habitability"); !why.empty())
    return why;
  const grid::RobotSpec& robot = model_.params().robots[agent];
  if (!robot.sample_sensor && !o->sample.empty())
    return "sample readings from a robot without a sample sensor";
  if (!robot.habitability_sensor && !o->habitability.empty())
    return "habitability readings from a robot without a habitability sensor";
  return {};
}

std::unique_ptr<BeliefState> GridMissionModel::prior() const {
  return wrap(model_.initial_belief());
}

std::unique_ptr<BeliefState> GridMissionModel::update(const BeliefState& b,
                                                      std::size_t joint_action,
                                                      const JointObservation& z) const {
  std::optional<grid::GridBelief> next =
      model_.update(grid_belief(b), joint_action, grid_observation(z));
  return next ? wrap(std::move(*next)) : nullptr;
}

std::unique_ptr<BeliefState> GridMissionModel::from_values(const std::vector<double>& values,
                                                           std::string* why) const {
  const std::size_t cells = model_.map().num_cells(), robots = model_.num_robots();
  if (values.size() != (robots + 2) * cells) {
    if (why)
      *why = "belief of " + std::to_string(values.size()) + " values; the scenario's " +
             std::to_string(robots) + " robots on " + std::to_string(cells) + " cells need " +
             std::to_string((robots + 2) * cells);
    return nullptr;
  }
  auto slice = [&values, cells](std::size_t part) {
    return Eigen::Map<const Eigen::VectorXd>(values.data() + part * cells,
                                             static_cast<Eigen::Index>(cells))
        .eval();
  };
  grid::GridBelief b;
  for (std::size_t r = 0; r < robots; ++r) b.position.push_back(slice(r));
  b.habitable = slice(robots);
  b.sample = slice(robots + 1);
  return wrap(std::move(b));
}

std::vector<double> GridMissionModel::h(const BeliefState& b) const {
  return carrier_h(model_, grid_belief(b));
}

std::size_t GridMissionModel::propose(const BeliefState& b) const {
  return planner_.propose(grid_belief(b));
}

MissionDecision GridMissionModel::decide(const BeliefState& b,
                                         const PreviousBelief* previous,
                                         std::optional<std::size_t> proposed) const {
  std::optional<grid::PreviousGridStep> before;
  if (previous)
    before = grid::PreviousGridStep{grid_belief(previous->belief),
                                    grid_observation(previous->observation)};
  GridStepDecision d =
      decide_grid_step(model_, decision_settings(settings_), algorithm_, grid_belief(b),
                       before ? &*before : nullptr, proposed.value_or(0));
  return {std::move(d.report), std::move(d.h), d.h_min};
}

std::optional<std::size_t> GridMissionModel::most_rewarding_unsafe(const BeliefState& b) const {
  return sim::most_rewarding_unsafe(model_, decision_settings(settings_), grid_belief(b));
}

std::unique_ptr<MissionTruth> GridMissionModel::truth(std::uint64_t seed) const {
  return std::make_unique<GridMissionTruth>(model_, seed);
}

std::optional<MapView> GridMissionModel::map_view(const BeliefState& b) const {
  const grid::GridBelief& g = grid_belief(b);
  const grid::GridMap& map = model_.map();
  MapView view;
  view.width = map.width();
  view.height = map.height();
  view.uninhabitable.resize(map.num_cells());
  for (std::size_t c = 0; c < map.num_cells(); ++c)
    view.uninhabitable[c] = map.is_wall(static_cast<grid::Cell>(c))
                                ? 1.0
                                : 1.0 - g.habitable[static_cast<Eigen::Index>(c)];
  for (const Eigen::VectorXd& position : g.position) {
    Eigen::Index most_likely = 0;
    position.maxCoeff(&most_likely);
    const auto cell = static_cast<grid::Cell>(most_likely);
    view.robot_cells.push_back(cell);
    std::vector<std::size_t> aims;
    for (std::size_t m = 0; m < grid::kNumMoves; ++m)
      aims.push_back(map.target(cell, static_cast<grid::Move>(m)));
    view.aims.push_back(std::move(aims));
  }
  return view;
}

}  // namespace beliefguard::sim
