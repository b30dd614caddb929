// run_node answering on the vendor's delivery thread (RunLoopOptions::answer_in_callback) over
// both DDS transports on loopback: answers leave from the delivery thread; a node that publishes on
// a topic it reads (a heartbeat for a heartbeat) does not wait for itself; withdraw and
// resubscribe called in the hook are made later on the loop's thread; an exception or the end met
// in the hook ends the loop at once.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "beliefguard/transport/transport.hpp"
#include "fastdds_in_one_process.hpp"
#include "node.hpp"
#include "transport_factory.hpp"

namespace beliefguard::services {
namespace {

using namespace std::chrono_literals;

transport::TransportOptions options(std::uint32_t domain,
                                    const std::string& vendor,
                                    const std::string& name) {
  transport::TransportOptions o;
  o.domain = domain;
  o.participant_name = name;
  o.qos_file = std::string(BELIEFGUARD_QOS_DIR) + "/" + vendor + ".xml";
  o.loopback = true;
  return o;
}

// Answers proposal t with command t, and each heartbeat of "ping" with one of its own, on the topic
// it reads (on Cyclone DDS, from inside that topic's listener, whose local reader is its own);
// `resubscribe_at` / `withdraw_at`: at that proposal it re-creates its proposal reader / gives up
// its command writer (and answers only its repeat); `throw_at`: its poll throws there; proposal
// "end" finishes it.
class EchoNode final : public Node {
 public:
  struct Script {
    std::optional<std::uint32_t> resubscribe_at;
    std::optional<std::uint32_t> withdraw_at;
    std::optional<std::uint32_t> throw_at;
    bool heartbeats = false;                  // ping sends heartbeats and the node answers them
    std::chrono::milliseconds poll_takes{0};  // every poll sleeps this long first
  };

  EchoNode(transport::Transport& t, Script script) : t_(t), script_(script) {
    t_.subscribe(transport::Topic::kProposal);
    t_.subscribe(transport::Topic::kHeartbeat);
  }

  void poll(Clock::time_point now) override {
    std::this_thread::sleep_for(script_.poll_takes);
    for (const transport::HeartbeatMsg& h : t_.take<transport::HeartbeatMsg>())
      if (h.process == "ping")
        t_.publish(transport::HeartbeatMsg{.mission = 0, .process = "echo", .incarnation = 1});
    for (const transport::ProposalMsg& p : t_.take<transport::ProposalMsg>()) {
      if (p.source == "end") {
        done_ = true;
        return;
      }
      if (p.step == script_.throw_at) throw std::runtime_error("the node's own bug");
      if (p.step == script_.resubscribe_at) t_.resubscribe(transport::Topic::kProposal);
      if (p.step == script_.withdraw_at && !withdrawn_) {
        // No answer with it (a publish would cancel the withdraw): the proposal's repeat gets one.
        t_.withdraw(transport::Topic::kCommand);
        withdrawn_ = true;
        continue;
      }
      transport::CommandMsg c;
      c.step = p.step;
      t_.publish(c);
      progressed(now);
      const std::lock_guard<std::mutex> lock(mutex_);
      answered_on_.emplace(p.step, std::this_thread::get_id());
    }
  }
  bool done() const override { return done_; }

  /// The threads that answered each step (sent again until answered: possibly more than one).
  std::multimap<std::uint32_t, std::thread::id> answered_on() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return answered_on_;
  }

