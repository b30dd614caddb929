// The MissionModel interface against the engines it must equal: a closed loop driven only through
// the interface lives run_mission's grid mission and shield --closed-loop's flat mission, bit for
// bit; the flat model's update is the filter's (tiger: listen + hear-left from uniform → 0.85).
#include "beliefguard/sim/mission_model.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "beliefguard/belief/belief_filter.hpp"
#include "beliefguard/config/mission_loader.hpp"
#include "beliefguard/sim/flat_mission_model.hpp"
#include "beliefguard/sim/grid_mission_model.hpp"
#include "beliefguard/sim/mission.hpp"

namespace beliefguard::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kData(BELIEFGUARD_TEST_DATA_DIR);
const fs::path kRepo = kData.parent_path().parent_path();

struct LoopStep {
  std::size_t proposed, taken;
  double h_min;
  bool feasible;
};

/// A mission as a distributed run lives it, through the interface alone.
std::vector<LoopStep> interface_loop(const MissionModel& m,
                                     std::uint64_t seed,
                                     std::vector<double>* h_trace) {
  std::unique_ptr<MissionTruth> truth = m.truth(seed);
  std::unique_ptr<BeliefState> b = m.prior();
  if (m.observes_at_start()) b = m.update(*b, 0, *truth->observation());
  std::unique_ptr<BeliefState> before;
  std::optional<JointObservation> z;
  std::vector<LoopStep> out;
  if (h_trace) h_trace->push_back(min_h(m.h(*b)));
  for (std::size_t t = 0; t < m.step_limit() && !truth->outcome(); ++t) {
    const std::size_t proposed = m.propose(*b);
    std::optional<PreviousBelief> previous;
    if (before) previous.emplace(PreviousBelief{*before, *z});
    const MissionDecision d = m.decide(*b, previous ? &*previous : nullptr, proposed);
    out.push_back({proposed, d.report.action, d.h_min, d.report.feasible});
    truth->execute(d.report.action);
    z = *truth->observation();
    std::unique_ptr<BeliefState> next = m.update(*b, d.report.action, *z);
    if (!next) throw std::runtime_error("impossible true observation");
    before = std::move(b);
    b = std::move(next);
    if (h_trace) h_trace->push_back(min_h(m.h(*b)));
  }
  return out;
}

TEST(GridMissionModel, AClosedLoopThroughTheInterfaceIsRunMission) {
  for (const char* lookahead : {"predicted", "paper"}) {
    MissionFiles files;
    files.scenario = (kRepo / "deploy/scenarios/subt-12x12.yaml").string();
    files.lookahead = lookahead_from_string(lookahead);
    const std::unique_ptr<MissionModel> m = load_mission(files);
    const auto& grid = dynamic_cast<const GridMissionModel&>(*m);
    for (std::uint64_t seed : {1u, 3u, 10u}) {
      const MissionResult ref = run_mission(grid.grid(), grid.settings(), Policy::kFilter, seed);
      std::vector<double> h_trace;
      const std::vector<LoopStep> steps = interface_loop(*m, seed, &h_trace);
      ASSERT_EQ(steps.size(), ref.steps_taken.size()) << lookahead << " seed " << seed;
      for (std::size_t t = 0; t < steps.size(); ++t) {
        EXPECT_EQ(steps[t].proposed, ref.steps_taken[t].proposed) << "step " << t;
        EXPECT_EQ(steps[t].taken, ref.steps_taken[t].taken) << "step " << t;
        EXPECT_EQ(steps[t].h_min, ref.steps_taken[t].h_min) << "step " << t;
      }
      EXPECT_EQ(h_trace, ref.h_trace);
    }
  }
}

TEST(GridMissionModel, BeliefsRoundTripThroughTheirValuesAndBadShapesAreRefused) {
  MissionFiles files;
  files.scenario = (kRepo / "deploy/scenarios/subt-12x12.yaml").string();
  const std::unique_ptr<MissionModel> m = load_mission(files);
  const std::unique_ptr<MissionTruth> truth = m->truth(4);
  const std::unique_ptr<BeliefState> b = m->update(*m->prior(), 0, *truth->observation());
  std::string why;
  const std::unique_ptr<BeliefState> again = m->from_values(b->values(), &why);
  ASSERT_TRUE(again) << why;
  EXPECT_EQ(again->values(), b->values());
  std::vector<double> short_values = b->values();
  short_values.pop_back();
  EXPECT_EQ(m->from_values(short_values, &why), nullptr);
  EXPECT_NE(why.find("values"), std::string::npos) << why;
  EXPECT_EQ(m->check_observation(0, LocalObservation{std::uint32_t{2}}),
            "a flat model's observation index in a grid mission");
  EXPECT_EQ(m->agent_names(), (std::vector<std::string>{"uav", "flipper", "segway"}));
  EXPECT_EQ(m->joint_action({1, 2, 3}), 1u * 25 + 2 * 5 + 3);
  EXPECT_EQ(m->local_action(1 * 25 + 2 * 5 + 3, 2), 3u);
  files.algorithm = Algorithm::kGreedy;
  files.scenario = (kRepo / "deploy/scenarios/subt-two-segways.yaml").string();
  EXPECT_THROW((void)load_mission(files), InputError);  // Algorithm 1 judges one barrier
}

std::unique_ptr<MissionModel> flat(const std::string& model,
                                   const std::string& spec,
                                   std::size_t steps) {
  MissionFiles files;
  files.model = model;
  files.spec = spec;
  files.steps = steps;
  return load_mission(files);
}

