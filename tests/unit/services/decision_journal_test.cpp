// DecisionJournal and the resume helpers: the lines read back as written, a log that cannot take a
// line stops the command, and a resume rebuilds the counters, the latch and the commands to resend.
#include "decision_journal.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <variant>

#include "beliefguard/config/scenario.hpp"
#include "mission_codec.hpp"
#include "mission_fixture.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;

struct Fixture {
  GridScenario scenario = load_scenario(testing::repo_path("deploy/scenarios/subt-12x12.yaml"));
  std::unique_ptr<sim::GridMissionModel> model = testing::grid_mission(scenario);
  FallbackPolicy fallback = model->fallback_policy();
};

std::vector<DecisionLogRecord> read_back(const std::string& text) {
  std::istringstream in(text);
  std::vector<DecisionLogRecord> out;
  for (DecisionLogEntry& e : read_decision_log(in, "test")) out.push_back(std::move(e.record));
  return out;
}

StepInput inputs_with_proposal(std::uint32_t joint) {
  StepInput in;
  transport::ProposalMsg p;
  p.joint_action = joint;
  p.source = "planner";
  in.proposal = p;
  transport::BeliefMsg b;
  b.replica = 1;
  b.digest = 0xfeed;
  in.belief = b;
  in.digests = {{1, 0xfeed}, {2, 0xfeed}};
  return in;
}

TEST(DecisionJournal, TheStartLineSaysWhatTheMissionIs) {
  Fixture f;
  const LogStart start = start_line(*f.model, f.fallback, "s.yaml", 7, 5000ms);
  EXPECT_EQ(start.scenario, "s.yaml");
  EXPECT_EQ(start.mission, transport::hex_digest(f.model->identity()));
  EXPECT_EQ(start.model, "grid");
  EXPECT_EQ(start.seed, 7u);
  EXPECT_EQ(start.algorithm, "filter");
  EXPECT_EQ(start.fallback, std::optional<std::uint32_t>(0));  // stay,stay,stay
  EXPECT_EQ(start.step_timeout_ms, std::optional<std::uint64_t>(5000));
  EXPECT_EQ(start.robots, (std::vector<std::string>{"uav", "flipper", "segway"}));
  std::ostringstream out;
  DecisionJournal(*f.model, &out).start(start);
  EXPECT_EQ(read_back(out.str()), std::vector<DecisionLogRecord>{start});
}

TEST(DecisionJournal, DecisionAndFallbackLinesCarryTheStep) {
  Fixture f;
  std::ostringstream out;
  DecisionJournal journal(*f.model, &out);
  BeliefSafetyCount safety;
  safety.judge(0, {0.5}, std::nullopt);
  sim::MissionDecision d;
  d.report.feasible = true;
  d.report.candidates.resize(f.model->num_joint_actions());
  for (std::size_t a = 0; a < d.report.candidates.size(); ++a) d.report.candidates[a].action = a;
  d.report.candidates[3].admissible = false;  // the proposal
  d.report.candidates[0].admissible = false;  // taken although not admissible: a violation
  d.report.candidates[0].margin = -0.25;
  d.report.reason = "why";
  d.h = {0.5};
  d.h_min = 0.5;
  transport::CommandMsg c;
  c.step = 0;
  c.joint_action = 0;
  c.filtered = true;
  journal.decision(c, inputs_with_proposal(3), d, safety);
  c.step = 1;
  c.fallback = true;
  c.reason = "late: the belief of step 1 did not arrive within 5000 ms";
  StepInput none;
  journal.fallback(c, none, FallbackCause::kLate, safety);

  const std::vector<DecisionLogRecord> lines = read_back(out.str());
  ASSERT_EQ(lines.size(), 2u);
  const auto& decided = std::get<LogDecision>(lines[0]);
  EXPECT_EQ(decided.proposed, std::optional<std::uint32_t>(3));
  EXPECT_EQ(decided.source, std::optional<std::string>("planner"));
  EXPECT_EQ(decided.moves, (std::vector<std::string>{"stay", "stay", "stay"}));
  EXPECT_EQ(decided.constraint_violation, std::optional<bool>(true));
  EXPECT_EQ(decided.proposal_admissible, std::optional<bool>(false));
  EXPECT_EQ(decided.margin, std::optional<double>(-0.25));
  EXPECT_EQ(decided.belief_digest, std::optional<std::uint64_t>(0xfeed));
  EXPECT_EQ(decided.digests.size(), 2u);
  EXPECT_EQ(decided.judged_through, std::optional<std::uint32_t>(0));
  const auto& fell_back = std::get<LogDecision>(lines[1]);
  EXPECT_TRUE(fell_back.fallback);
  EXPECT_EQ(fell_back.cause, std::optional<FallbackCause>(FallbackCause::kLate));
  EXPECT_EQ(fell_back.proposed, std::nullopt);
  EXPECT_EQ(fell_back.feasible, std::nullopt);
  EXPECT_EQ(fell_back.reason, c.reason);
}

