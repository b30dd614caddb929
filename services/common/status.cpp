// The status topic's key=value text and the ready beacon every process sends at start-up.
#include "status.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iterator>
#include <random>
#include <sstream>

namespace beliefguard::services {

std::string format_status(const StatusFields& fields) {
  std::string out;
  // The process first: it is what a person scanning `ros2 topic echo` looks for.
  if (auto it = fields.find("process"); it != fields.end()) out = "process=" + it->second;
  for (const auto& [key, value] : fields) {
    if (key == "process") continue;
    if (!out.empty()) out += ' ';
    out += key + '=' + value;
  }
  return out;
}

std::optional<StatusFields> parse_status(const std::string& text) {
  StatusFields fields;
  std::istringstream in(text);
  std::string token;
  while (in >> token) {
    const std::size_t eq = token.find('=');
    if (eq == std::string::npos || eq == 0) return std::nullopt;
    fields[token.substr(0, eq)] = token.substr(eq + 1);
  }
  return fields;
}

std::optional<std::uint64_t> status_uint(const StatusFields& fields, const std::string& key) {
  const auto it = fields.find(key);
  if (it == fields.end() || it->second.empty()) return std::nullopt;
  std::uint64_t value = 0;
  const char* end = it->second.data() + it->second.size();
  const auto [ptr, ec] = std::from_chars(it->second.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::string status_text(const StatusFields& fields, const std::string& key) {
  const auto it = fields.find(key);
  return it == fields.end() ? std::string() : it->second;
}

std::optional<WorldStatus> world_status(const StatusFields& fields) {
  if (status_text(fields, "process") != "world") return std::nullopt;
  const std::string event = status_text(fields, "event");
  WorldStatus s;
  if (event == "step") {
    const auto step = status_uint(fields, "step");
    if (!step || *step > 0xFFFFFFFFu) return std::nullopt;
    s.step = static_cast<std::uint32_t>(*step);
    return s;
  }
  if (event == "end") {
    const auto steps = status_uint(fields, "steps");
    if (!steps || *steps > 0xFFFFFFFFu) return std::nullopt;
    s.end = true;
    s.step = static_cast<std::uint32_t>(*steps);
    s.outcome = status_text(fields, "outcome");
    return s;
  }
  return std::nullopt;
}

transport::StatusMsg mission_status(std::uint64_t mission, StatusFields fields) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(mission));
  fields["mission"] = hex;
  return transport::StatusMsg{format_status(fields)};
}

bool MissionGate::admit(const StatusFields& fields) {
  const std::string stamp = status_text(fields, "mission");
  if (stamp.empty()) return true;
  char mine[17];
  std::snprintf(mine, sizeof mine, "%016llx", static_cast<unsigned long long>(mission_));
  if (stamp == mine) return true;
  if (refused_.empty() && status_text(fields, "process") == "world" &&
      status_text(fields, "event") == "refused" && status_text(fields, "target") == process_ &&
      status_text(fields, "theirs") == mine)
    refused_ = "the world of mission " + stamp +
               " refused this process: it was started for mission " + mine +
               " (other model or spec files)";
  return false;
}

void ReadyBeacon::tick(transport::Transport& t, std::chrono::steady_clock::time_point now) {
  if (stopped_ || (last_ && now - *last_ < period_)) return;
  last_ = now;
  t.publish(mission_status(mission_, {{"process", process_}, {"event", "ready"}}));
}

Heartbeat::Heartbeat(std::string process, std::uint64_t mission, std::chrono::milliseconds period)
    : process_(std::move(process)), mission_(mission), period_(period) {
  std::random_device device;  // only tells incarnations apart; never part of the mission's maths
  const std::uint64_t r = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(r));
  incarnation_ = hex;
}

void Heartbeat::tick(transport::Transport& t, std::chrono::steady_clock::time_point now) {
  if (last_ && now - *last_ < period_) return;
  last_ = now;
  t.publish(mission_status(
      mission_, {{"process", process_}, {"event", "alive"}, {"incarnation", incarnation_}}));
}

void IncarnationWatch::heard(const std::string& name,
                             const std::string& incarnation,
                             TimePoint now) {
  if (incarnation.empty()) return;
  auto& spans = heard_[name];
  for (auto it = spans.begin(); it != spans.end();)
    it = now - it->second.last > lease_ ? spans.erase(it) : std::next(it);
  const auto [it, inserted] = spans.try_emplace(incarnation, Span{now, now});
  if (!inserted) it->second.last = std::max(it->second.last, now);
}

std::vector<std::string> IncarnationWatch::clashing(const std::string& name, TimePoint now) const {
  const auto found = heard_.find(name);
  if (found == heard_.end()) return {};
  std::vector<std::pair<std::string, Span>> live;
  for (const auto& [incarnation, span] : found->second)
    if (now - span.last <= lease_) live.emplace_back(incarnation, span);
  // A restart: the old incarnation's last sample precedes the new one's first (give or take a
  // sample in flight), so the two spans overlap by less than `overlap`.
  for (std::size_t i = 0; i < live.size(); ++i)
    for (std::size_t j = i + 1; j < live.size(); ++j) {
      const TimePoint from = std::max(live[i].second.first, live[j].second.first);
      const TimePoint to = std::min(live[i].second.last, live[j].second.last);
      if (to - from >= overlap_) {
        std::vector<std::string> out;
        for (const auto& l : live) out.push_back(l.first);
        return out;  // std::map order: sorted
      }
    }
  return {};
}

std::string status_process(const std::string& text) {
  const auto fields = parse_status(text);
  return fields ? status_text(*fields, "process") : std::string();
}

}  // namespace beliefguard::services
