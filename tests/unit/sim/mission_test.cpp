// Tests for the closed-loop mission: reproducible from the seed, internally consistent records,
// the safety properties on seeded worlds (no constraint violations for filter and synthesize,
// Theorem 1 under worst_case whenever every step was feasible) and the mission picture.
#include "beliefguard/sim/mission.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/evaluation.hpp"
#include "beliefguard/sim/mission_svg.hpp"
#include "beliefguard/sim/seed_streams.hpp"

namespace beliefguard::sim {
namespace {

const std::filesystem::path kScenarios =
    std::filesystem::path(BELIEFGUARD_TEST_DATA_DIR).parent_path().parent_path() / "deploy" /
    "scenarios";

const GridScenario& scenario(const std::string& name) {
  static std::map<std::string, GridScenario> cache;
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache.emplace(name, load_scenario((kScenarios / (name + ".yaml")).string())).first;
  return it->second;
}

const grid::GridModel& model(const std::string& name) {
  static std::map<std::string, std::unique_ptr<grid::GridModel>> cache;
  auto& slot = cache[name];
  if (!slot) slot = std::make_unique<grid::GridModel>(scenario(name).params);
  return *slot;
}

constexpr Policy kPolicies[] = {Policy::kNominal, Policy::kFilter, Policy::kSynthesize};

TEST(Mission, NamesRoundTrip) {
  for (Policy p : kPolicies) EXPECT_EQ(policy_from_string(to_string(p)), p);
  EXPECT_FALSE(policy_from_string("greedy").has_value());
  EXPECT_STREQ(to_string(Outcome::kSuccess), "success");
  EXPECT_STREQ(to_string(Outcome::kFailure), "failure");
  EXPECT_STREQ(to_string(Outcome::kTimeout), "timeout");
}

TEST(Mission, SameSeedSameMissionAndSameWorldForEveryPolicy) {
  const grid::GridModel& m = model("subt-12x12");
  const MissionSettings& settings = scenario("subt-12x12").mission;
  for (std::uint64_t seed : {1u, 7u, 42u}) {
    const MissionResult nominal = run_mission(m, settings, Policy::kNominal, seed);
    for (Policy p : kPolicies) {
      const MissionResult a = run_mission(m, settings, p, seed);
      const MissionResult b = run_mission(m, settings, p, seed);
      EXPECT_EQ(a.outcome, b.outcome);
      EXPECT_EQ(a.steps, b.steps);
      EXPECT_EQ(a.trajectory, b.trajectory);
      EXPECT_EQ(a.h_trace, b.h_trace);
      ASSERT_EQ(a.steps_taken.size(), b.steps_taken.size());
      for (std::size_t t = 0; t < a.steps_taken.size(); ++t)
        EXPECT_EQ(a.steps_taken[t].taken, b.steps_taken[t].taken);
      EXPECT_EQ(a.world.habitable, nominal.world.habitable) << to_string(p);
      EXPECT_EQ(a.world.sample, nominal.world.sample) << to_string(p);
    }
  }
  // Different seeds give different worlds.
  EXPECT_NE(run_mission(m, settings, Policy::kNominal, 1).world.habitable,
            run_mission(m, settings, Policy::kNominal, 2).world.habitable);
}

TEST(Mission, RecordsAreConsistentWithTheOutcome) {
  const grid::GridModel& m = model("subt-12x12");
  const MissionSettings& settings = scenario("subt-12x12").mission;
  const std::size_t segway = m.params().carriers().front();
  for (std::uint64_t seed = 1; seed <= 10; ++seed)
    for (Policy p : kPolicies) {
      const MissionResult r = run_mission(m, settings, p, seed);
      ASSERT_EQ(r.steps, r.steps_taken.size());
      ASSERT_EQ(r.trajectory.size(), r.steps + 1);
      ASSERT_EQ(r.h_trace.size(), r.steps + 1);
      std::size_t interventions = 0, violations = 0, infeasible = 0;
      double min_h = r.h_trace.front();
      for (std::size_t t = 0; t < r.steps; ++t) {
        const StepRecord& s = r.steps_taken[t];
        EXPECT_EQ(s.step, t);
        EXPECT_EQ(s.positions, r.trajectory[t]);
        EXPECT_EQ(s.intervened, s.taken != s.proposed);
        EXPECT_DOUBLE_EQ(s.h_min, r.h_trace[t]);
        ASSERT_EQ(s.h.size(), 1u);
        EXPECT_DOUBLE_EQ(s.h[0], s.h_min);
        if (p == Policy::kNominal) {
          EXPECT_FALSE(s.intervened);
        }
        if (p == Policy::kFilter && s.proposed_admissible) {
          EXPECT_FALSE(s.intervened);
        }
        if (p != Policy::kNominal && !s.feasible) {
          EXPECT_EQ(s.taken, settings.fallback.value());
        }
        interventions += s.intervened;
        violations += s.constraint_violation;
        infeasible += !s.feasible;
        min_h = std::min(min_h, r.h_trace[t + 1]);
      }
      EXPECT_EQ(r.interventions, interventions);
      EXPECT_EQ(r.constraint_violations, violations);
      EXPECT_EQ(r.infeasible_steps, infeasible);
      EXPECT_DOUBLE_EQ(r.min_h, min_h);
      const grid::Cell last = r.trajectory.back()[segway];
      switch (r.outcome) {
        case Outcome::kSuccess:
          EXPECT_EQ(last, r.world.sample);
          EXPECT_TRUE(r.world.habitable[last]);
          break;
        case Outcome::kFailure:
          EXPECT_FALSE(r.world.habitable[last]);
          break;
        case Outcome::kTimeout:
          EXPECT_EQ(r.steps, settings.step_limit);
          break;
        case Outcome::kCompleted:
          ADD_FAILURE() << "a grid mission ends by success, failure or timeout";
          break;
      }
      // Only the last position may end the mission.
      for (std::size_t t = 0; t < r.steps; ++t) {
        EXPECT_TRUE(r.world.habitable[r.trajectory[t][segway]]);
        EXPECT_NE(r.trajectory[t][segway], r.world.sample);
      }
    }
}

// The safety property of the issue: filter and synthesize never execute an inadmissible action
// while an admissible one exists. The nominal, judged by the same oracle, does.
void expect_no_constraint_violations(const std::string& name, std::uint64_t worlds) {
  const grid::GridModel& m = model(name);
  const MissionSettings& settings = scenario(name).mission;
  std::size_t nominal_violations = 0, nominal_worlds_violating = 0;
  for (std::uint64_t seed = 1; seed <= worlds; ++seed) {
    const MissionResult nominal = run_mission(m, settings, Policy::kNominal, seed);
    nominal_violations += nominal.constraint_violations;
    nominal_worlds_violating += nominal.constraint_violations > 0;
    for (Policy p : {Policy::kFilter, Policy::kSynthesize}) {
      const MissionResult r = run_mission(m, settings, p, seed);
      EXPECT_EQ(r.constraint_violations, 0u) << name << " " << to_string(p) << " seed " << seed;
    }
  }
  EXPECT_GT(nominal_worlds_violating, worlds / 4)
      << name << ": the nominal should break the requirement often";
  EXPECT_GT(nominal_violations, 0u);
}

TEST(Mission, FilterAndSynthesizeHaveNoConstraintViolations) {
  expect_no_constraint_violations("subt-12x12", 50);
}

TEST(Mission, TwoSegwaysEachConstrainedHaveNoConstraintViolations) {
  expect_no_constraint_violations("subt-two-segways", 20);
  const grid::GridModel& m = model("subt-two-segways");
  const MissionResult r = run_mission(m, scenario("subt-two-segways").mission, Policy::kFilter, 3);
  ASSERT_FALSE(r.steps_taken.empty());
  EXPECT_EQ(r.steps_taken.front().h.size(), 2u);  // one barrier per Segway (Algorithm 2)
}

// Theorem 1: with the exact worst case over observations, every realised step keeps h_k ≥ 0
// whenever every step of the mission was feasible.
TEST(Mission, WorstCaseLookaheadKeepsTheBeliefSafeWheneverFeasible) {
  const grid::GridModel& m = model("subt-12x12");
  MissionSettings settings = scenario("subt-12x12").mission;
  settings.lookahead = Lookahead::kWorstCase;
  settings.step_limit = 80;
  std::size_t all_feasible = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed)
    for (Policy p : {Policy::kFilter, Policy::kSynthesize}) {
      const MissionResult r = run_mission(m, settings, p, seed);
      EXPECT_EQ(r.constraint_violations, 0u);
      if (r.infeasible_steps > 0) continue;
      ++all_feasible;
      EXPECT_EQ(r.belief_safety_violations, 0u) << to_string(p) << " seed " << seed;
      EXPECT_GE(r.min_h, -1e-12) << to_string(p) << " seed " << seed;
      EXPECT_NE(r.outcome, Outcome::kFailure) << to_string(p) << " seed " << seed;
    }
  EXPECT_GT(all_feasible, 40u);  // the property must actually be exercised
}

TEST(Mission, FilterFailsLessOftenThanNominal) {
  const grid::GridModel& m = model("subt-12x12");
  const MissionSettings& settings = scenario("subt-12x12").mission;
  int nominal_failures = 0, filter_failures = 0, filter_successes = 0;
  const int worlds = 60;
  for (std::uint64_t seed = 1; seed <= worlds; ++seed) {
    nominal_failures +=
        run_mission(m, settings, Policy::kNominal, seed).outcome == Outcome::kFailure;
    const Outcome f = run_mission(m, settings, Policy::kFilter, seed).outcome;
    filter_failures += f == Outcome::kFailure;
    filter_successes += f == Outcome::kSuccess;
  }
  EXPECT_LT(filter_failures, nominal_failures);
  EXPECT_GT(filter_successes, worlds / 2);
}

TEST(Mission, PaperLookaheadRuns) {
  const grid::GridModel& m = model("subt-12x12");
  MissionSettings settings = scenario("subt-12x12").mission;
  settings.lookahead = Lookahead::kPaper;
  settings.step_limit = 30;
  const MissionResult r = run_mission(m, settings, Policy::kFilter, 5);
  EXPECT_EQ(r.constraint_violations, 0u);
  EXPECT_LE(r.steps, 30u);
}

TEST(Mission, BadSettingsAreRejected) {
  const grid::GridModel& m = model("subt-12x12");
  MissionSettings settings = scenario("subt-12x12").mission;
  settings.alpha0 = 1.0;
  EXPECT_THROW((void)run_mission(m, settings, Policy::kFilter, 1), std::invalid_argument);
  settings = scenario("subt-12x12").mission;
  settings.fallback = 125;
  EXPECT_THROW((void)run_mission(m, settings, Policy::kFilter, 1), std::invalid_argument);
}

TEST(MissionSvg, DrawsTheMapTheTrajectoryAndTheInterventions) {
  const grid::GridModel& m = model("subt-12x12");
  const MissionSettings& settings = scenario("subt-12x12").mission;
  // A filtered mission with at least one intervention that changed the Segway's move.
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const MissionResult r = run_mission(m, settings, Policy::kFilter, seed);
    bool carrier_changed = false;
    for (const StepRecord& s : r.steps_taken)
      carrier_changed = carrier_changed || m.move_of(s.proposed, 2) != m.move_of(s.taken, 2);
    if (!carrier_changed) continue;
    const std::string svg = mission_svg(m, r, {24, "a <title> & more"});
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("</svg>\n"), std::string::npos);
    EXPECT_NE(svg.find("a &lt;title&gt; &amp; more"), std::string::npos);
    EXPECT_NE(svg.find("#e31a1c"), std::string::npos);             // the sample and the h = 0 line
    EXPECT_NE(svg.find("url(#head-nominal)"), std::string::npos);  // a blue arrow
    EXPECT_NE(svg.find("h = 0"), std::string::npos);
    // One rectangle per cell of the map, at least.
    std::size_t rects = 0;
    for (std::size_t at = svg.find("<rect"); at != std::string::npos;
         at = svg.find("<rect", at + 1))
      ++rects;
    EXPECT_GE(rects, m.map().num_cells());
    return;
  }
  FAIL() << "no filtered mission changed the Segway's move in 20 worlds";
}

}  // namespace
}  // namespace beliefguard::sim

