// The digest watcher: status samples in, one line per divergence and a summary out.
#include "watch_command.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <ostream>

#include "commands.hpp"
#include "json_text.hpp"
#include "status.hpp"
#include "transport_factory.hpp"

namespace beliefguard::cli {
namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

int run_watch(const WatchOptions& o, std::ostream& out, std::ostream& err) {
  const std::vector<std::string> vendors = services::vendor_names();
  if (std::find(vendors.begin(), vendors.end(), o.dds) == vendors.end()) {
    err << "beliefguard watch: --dds " << o.dds << ": expected " << services::one_of(vendors)
        << "\n";
    return kExitBadInput;
  }
  transport::TransportOptions t;
  t.domain = o.domain;
  t.participant_name = "beliefguard-watch";
  t.loopback = o.loopback;
  t.qos_file = o.qos;
  if (t.qos_file.empty()) {
    const std::filesystem::path shipped =
        std::filesystem::path(BELIEFGUARD_SOURCE_DIR) / "deploy" / "qos" / (o.dds + ".xml");
    if (std::filesystem::exists(shipped)) t.qos_file = shipped.string();
  }
  std::unique_ptr<transport::Transport> transport;
  try {
    transport = services::open_transport(o.dds, t);
  } catch (const std::exception& e) {
    err << "beliefguard watch: " << e.what() << '\n';
    return kExitBadInput;
  }
  transport->subscribe(transport::Topic::kStatus);
  transport->subscribe(transport::Topic::kClock);

  std::map<std::uint64_t, std::map<std::uint64_t, std::string>> digests;  // step → replica → digest
  std::map<std::uint64_t, bool> diverged;                                 // steps already reported
  std::uint64_t divergences = 0, reports = 0;
  std::optional<Clock::time_point> ended;
  std::string outcome;
  const auto started = Clock::now();
  const auto limit = started + std::chrono::seconds(o.seconds > 0 ? o.seconds : o.max_seconds);
  while (Clock::now() < limit && !(ended && Clock::now() - *ended > std::chrono::seconds(2))) {
    (void)transport->wait(std::chrono::milliseconds(100));
    for (const transport::ClockMsg& c : transport->take<transport::ClockMsg>()) {
      if (c.event != transport::ClockEvent::kEnd || ended) continue;
      if (o.seconds == 0) ended = Clock::now();
      outcome = transport::to_string(c.outcome);
    }
    for (const transport::StatusMsg& s : transport->take<transport::StatusMsg>()) {
      const auto fields = services::parse_status(s.data);
      if (!fields) continue;
      if (services::status_text(*fields, "event") != "belief") continue;
      const auto step = services::status_uint(*fields, "step");
      const auto replica = services::status_uint(*fields, "replica");
      const std::string digest = services::status_text(*fields, "digest");
      if (!step || !replica || digest.empty()) continue;
      ++reports;
      auto& at = digests[*step];
      at[*replica] = digest;
      for (const auto& [other, d] : at) {
        if (d == digest || diverged[*step]) continue;
        diverged[*step] = true;
        ++divergences;
        if (o.json)
          out << "{\"event\":\"divergence\",\"step\":" << *step << ",\"replicas\":{\"" << other
              << "\":\"" << d << "\",\"" << *replica << "\":\"" << digest << "\"}}\n";
        else
          out << "DIVERGENCE at step " << *step << ": replica " << other << " published " << d
              << ", replica " << *replica << " published " << digest << '\n';
        out.flush();
      }
    }
  }
  std::map<std::uint64_t, bool> replicas;
  std::uint64_t compared = 0;
  for (const auto& [step, at] : digests) {
    for (const auto& [r, d] : at) replicas[r] = true;
    compared += at.size() > 1 ? 1 : 0;
  }
  if (o.json) {
    out << "{\"event\":\"summary\",\"steps\":" << digests.size()
        << ",\"steps_compared\":" << compared << ",\"replicas\":" << replicas.size()
        << ",\"digest_reports\":" << reports << ",\"divergences\":" << divergences
        << ",\"outcome\":"
        << (outcome.empty() ? std::string("null") : services::json_quote(outcome)) << "}\n";
  } else {
    out << "watched " << digests.size() << " steps from " << replicas.size() << " replicas ("
        << compared << " steps published by two or more): "
        << (divergences == 0 ? std::string("replicas agree")
                             : std::to_string(divergences) + " divergent steps")
        << (outcome.empty() ? std::string() : "; mission ended: " + outcome) << '\n';
  }
  if (reports == 0)
    err << "beliefguard watch: no belief digest heard on domain " << o.domain << '\n';
  return divergences == 0 && reports > 0 ? kExitOk : kExitFailure;
}

}  // namespace beliefguard::cli
