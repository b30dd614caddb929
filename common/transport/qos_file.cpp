// Reads deploy/qos/cyclonedds.xml: the Cyclone configuration proper, plus the beliefguard sections
// (per-topic QoS and the loopback domain) that Cyclone 0.10 would reject as unknown elements.
#include "qos_file.hpp"

#include <arpa/inet.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport::detail {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw TransportError("QoS file " + path + ": " + why);
}

bool parse_bool_choice(const std::string& path,
                       const std::string& attr,
                       const std::string& value,
                       const char* yes,
                       const char* no) {
  if (value == yes) return true;
  if (value == no) return false;
  fail(path, attr + "=\"" + value + "\": expected " + yes + " or " + no);
}

std::int64_t parse_ms(const std::string& path, const std::string& attr, const std::string& value) {
  if (value == "infinite") return kInfinite;
  try {
    std::size_t used = 0;
    const long long ms = std::stoll(value, &used);
    if (used == value.size() && ms > 0) return ms;
  } catch (const std::exception&) {
  }
  fail(path, attr + "=\"" + value + "\": expected a positive number of milliseconds or infinite");
}

std::int32_t parse_count(const std::string& path,
                         const std::string& attr,
                         const std::string& value) {
  try {
    std::size_t used = 0;
    const long long n = std::stoll(value, &used);
    if (used == value.size() && n >= 1 && n <= 1000000) return static_cast<std::int32_t>(n);
  } catch (const std::exception&) {
  }
  fail(path, attr + "=\"" + value + "\": expected a whole number of samples, 1 to 1000000");
}

/// Cuts the first <tag>…</tag> out of `text` and returns its inside ("" when absent).
std::string cut_section(std::string& text, const std::string& tag) {
  const std::string open = "<" + tag + ">";
  const std::string close = "</" + tag + ">";
  const std::size_t begin = text.find(open);
  if (begin == std::string::npos) return {};
  const std::size_t end = text.find(close, begin);
  if (end == std::string::npos) throw TransportError("unterminated <" + tag + ">");
  std::string inside = text.substr(begin + open.size(), end - begin - open.size());
  text.erase(begin, end + close.size() - begin);
  return inside;
}