TEST(DecisionJournal, NothingIsCommandedWithoutItsLine) {
  Fixture f;
  std::ostringstream broken;
  broken.setstate(std::ios::badbit);
  DecisionJournal journal(*f.model, &broken);
  EXPECT_THROW(journal.write(LogResume{1, 1, 1}), std::runtime_error);
  EXPECT_NO_THROW(journal.end(ArbiterSummary{}));  // the mission is over either way
  DecisionJournal off(*f.model, nullptr);
  EXPECT_FALSE(off.enabled());
  EXPECT_NO_THROW(off.write(LogResume{1, 1, 1}));
}

DecisionLogState logged(const Fixture& f, std::size_t steps) {
  DecisionLogState s;
  s.scenario = "s.yaml";
  s.mission = transport::hex_digest(f.model->identity());
  s.seed = 7;
  s.algorithm = "filter";
  s.lookahead = to_string(f.model->lookahead());
  for (std::size_t t = 0; t < steps; ++t) {
    LoggedDecision d;
    d.command.step = static_cast<std::uint32_t>(t);
    d.command.joint_action = 1;
    d.command.proposed = 1;
    s.decisions.push_back(d);
  }
  return s;
}

TEST(DecisionJournal, AResumeRebuildsTheCountersAndTheLatch) {
  Fixture f;
  DecisionLogState s = logged(f, 4);
  s.decisions[1].command.filtered = true;
  s.decisions[1].constraint_violation = true;
  s.decisions[2].command.fallback = true;
  s.decisions[2].command.reason = "late";
  s.decisions[2].cause = FallbackCause::kLate;  // does not latch
  s.decisions[3].command.fallback = true;
  s.decisions[3].command.reason = "inconsistent: replicas disagree";
  s.decisions[3].cause = FallbackCause::kInconsistent;
  s.agents_lost = 2;
  const ArbiterSummary sum = summary_of(s);
  EXPECT_EQ(sum.decisions, 4u);
  EXPECT_EQ(sum.interventions, 1u);
  EXPECT_EQ(sum.constraint_violations, 1u);
  EXPECT_EQ(sum.fallbacks, 2u);
  EXPECT_EQ(sum.agents_lost, 2u);
  const std::optional<LatchedFallback> latch = latch_of(s);
  ASSERT_TRUE(latch);
  EXPECT_EQ(latch->cause, FallbackCause::kInconsistent);
  EXPECT_EQ(latch->reason, "inconsistent: replicas disagree");
  EXPECT_FALSE(latch_of(logged(f, 3)));
}

TEST(DecisionJournal, AResumeRefusesAnotherMissionsLog) {
  Fixture f;
  const LogStart mine = start_line(*f.model, f.fallback, "s.yaml", 7, 5000ms);
  EXPECT_NO_THROW(check_resumable(logged(f, 1), mine));
  DecisionLogState other = logged(f, 1);
  other.seed = 8;
  try {
    check_resumable(other, mine);
    FAIL() << "another seed's log accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "the decision log was written for seed 8, this arbiter has 7: refusing to resume "
                 "from it");
  }
}

TEST(DecisionJournal, AResumeResendsTheLastThousandCommandsStamped) {
  Fixture f;
  const std::vector<transport::CommandMsg> again = commands_to_republish(logged(f, 1200), *f.model);
  ASSERT_EQ(again.size(), 1000u);
  EXPECT_EQ(again.front().step, 200u);
  EXPECT_EQ(again.back().step, 1199u);
  EXPECT_EQ(again.front().mission, f.model->identity());
  EXPECT_EQ(again.front().local_actions, local_actions(*f.model, 1));
}

}  // namespace
}  // namespace beliefguard::services