 private:
  transport::Transport& t_;
  Script script_;
  bool done_ = false;
  bool withdrawn_ = false;
  mutable std::mutex mutex_;
  std::multimap<std::uint32_t, std::thread::id> answered_on_;
};

struct LoopResult {
  int code = -1;
  std::string error;  // what run_node threw
  std::chrono::steady_clock::duration took{};
};

class AnswerInCallback : public ::testing::TestWithParam<std::string> {
 protected:
  // Runs the echo node in run_node on a thread of its own and sends proposals 1..`steps` (each
  // again every 50 ms until answered), then "end"; the steps answered.
  std::vector<std::uint32_t> drive(std::uint32_t domain,
                                   EchoNode::Script script,
                                   std::uint32_t steps,
                                   RunLoopOptions loop = {}) {
    echo_transport_ = open_transport(GetParam(), options(domain, GetParam(), "echo"));
    node_ = std::make_unique<EchoNode>(*echo_transport_, script);
    loop.idle_timeout = 20s;
    loop_thread_ = std::thread([this, loop] {
      loop_id_ = std::this_thread::get_id();
      const auto start = std::chrono::steady_clock::now();
      try {
        result_.code = run_node(*node_, *echo_transport_, loop, {}, stop_);
      } catch (const std::exception& e) {
        result_.error = e.what();
      }
      result_.took = std::chrono::steady_clock::now() - start;
      result_done_ = true;
    });
    auto ping = open_transport(GetParam(), options(domain, GetParam(), "ping"));
    ping->subscribe(transport::Topic::kCommand);
    ping->subscribe(transport::Topic::kHeartbeat);
    std::vector<std::uint32_t> answered;
    std::chrono::steady_clock::time_point last_heartbeat{};
    for (std::uint32_t step = 1; step <= steps; ++step) {
      const auto deadline = std::chrono::steady_clock::now() + 10s;
      bool got = false;
      while (!got && std::chrono::steady_clock::now() < deadline && !finished()) {
        // On a period, as real heartbeats: each echo's answer wakes ping, so sent on every wake-up
        // they would make a flood that starves the proposals under a slow build.
        if (script.heartbeats && std::chrono::steady_clock::now() - last_heartbeat >= 50ms) {
          ping->publish(transport::HeartbeatMsg{.mission = 0, .process = "ping", .incarnation = 2});
          last_heartbeat = std::chrono::steady_clock::now();
        }
        ping->publish(transport::ProposalMsg{.step = step, .source = "ping"});
        (void)ping->wait(50ms);
        for (const transport::CommandMsg& c : ping->take<transport::CommandMsg>())
          got = got || c.step == step;
        for (const transport::HeartbeatMsg& h : ping->take<transport::HeartbeatMsg>())
          echo_heartbeats_ += h.process == "echo" ? 1 : 0;
      }
      if (!got) break;
      answered.push_back(step);
    }
    // An answered heartbeat may still be on its way: wait for one (the node still runs).
    const auto heard_by = std::chrono::steady_clock::now() + 10s;
    while (script.heartbeats && echo_heartbeats_ == 0 && !finished() &&
           std::chrono::steady_clock::now() < heard_by) {
      ping->publish(transport::HeartbeatMsg{.mission = 0, .process = "ping", .incarnation = 2});
      (void)ping->wait(50ms);
      for (const transport::HeartbeatMsg& h : ping->take<transport::HeartbeatMsg>())
        echo_heartbeats_ += h.process == "echo" ? 1 : 0;
    }
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!finished() && std::chrono::steady_clock::now() < deadline) {
      ping->publish(transport::ProposalMsg{.step = 0, .source = "end"});
      std::this_thread::sleep_for(50ms);
    }
    stop_ = true;
    loop_thread_.join();
    return answered;
  }

  bool finished() const { return result_done_.load(); }

  void TearDown() override {
    if (loop_thread_.joinable()) {
      stop_ = true;
      loop_thread_.join();
    }
  }

  std::unique_ptr<transport::Transport> echo_transport_;
  std::unique_ptr<EchoNode> node_;
  std::thread loop_thread_;
  std::thread::id loop_id_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> result_done_{false};
  LoopResult result_;
  std::size_t echo_heartbeats_ = 0;  // heard by ping
};

std::vector<std::uint32_t> one_to(std::uint32_t n) {
  std::vector<std::uint32_t> v;
  for (std::uint32_t i = 1; i <= n; ++i) v.push_back(i);
  return v;
}

std::uint32_t domain_of(const std::string& vendor, std::uint32_t k) {
  return (vendor == "fastdds" ? 160 : 170) + k;
}

std::set<std::thread::id> threads_of(const std::multimap<std::uint32_t, std::thread::id>& answers,
                                     std::uint32_t from_step) {
  std::set<std::thread::id> threads;
  for (auto it = answers.lower_bound(from_step); it != answers.end(); ++it)
    threads.insert(it->second);
  return threads;
}

