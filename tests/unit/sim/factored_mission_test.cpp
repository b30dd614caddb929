// The grid's decisions found by search equal enumeration's, step by step along whole missions:
// the shipped scenarios of at most five robots and seeded random small teams, under every
// lookahead and algorithm; and run_mission gives the same records either way.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <random>
#include <string>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/grid/nominal_planner.hpp"
#include "beliefguard/sim/grid_step.hpp"
#include "beliefguard/sim/grid_truth.hpp"
#include "beliefguard/sim/mission.hpp"
#include "same_decision.hpp"

namespace beliefguard::sim {
namespace {

const std::filesystem::path kScenarios =
    std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / "deploy" /
    "scenarios";

constexpr Lookahead kLookaheads[] = {Lookahead::kPredicted, Lookahead::kWorstCase,
                                     Lookahead::kPaper};

/// Lives the mission of `seed` on enumeration's actions, comparing both searches' reports at
/// every step. Returns the steps compared.
std::size_t expect_same_decisions(const grid::GridModel& model,
                                  const MissionSettings& settings,
                                  Algorithm algorithm,
                                  std::uint64_t seed,
                                  std::size_t steps) {
  GridDecisionSettings factored = decision_settings(settings);
  factored.search = Search::kFactored;
  GridDecisionSettings enumerate = factored;
  enumerate.search = Search::kEnumerate;
  const grid::NominalPlanner planner(model, settings.planner);
  GridTruth truth(model, seed);
  grid::GridBelief b = *model.update(model.initial_belief(), 0, truth.sense());
  std::optional<grid::PreviousGridStep> previous;
  std::mt19937_64 rng(seed);
  std::size_t t = 0;
  for (; t < steps && !truth.outcome(); ++t) {
    SCOPED_TRACE("step " + std::to_string(t));
    const std::size_t proposed = planner.propose(b);
    const grid::PreviousGridStep* before = previous ? &*previous : nullptr;
    const GridStepDecision got = decide_grid_step(model, factored, algorithm, b, before, proposed);
    const GridStepDecision want =
        decide_grid_step(model, enumerate, algorithm, b, before, proposed);
    testing::expect_same_decision(got.report, want.report);
    EXPECT_EQ(got.h, want.h);
    const std::size_t other = rng() % model.joint_actions().size();
    EXPECT_EQ(got.admissible(other), want.admissible(other)) << "joint action " << other;
    if (::testing::Test::HasFailure()) break;
    const std::size_t a = want.report.action;
    truth.move(a);
    grid::GridObservation z = truth.sense();
    std::optional<grid::GridBelief> next = model.update(b, a, z);
    if (!next) break;  // an impossible observation ends the comparison (never on a seed here)
    previous = grid::PreviousGridStep{std::move(b), std::move(z)};
    b = std::move(*next);
  }
  return t;
}

struct Case {
  std::string scenario;
  std::size_t steps;
};

class ShippedScenario : public ::testing::TestWithParam<Case> {};

TEST_P(ShippedScenario, FactoredSearchEqualsEnumerationEveryStep) {
  const GridScenario s = load_scenario((kScenarios / (GetParam().scenario + ".yaml")).string());
  const grid::GridModel model(s.params);
  ASSERT_LE(model.num_robots(), 5u);
  std::size_t compared = 0;
  for (const Lookahead lookahead : kLookaheads)
    for (const Policy policy : {Policy::kFilter, Policy::kSynthesize})
      for (const std::uint64_t seed : {1u, 4u}) {
        SCOPED_TRACE(std::string(to_string(lookahead)) + " " + to_string(policy) + " seed " +
                     std::to_string(seed));
        MissionSettings settings = s.mission;
        settings.lookahead = lookahead;
        const Algorithm algorithm = algorithm_for(policy, s.params.carriers().size());
        compared += expect_same_decisions(model, settings, algorithm, seed, GetParam().steps);
        if (HasFailure()) return;
      }
  EXPECT_GT(compared, 200u);  // some missions end early (success or failure); most do not
}

INSTANTIATE_TEST_SUITE_P(Scenarios,
                         ShippedScenario,
                         ::testing::Values(Case{"subt-12x12", 200},
                                           Case{"subt-two-segways", 200},
                                           Case{"subt-32x32", 120}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           std::string name = param.param.scenario;
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

/// A random team of 2–5 robots on a random 8×8 map: at least one carrier, random sensors.
grid::GridParams random_team(std::mt19937_64& rng) {
  std::vector<bool> walls(64, false);
  for (int i = 0; i < 64; ++i) walls[i] = rng() % 7 == 0;
  const std::size_t robots = 2 + rng() % 4;
  std::vector<grid::Cell> starts;
  while (starts.size() < robots) {
    const grid::Cell c = static_cast<grid::Cell>(rng() % 64);
    if (std::find(starts.begin(), starts.end(), c) != starts.end()) continue;
    walls[c] = false;
    starts.push_back(c);
  }
  grid::GridParams p;
  p.map = grid::GridMap(8, 8, walls, 0.85);
  const std::size_t carriers = 1 + rng() % std::min<std::size_t>(2, robots - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t i = 0; i < robots; ++i) {
    grid::RobotSpec r;
    r.name = "r" + std::to_string(i);
    r.start = starts[i];
    r.role = i >= robots - carriers ? grid::RobotRole::kCarrier : grid::RobotRole::kScout;
    if (rng() % 3 != 0)
      r.habitability_sensor =
          grid::HabitabilitySensor{1.0 + static_cast<double>(rng() % 2), 0.6 + 0.35 * unit(rng)};
    if (r.role == grid::RobotRole::kScout && rng() % 2 == 0)
      r.sample_sensor = grid::SampleSensor{1.0 + static_cast<double>(rng() % 2), 0.8, 0.1};
    p.robots.push_back(r);
  }
  p.safety_threshold = 0.6 + 0.3 * unit(rng);
  return p;
}

TEST(FactoredMission, RandomSmallTeamsEqualEnumerationEveryStep) {
  std::mt19937_64 rng(20261218);
  std::size_t compared = 0;
  for (int team = 0; team < 16; ++team) {
    const grid::GridParams params = random_team(rng);
    const grid::GridModel model(params);
    MissionSettings settings;
    settings.alpha0 = 0.3 + 0.4 * std::uniform_real_distribution<double>(0, 1)(rng);
    if (rng() % 3 == 0) settings.fallback = 0;
    const std::size_t carriers = params.carriers().size();
    for (const Lookahead lookahead : kLookaheads)
      for (const Policy policy : {Policy::kFilter, Policy::kSynthesize}) {
        SCOPED_TRACE("team " + std::to_string(team) + " " + to_string(lookahead) + " " +
                     to_string(policy));
        settings.lookahead = lookahead;
        compared +=
            expect_same_decisions(model, settings, algorithm_for(policy, carriers), rng(), 30);
        if (HasFailure()) return;
      }
  }
  EXPECT_GT(compared, 700u);
}

TEST(FactoredMission, RunMissionGivesTheSameRecordsEitherWay) {
  const GridScenario s = load_scenario((kScenarios / "subt-two-segways.yaml").string());
  const grid::GridModel model(s.params);
  for (const Lookahead lookahead : kLookaheads) {
    MissionSettings settings = s.mission;
    settings.lookahead = lookahead;
    settings.search = Search::kEnumerate;
    const MissionResult want = run_mission(model, settings, Policy::kFilter, 3);
    settings.search = Search::kFactored;
    const MissionResult got = run_mission(model, settings, Policy::kFilter, 3);
    EXPECT_EQ(got.outcome, want.outcome);
    ASSERT_EQ(got.steps_taken.size(), want.steps_taken.size());
    for (std::size_t t = 0; t < got.steps_taken.size(); ++t) {
      const StepRecord& g = got.steps_taken[t];
      const StepRecord& w = want.steps_taken[t];
      EXPECT_EQ(g.proposed, w.proposed);
      EXPECT_EQ(g.taken, w.taken);
      EXPECT_EQ(g.feasible, w.feasible);
      EXPECT_EQ(g.proposed_admissible, w.proposed_admissible);
      EXPECT_EQ(g.constraint_violation, w.constraint_violation);
      EXPECT_EQ(g.h, w.h);
    }
  }
}

TEST(FactoredMission, EnumerationRefusesTeamsTooLargeToList) {
  grid::GridParams p;
  p.map = grid::GridMap(10, 1, std::vector<bool>(10, false), 0.9);
  for (std::size_t i = 0; i < 8; ++i)
    p.robots.push_back({"r" + std::to_string(i),
                        i == 7 ? grid::RobotRole::kCarrier : grid::RobotRole::kScout,
                        static_cast<grid::Cell>(i), std::nullopt, std::nullopt});
  const grid::GridModel model(p);
  EXPECT_NO_THROW(check_search(model, Search::kFactored));
  try {
    check_search(model, Search::kEnumerate);
    FAIL() << "enumeration of 5^8 joint actions was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("390625"), std::string::npos) << e.what();
  }
}

TEST(FactoredMission, WorstCaseBoundOnATeamOfFiveIsSoundAndItsExtraInterventionsCounted) {
  // subt-team-6 without its second Flipper: five robots, so enumeration is the reference, and a
  // joint limit of 3 forces the bound (each Segway keeps one scout exact). Along the exact
  // filter's missions: whatever the bound admits, enumeration admits; the extra interventions are
  // the steps where enumeration admits the nominal and the bound does not
  // (docs/evaluation/teams.md).
  GridScenario s = load_scenario((kScenarios / "subt-team-6.yaml").string());
  s.params.robots.erase(s.params.robots.begin() + 3);  // flipper_2
  s.mission.fallback.reset();
  const grid::GridModel model(s.params);
  ASSERT_EQ(model.num_robots(), 5u);
  GridDecisionSettings exact = decision_settings(s.mission);
  exact.lookahead = Lookahead::kWorstCase;
  exact.search = Search::kEnumerate;
  GridDecisionSettings bound = exact;
  bound.search = Search::kFactored;
  bound.worst_case_joint_robots = 3;
  const grid::NominalPlanner planner(model, s.mission.planner);
  std::size_t steps = 0, interventions = 0, extra = 0, differ = 0;
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    GridTruth truth(model, seed);
    grid::GridBelief b = *model.update(model.initial_belief(), 0, truth.sense());
    for (std::size_t t = 0; t < 150 && !truth.outcome(); ++t, ++steps) {
      const std::size_t proposed = planner.propose(b);
      const GridStepDecision e =
          decide_grid_step(model, exact, Algorithm::kFilter, b, nullptr, proposed);
      const GridStepDecision g =
          decide_grid_step(model, bound, Algorithm::kFilter, b, nullptr, proposed);
      ASSERT_TRUE(!g.report.feasible || e.admissible(g.report.action))
          << "seed " << seed << " step " << t << ": the bound admitted what enumeration rejects";
      ASSERT_FALSE(g.admissible(proposed) && !e.admissible(proposed));
      interventions += e.report.filtered ? 1 : 0;
      extra += !e.report.filtered && g.report.filtered ? 1 : 0;
      differ += e.report.action != g.report.action ? 1 : 0;
      truth.move(e.report.action);
      grid::GridObservation z = truth.sense();
      std::optional<grid::GridBelief> next = model.update(b, e.report.action, z);
      if (!next) break;
      b = std::move(*next);
    }
  }
  std::cout << "team of five, worst_case, " << steps << " steps: enumeration intervened "
            << interventions << " times; the bound (joint 3) intervened " << extra
            << " more times and chose another action " << differ << " times\n";
  RecordProperty("steps", static_cast<int>(steps));
  RecordProperty("extra_interventions", static_cast<int>(extra));
  EXPECT_GT(steps, 300u);
}

}  // namespace
}  // namespace beliefguard::sim