TopicQos parse_topic(const std::string& path, const std::string& attrs, TopicQos q) {
  static const std::regex attr_re(R"re(([a-z_]+)\s*=\s*"([^"]*)")re");
  for (auto it = std::sregex_iterator(attrs.begin(), attrs.end(), attr_re);
       it != std::sregex_iterator(); ++it) {
    const std::string key = (*it)[1];
    const std::string value = (*it)[2];
    if (key == "name") continue;
    if (key == "reliability") {
      q.reliable = parse_bool_choice(path, key, value, "reliable", "best_effort");
    } else if (key == "durability") {
      q.transient_local = parse_bool_choice(path, key, value, "transient_local", "volatile");
    } else if (key == "history") {
      q.keep_all = parse_bool_choice(path, key, value, "keep_all", "keep_last");
    } else if (key == "depth") {
      q.depth = parse_count(path, key, value);
    } else if (key == "late_joiner_depth") {
      q.late_joiner_depth = parse_count(path, key, value);
    } else if (key == "ownership") {
      q.exclusive = parse_bool_choice(path, key, value, "exclusive", "shared");
    } else if (key == "lease_ms") {
      q.lease_ms = parse_ms(path, key, value);
    } else if (key == "reader_lease_ms") {
      q.reader_lease_ms = parse_ms(path, key, value);
    } else if (key == "deadline_ms") {
      q.deadline_ms = parse_ms(path, key, value);
    } else if (key == "reader_deadline_ms") {
      q.reader_deadline_ms = parse_ms(path, key, value);
    } else {
      fail(path, "unknown attribute " + key + " of <Topic>");
    }
  }
  return q;
}

}  // namespace

TopicQos default_qos(Topic t) {
  TopicQos q;
  const QosRole role = info(t).qos;
  q.transient_local = role != QosRole::kStream;
  // A late joiner needs the clock's newest samples only: the open step or the end, and refusals.
  if (role == QosRole::kLatchedFew) q.late_joiner_depth = 16;
  // The map and the markers: a newer one replaces the one before, for live and late readers alike.
  if (role == QosRole::kNewest) q.depth = 1;
  // Writers always offer a finite lease so readers see a dead peer; only the belief readers (not
  // ROS-facing) request one, since a requested lease would not match ROS 2's infinite-lease
  // writers. The rest as deploy/qos/cyclonedds.xml (dds_transport_test compares them): the belief
  // owner's 500 ms lease and deadline hand the topic to the standby ~0.5 s after it dies.
  q.lease_ms = 1000;
  if (role == QosRole::kOwned) {
    q.exclusive = true;
    q.late_joiner_depth = 1;  // a late replica, planner or arbiter needs the newest belief only
    q.lease_ms = 500;
    q.reader_lease_ms = 1000;
    q.deadline_ms = 500;
    q.reader_deadline_ms = 500;
  }
  return q;
}

CycloneProfile read_cyclone_profile(const std::string& path, bool loopback) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();

  CycloneProfile profile;
  for (const TopicInfo& row : kTopics) profile.topics[index_of(row.topic)] = default_qos(row.topic);

  std::string qos;
  std::string loop;
  try {
    qos = cut_section(text, "BeliefguardQos");
    loop = cut_section(text, "BeliefguardLoopback");
  } catch (const TransportError& e) {
    fail(path, e.what());
  }
  static const std::regex topic_re(R"re(<Topic\s([^>]*)/>)re");
  static const std::regex name_re(R"re(name\s*=\s*"([^"]*)")re");
  for (auto it = std::sregex_iterator(qos.begin(), qos.end(), topic_re);
       it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[1];
    std::smatch name;
    if (!std::regex_search(attrs, name, name_re)) fail(path, "a <Topic> without a name");
    bool known = false;
    for (const TopicInfo& row : kTopics) {
      if (name[1] != row.short_name) continue;
      TopicQos& q = profile.topics[index_of(row.topic)];
      q = parse_topic(path, attrs, q);
      known = true;
    }
    if (!known) fail(path, "unknown topic \"" + std::string(name[1]) + "\"");
  }
  if (loopback) {
    if (loop.empty())
      fail(path, "loopback requested but there is no <BeliefguardLoopback> section");
    // A later <Domain> overrides the earlier one setting by setting, so the loopback pinning wins.
    const std::size_t close = text.rfind("</CycloneDDS>");
    if (close == std::string::npos) fail(path, "no </CycloneDDS>");
    text.insert(close, loop);
  }
  // Cyclone reads its configuration from a string when it starts with '<': drop the XML
  // declaration.
  if (text.rfind("<?xml", 0) == 0) text.erase(0, text.find("?>") + 2);
  const std::size_t first = text.find('<');
  profile.config = first == std::string::npos ? std::string() : text.substr(first);
  return profile;
}

void check_peers(const std::vector<std::string>& peers, bool loopback) {
  if (!peers.empty() && loopback)
    throw TransportError("discovery peers and loopback exclude each other");
  for (const std::string& p : peers) {
    in_addr a{};
    if (inet_pton(AF_INET, p.c_str(), &a) != 1)
      throw TransportError("discovery peer \"" + p +
                           "\": expected an IPv4 address such as 10.77.0.10");
  }
}

std::string with_cyclone_peers(std::string config, const std::vector<std::string>& peers) {
  if (peers.empty()) return config;
  // Without multicast a participant must have a participant index, so peers know which ports to try
  // (the same ports Fast DDS's initial peers cover: participant ids 0..40).
  std::string domain =
      "<Domain "
      "id=\"any\"><General><AllowMulticast>false</AllowMulticast></General><Discovery><Peers>";
  for (const std::string& p : peers) domain += "<Peer address=\"" + p + "\"/>";
  domain +=
      "</Peers><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</"
      "MaxAutoParticipantIndex>"
      "</Discovery></Domain>";
  if (config.empty()) return "<CycloneDDS>" + domain + "</CycloneDDS>";
  const std::size_t close = config.rfind("</CycloneDDS>");
  if (close == std::string::npos)
    throw TransportError("Cyclone DDS configuration without </CycloneDDS>");
  config.insert(close, domain);
  return config;
}

}  // namespace beliefguard::transport::detail