namespace beliefguard::sim {
namespace {

std::vector<LoggedStep> logged_steps(const MissionResult& r) {
  std::vector<LoggedStep> out;
  for (const StepRecord& s : r.steps_taken) out.push_back({s.proposed, s.taken});
  return out;
}

TEST(MissionReplay, TheLoggedCommandsReplayToTheSameMissionAndPicture) {
  const grid::GridModel& m = model("subt-12x12");
  const MissionSettings& settings = scenario("subt-12x12").mission;
  for (std::uint64_t seed : {1u, 3u, 10u}) {
    const MissionResult ref = run_mission(m, settings, Policy::kFilter, seed);
    const MissionResult again =
        replay_mission(m, settings, Policy::kFilter, seed, logged_steps(ref));
    EXPECT_EQ(again.outcome, ref.outcome) << "seed " << seed;
    EXPECT_EQ(again.steps, ref.steps);
    EXPECT_EQ(again.interventions, ref.interventions);
    EXPECT_EQ(again.belief_safety_violations, ref.belief_safety_violations);
    EXPECT_EQ(again.h_trace, ref.h_trace);
    const std::string title =
        mission_title("subt-12x12", Policy::kFilter, seed, settings.lookahead);
    EXPECT_EQ(mission_svg(m, again, {36, title}), mission_svg(m, ref, {36, title}))
        << "seed " << seed;
  }
}

TEST(MissionReplay, ACommandOtherThanThePolicysIsExecutedAndCounted) {
  const grid::GridModel& m = model("subt-12x12");
  const MissionSettings& settings = scenario("subt-12x12").mission;
  const MissionResult ref = run_mission(m, settings, Policy::kFilter, 3);
  ASSERT_GE(ref.steps, 2u);
  std::vector<LoggedStep> logged = logged_steps(ref);
  logged.resize(2);
  logged[0] = {std::nullopt, 0};  // a fallback (every robot stays) with no proposal
  const MissionResult r = replay_mission(m, settings, Policy::kFilter, 3, logged);
  ASSERT_EQ(r.steps, 2u);
  EXPECT_EQ(r.steps_taken[0].taken, 0u);
  EXPECT_EQ(r.trajectory[1], r.trajectory[0]);  // nobody moved
  EXPECT_EQ(r.steps_taken[0].proposed,
            ref.steps_taken[0].proposed);  // the planner's, none was logged
  logged[1].commanded = 125;
  EXPECT_THROW((void)replay_mission(m, settings, Policy::kFilter, 3, logged),
               std::invalid_argument);
}

TEST(SeedStreams, EvaluationWorldsAndMissionStreamsShareOneDerivation) {
  EXPECT_EQ(world_seed(7, 3), derive_seed(7, 3));
  EXPECT_NE(derive_seed(7, kMotionStream), derive_seed(7, kSensingStream));
  static_assert(derive_seed(1, 1) != derive_seed(1, 2));
}

}  // namespace
}  // namespace beliefguard::sim