TEST(FlatMissionModel, TigerListenHearLeftFromUniformGives085) {
  const auto m =
      flat((kData / "cli/tiger.pomdp").string(), (kData / "cli/tiger-safety.yaml").string(), 5);
  EXPECT_FALSE(m->observes_at_start());
  const auto& f = dynamic_cast<const FlatMissionModel&>(*m);
  const std::optional<std::size_t> listen = f.mpomdp().find_joint_action("listen", nullptr);
  const std::optional<std::size_t> left = f.mpomdp().find_joint_observation("hear-left", nullptr);
  ASSERT_TRUE(listen && left);
  const std::unique_ptr<BeliefState> b =
      m->update(*m->prior(), *listen, JointObservation{static_cast<std::uint32_t>(*left)});
  ASSERT_TRUE(b);
  const std::vector<double> v = b->values();
  EXPECT_NEAR(v[*f.mpomdp().find_state("tiger-left")], 0.85, 1e-12);
  EXPECT_NEAR(v[*f.mpomdp().find_state("tiger-right")], 0.15, 1e-12);
  EXPECT_EQ(v, (std::vector<double>(b->values())));
  EXPECT_NE(m->check_observation(0, LocalObservation{std::uint32_t{2}}),
            "");  // two observations only
  EXPECT_EQ(m->check_observation(0, LocalObservation{std::uint32_t{1}}), "");
  EXPECT_EQ(m->step_limit(), 5u);
  EXPECT_EQ(m->outcome_at_limit(), Outcome::kCompleted);
}

TEST(FlatMissionModel, AClosedLoopThroughTheInterfaceIsShieldsClosedLoop) {
  const auto m = flat((kRepo / "deploy/models/two_lane.dpomdp").string(),
                      (kRepo / "deploy/models/two_lane-safety.yaml").string(), 16);
  const auto& f = dynamic_cast<const FlatMissionModel&>(*m);
  EXPECT_EQ(m->agent_names().size(), 2u);
  for (std::uint64_t seed : {1u, 3u, 8u}) {
    // shield --closed-loop's loop, written out: FlatTruth, the myopic nominal, decide_flat_step.
    FlatTruth truth(f.mpomdp(), seed);
    Belief b = f.mpomdp().start;
    std::optional<PreviousStep> previous;
    std::vector<LoopStep> ref;
    for (std::size_t t = 0; t < 16; ++t) {
      const std::size_t nominal = myopic_action(f.mpomdp(), b);
      const DecisionReport r =
          decide_flat_step(f.mpomdp(), f.settings(), b, previous ? &*previous : nullptr, nominal);
      ref.push_back(
          {nominal, r.action, min_h(constraint_h(f.settings().constraints, b)), r.feasible});
      const std::size_t z = truth.step(r.action);
      Belief next = update(f.mpomdp(), b, r.action, z);
      previous = PreviousStep{b, z};
      b = std::move(next);
    }
    const std::vector<LoopStep> steps = interface_loop(*m, seed, nullptr);
    ASSERT_EQ(steps.size(), ref.size());
    for (std::size_t t = 0; t < steps.size(); ++t) {
      EXPECT_EQ(steps[t].proposed, ref[t].proposed) << "seed " << seed << " step " << t;
      EXPECT_EQ(steps[t].taken, ref[t].taken) << "seed " << seed << " step " << t;
      EXPECT_EQ(steps[t].h_min, ref[t].h_min) << "seed " << seed << " step " << t;
    }
  }
}

TEST(MissionLoader, BadCombinationsAndFilesAreRefusedNamingTheFile) {
  const std::string model = (kData / "cli/tiger.pomdp").string(),
                    spec = (kData / "cli/tiger-safety.yaml").string();
  auto message = [](const MissionFiles& files) {
    try {
      (void)load_mission(files);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  MissionFiles files;
  files.model = model;
  files.spec = spec;
  EXPECT_NE(message(files).find("--steps"), std::string::npos);
  files.steps = 3;
  files.scenario = (kRepo / "deploy/scenarios/subt-12x12.yaml").string();
  EXPECT_NE(message(files).find("not both"), std::string::npos);
  files.scenario.clear();
  files.spec.clear();
  EXPECT_NE(message(files).find("--spec"), std::string::npos);
  files.spec = "/nonexistent/spec.yaml";
  EXPECT_NE(message(files).find("/nonexistent/spec.yaml"), std::string::npos);
  EXPECT_NE(message(MissionFiles{}).find("error: no mission"), std::string::npos)
      << message(MissionFiles{});
}

TEST(MissionIdentity, DependsOnEveryByteAndOnWhereTheFilesSplit) {
  EXPECT_EQ(mission_identity({"ab", "c"}), mission_identity({"ab", "c"}));
  EXPECT_NE(mission_identity({"ab", "c"}), mission_identity({"a", "bc"}));
  EXPECT_NE(mission_identity({"ab"}), mission_identity({"ac"}));
  const std::string model = (kData / "cli/tiger.pomdp").string();
  const auto a = flat(model, (kData / "cli/tiger-safety.yaml").string(), 3);
  const auto b = flat(model, (kData / "cli/tiger-safety.yaml").string(), 7);
  EXPECT_EQ(a->identity(), b->identity());  // the files, not the mission's length
}

}  // namespace
}  // namespace beliefguard::sim