TEST_P(AnswerInCallback, AnswersLeaveFromTheDeliveryThread) {
  RunLoopOptions loop;
  loop.poll_period = 60s;  // the loop's own thread polls at the start, then sleeps
  EXPECT_EQ(drive(domain_of(GetParam(), 0), {}, 30, loop), one_to(30));
  EXPECT_EQ(result_.code, 0) << result_.error;
  // The first steps may meet the start's poll, or a wake-up for a new match while the hook is
  // about to run; after them every answer is the delivery thread's.
  const std::set<std::thread::id> threads = threads_of(node_->answered_on(), 5);
  ASSERT_FALSE(threads.empty());
  EXPECT_EQ(threads.count(loop_id_), 0U) << "an answer waited for the loop's own thread";
}

TEST_P(AnswerInCallback, APublishOnTheTopicOfItsOwnListenerDoesNotWaitForItself) {
  // Cyclone DDS delivers the node's heartbeat to its own reader on the publishing thread, inside
  // that reader's running listener: made there, the publish would wait for itself forever.
  EXPECT_EQ(drive(domain_of(GetParam(), 5),
                  {.resubscribe_at = std::nullopt,
                   .withdraw_at = std::nullopt,
                   .throw_at = std::nullopt,
                   .heartbeats = true},
                  10),
            one_to(10));
  EXPECT_EQ(result_.code, 0) << result_.error;
  EXPECT_GT(echo_heartbeats_, 0U) << "no heartbeat answered from the heartbeat's listener arrived";
}

TEST_P(AnswerInCallback, WithoutItOnlyTheLoopsThreadAnswers) {
  RunLoopOptions loop;
  loop.answer_in_callback = false;
  loop.poll_period = 5ms;
  EXPECT_EQ(drive(domain_of(GetParam(), 1), {}, 10, loop), one_to(10));
  EXPECT_EQ(result_.code, 0) << result_.error;
  EXPECT_EQ(threads_of(node_->answered_on(), 1), std::set<std::thread::id>{loop_id_});
}

TEST_P(AnswerInCallback, ResubscribeAndWithdrawInTheHookAreMadeLater) {
  // Made on the delivery thread they could wait for that very thread; made later, the mission
  // goes on: the new reader matches and the withdrawn writer is re-created by the next publish.
  EXPECT_EQ(
      drive(domain_of(GetParam(), 2),
            {.resubscribe_at = 4, .withdraw_at = 7, .throw_at = std::nullopt, .heartbeats = true},
            12),
      one_to(12));
  EXPECT_EQ(result_.code, 0) << result_.error;
}

TEST_P(AnswerInCallback, ADeferredCallIsMadeSoonEvenWhenTheHookIsAlwaysBusy) {
  // Every poll is slower than the loop's wake-up, so the loop's thread finds the delivery thread
  // inside whenever a deferred call wakes it: it must wait its turn and make the call, not leave
  // the call to the delivery thread (which can only defer it again) or to its next period.
  RunLoopOptions loop;
  loop.poll_period = 60s;
  EXPECT_EQ(drive(domain_of(GetParam(), 6),
                  {.resubscribe_at = 3,
                   .withdraw_at = 5,
                   .throw_at = std::nullopt,
                   .heartbeats = false,  // each answer would wake ping: a flood, not this test
                   .poll_takes = 5ms},
                  8, loop),
            one_to(8));
  EXPECT_EQ(result_.code, 0) << result_.error;
}

TEST_P(AnswerInCallback, AnExceptionInTheHookIsRethrownByTheLoop) {
  EXPECT_EQ(drive(domain_of(GetParam(), 3),
                  {.resubscribe_at = std::nullopt,
                   .withdraw_at = std::nullopt,
                   .throw_at = 3,
                   .heartbeats = false},
                  5),
            one_to(2));
  EXPECT_EQ(result_.error, "the node's own bug");
}

TEST_P(AnswerInCallback, TheEndMetInTheHookEndsTheLoopAtOnce) {
  RunLoopOptions loop;
  loop.poll_period = 60s;  // the loop's own thread would only look again after a minute
  EXPECT_EQ(drive(domain_of(GetParam(), 4), {}, 3, loop), one_to(3));
  EXPECT_EQ(result_.code, 0) << result_.error;
  EXPECT_LT(result_.took, 30s);
}

INSTANTIATE_TEST_SUITE_P(Vendors,
                         AnswerInCallback,
                         ::testing::Values("fastdds", "cyclonedds"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace beliefguard::services
