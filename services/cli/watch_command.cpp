// The digest watcher: status samples in, one line per divergence and a summary out.
#include "watch_command.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <variant>

#include "beliefguard/transport/ros_names.hpp"
#include "beliefguard/transport/status_line.hpp"
#include "commands.hpp"
#include "keyring.hpp"
#include "status.hpp"
#include "transport_factory.hpp"

namespace beliefguard::cli {
namespace {
using Clock = std::chrono::steady_clock;
using nlohmann::ordered_json;

/// Two replicas' different digests for one step.
struct Divergence {
  std::uint32_t step = 0;
  std::uint32_t first_replica = 0, second_replica = 0;
  std::uint64_t first_digest = 0, second_digest = 0;
};

/// Every replica's digest of every step heard so far.
class DigestTally {
 public:
  /// The divergence this report reveals, when it is the first at its step.
  std::optional<Divergence> add(const transport::BeliefDigest& d) {
    ++reports_;
    auto& at = digests_[d.step];
    at[d.replica] = d.digest;
    if (diverged_.count(d.step)) return std::nullopt;
    for (const auto& [other, digest] : at) {
      if (digest == d.digest) continue;
      diverged_.insert(d.step);
      return Divergence{d.step, other, d.replica, digest, d.digest};
    }
    return std::nullopt;
  }
  std::uint64_t reports() const { return reports_; }
  std::uint64_t divergences() const { return diverged_.size(); }
  std::uint64_t steps() const { return digests_.size(); }
  std::uint64_t replicas() const {
    std::set<std::uint32_t> seen;
    for (const auto& [step, at] : digests_)
      for (const auto& [replica, digest] : at) seen.insert(replica);
    return seen.size();
  }
  /// Steps two or more replicas published a digest of.
  std::uint64_t steps_compared() const {
    return static_cast<std::uint64_t>(std::count_if(
        digests_.begin(), digests_.end(), [](const auto& step) { return step.second.size() > 1; }));
  }

 private:
  std::map<std::uint32_t, std::map<std::uint32_t, std::uint64_t>> digests_;  // step → replica →
  std::set<std::uint32_t> diverged_;
  std::uint64_t reports_ = 0;
};

void print_divergence(const Divergence& d, bool json, std::ostream& out) {
  const std::string first = transport::hex_digest(d.first_digest);
  const std::string second = transport::hex_digest(d.second_digest);
  if (json)
    out << ordered_json{{"event", "divergence"},
                        {"step", d.step},
                        {"replicas",
                         {{std::to_string(d.first_replica), first},
                          {std::to_string(d.second_replica), second}}}}
               .dump()
        << '\n';
  else
    out << "DIVERGENCE at step " << d.step << ": replica " << d.first_replica << " published "
        << first << ", replica " << d.second_replica << " published " << second << '\n';
  out.flush();
}

void print_summary(const DigestTally& tally,
                   const std::string& outcome,
                   bool json,
                   std::ostream& out) {
  if (json) {
    out << ordered_json{{"event", "summary"},
                        {"steps", tally.steps()},
                        {"steps_compared", tally.steps_compared()},
                        {"replicas", tally.replicas()},
                        {"digest_reports", tally.reports()},
                        {"divergences", tally.divergences()},
                        {"outcome", outcome.empty() ? ordered_json() : ordered_json(outcome)}}
               .dump()
        << '\n';
    return;
  }
  out << "watched " << tally.steps() << " steps from " << tally.replicas() << " replicas ("
      << tally.steps_compared() << " steps published by two or more): "
      << (tally.divergences() == 0 ? std::string("replicas agree")
                                   : std::to_string(tally.divergences()) + " divergent steps")
      << (outcome.empty() ? std::string() : "; mission ended: " + outcome) << '\n';
}

/// The watcher's participant: status and clock readers on the mission's domain.
std::unique_ptr<transport::Transport> open_watch_transport(const WatchOptions& o,
                                                           std::ostream& err) {
  const std::vector<std::string> vendors = services::vendor_names();
  if (std::find(vendors.begin(), vendors.end(), o.dds) == vendors.end()) {
    err << "beliefguard watch: --dds " << o.dds << ": expected " << services::one_of(vendors)
        << "\n";
    return nullptr;
  }
  transport::TransportOptions t;
  t.domain = o.domain;
  t.participant_name = "beliefguard-watch";
  t.loopback = o.loopback;
  t.ros_namespace = transport::normalized_namespace(o.ros_namespace);
  t.qos_file = o.qos;
  if (t.qos_file.empty()) {
    const std::filesystem::path shipped =
        std::filesystem::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "qos" / (o.dds + ".xml");
    if (std::filesystem::exists(shipped)) t.qos_file = shipped.string();
  }
  std::unique_ptr<transport::Transport> transport;
  try {
    if (!o.secure.empty())
      t.security =
          services::secure_participant(o.secure, "watch", o.dds, o.domain, o.ros_namespace);
    transport = services::open_transport(o.dds, t);
  } catch (const std::exception& e) {
    err << "beliefguard watch: " << e.what() << '\n';
    return nullptr;
  }
  transport->subscribe(transport::Topic::kStatus);
  transport->subscribe(transport::Topic::kClock);
  return transport;
}

}  // namespace

int run_watch(const WatchOptions& o, std::ostream& out, std::ostream& err) {
  const std::unique_ptr<transport::Transport> transport = open_watch_transport(o, err);
  if (!transport) return kExitBadInput;
  DigestTally tally;
  std::optional<Clock::time_point> ended;
  std::string outcome;
  const auto limit = Clock::now() + std::chrono::seconds(o.seconds > 0 ? o.seconds : o.max_seconds);
  // A reader still without a writer after this long is created again: under security a match
  // whose key exchange was lost at start-up is made anew (as the services' heartbeats do).
  auto rematch_at = Clock::now() + services::Heartbeat::kRematchAfter;
  while (Clock::now() < limit && !(ended && Clock::now() - *ended > std::chrono::seconds(2))) {
    (void)transport->wait(std::chrono::milliseconds(100));
    if (Clock::now() >= rematch_at) {
      for (const transport::Topic topic : {transport::Topic::kClock, transport::Topic::kStatus})
        if (transport->matched_writers(topic) == 0) transport->resubscribe(topic);
      rematch_at = Clock::now() + services::Heartbeat::kRematchAfter;
    }
    for (const transport::ClockMsg& c : transport->take<transport::ClockMsg>()) {
      if (c.event != transport::ClockEvent::kEnd || ended) continue;
      ended = Clock::now();
      outcome = transport::to_string(c.outcome);
    }
    for (const transport::StatusMsg& s : transport->take<transport::StatusMsg>()) {
      const auto line = transport::read_status(s);
      const auto* digest = line ? std::get_if<transport::BeliefDigest>(&line->event) : nullptr;
      if (!digest) continue;
      if (const auto divergence = tally.add(*digest)) print_divergence(*divergence, o.json, out);
    }
  }
  print_summary(tally, outcome, o.json, out);
  if (tally.reports() == 0)
    err << "beliefguard watch: no belief digest heard on domain " << o.domain << '\n';
  return tally.divergences() == 0 && tally.reports() > 0 ? kExitOk : kExitFailure;
}

}  // namespace beliefguard::cli
