// One writer and one reader of the status topic's key=value lines.
#include "beliefguard/transport/status_line.hpp"

#include <charconv>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace beliefguard::transport {

namespace {

// Text of a line as a reason quotes it: cut after `max` bytes, every byte outside printable ASCII
// as \xNN. (beliefguard::excerpt() does this for the file readers, keeping valid UTF-8; the
// transport layer links the standard library only, and status lines are ASCII.)
std::string excerpt(const std::string& text, std::size_t max = 40) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i == max) return out + "...";
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}
std::string quote(const std::string& text) { return "'" + excerpt(text) + "'"; }

using Fields = std::map<std::string, std::string>;

constexpr const char* kImpossibleObservation = "impossible-observation";

template <class Event>
struct EventName;
template <>
struct EventName<BeliefDigest> {
  static constexpr const char* kText = "belief";
};
template <>
struct EventName<ReplicaBehind> {
  static constexpr const char* kText = "behind";
};
template <>
struct EventName<ReplicaCaughtUp> {
  static constexpr const char* kText = "caught-up";
};
template <>
struct EventName<ReplicaFailed> {
  static constexpr const char* kText = "error";
};
template <>
struct EventName<ArbiterDone> {
  static constexpr const char* kText = "done";
};

void put_fields(const BeliefDigest& e, Fields& f) {
  f["replica"] = std::to_string(e.replica);
  f["step"] = std::to_string(e.step);
  f["digest"] = hex_digest(e.digest);
}
void put_fields(const ReplicaBehind& e, Fields& f) {
  f["replica"] = std::to_string(e.replica);
  f["step"] = std::to_string(e.step);
}
void put_fields(const ReplicaCaughtUp& e, Fields& f) {
  f["replica"] = std::to_string(e.replica);
  f["from"] = std::to_string(e.from);
  f["snapshot"] = std::to_string(e.snapshot);
  f["step"] = std::to_string(e.step);
  f["digest"] = hex_digest(e.digest);
}
void put_fields(const ReplicaFailed& e, Fields& f) {
  f["step"] = std::to_string(e.step);
  f["reason"] = to_string(e.reason);
}
void put_fields(const ArbiterDone& e, Fields& f) {
  f["decisions"] = std::to_string(e.decisions);
  f["interventions"] = std::to_string(e.interventions);
}

/// Reads the fields of one line; every field it reads is taken out, so what is left over is a field
/// the event does not have.
class FieldReader {
 public:
  explicit FieldReader(Fields fields) : fields_(std::move(fields)) {}

  template <class Int>
  Int number(const std::string& key, int base = 10) {
    const std::string text = take(key);
    std::uint64_t value = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value, base);
    if (text.empty() || ec != std::errc() || ptr != end || value > std::numeric_limits<Int>::max())
      fail("field '" + key + "' is not " + (base == 16 ? "a hex digest" : "a number") + ": " +
           quote(text));
    return static_cast<Int>(value);
  }
  std::uint64_t digest(const std::string& key) {
    if (auto it = fields_.find(key); it != fields_.end() && it->second.size() != 16)
      fail("field '" + key + "' is not 16 hex digits: " + quote(it->second));
    return number<std::uint64_t>(key, 16);
  }
  std::string take(const std::string& key) {
    const auto it = fields_.find(key);
    if (it == fields_.end()) fail("field '" + key + "' is missing");
    std::string value = it->second;
    fields_.erase(it);
    return value;
  }
  bool has(const std::string& key) const { return fields_.count(key) != 0; }
  const Fields& rest() const { return fields_; }
  [[noreturn]] static void fail(const std::string& why) { throw std::invalid_argument(why); }

 private:
  Fields fields_;
};

StatusEvent read_event(const std::string& name, FieldReader& r) {
  if (name == "belief")
    return BeliefDigest{r.number<std::uint32_t>("replica"), r.number<std::uint32_t>("step"),
                        r.digest("digest")};
  if (name == "behind")
    return ReplicaBehind{r.number<std::uint32_t>("replica"), r.number<std::uint32_t>("step")};
  if (name == "caught-up")
    return ReplicaCaughtUp{r.number<std::uint32_t>("replica"), r.number<std::uint32_t>("from"),
                           r.number<std::uint32_t>("snapshot"), r.number<std::uint32_t>("step"),
                           r.digest("digest")};
  if (name == "error") {
    const std::uint32_t step = r.number<std::uint32_t>("step");
    const std::string reason = r.take("reason");
    if (reason != kImpossibleObservation) FieldReader::fail("unknown reason " + quote(reason));
    return ReplicaFailed{step, ReplicaFailure::kImpossibleObservation};
  }
  if (name == "done")
    return ArbiterDone{r.number<std::uint64_t>("decisions"),
                       r.number<std::uint64_t>("interventions")};
  FieldReader::fail("unknown event " + quote(name));
}

}  // namespace

const char* to_string(ReplicaFailure failure) {
  switch (failure) {
    case ReplicaFailure::kImpossibleObservation:
      return kImpossibleObservation;
  }
  return "?";
}

std::string hex_digest(std::uint64_t value) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(value));
  return hex;
}

StatusMsg write_status(const StatusLine& line) {
  Fields fields;
  std::visit(
      [&](const auto& event) {
        fields["event"] = EventName<std::decay_t<decltype(event)>>::kText;
        put_fields(event, fields);
      },
      line.event);
  if (line.mission) fields["mission"] = hex_digest(*line.mission);
  // The process first: it is what a person scanning `ros2 topic echo` looks for.
  std::string out = "process=" + line.process;
  for (const auto& [key, value] : fields) out += ' ' + key + '=' + value;
  return StatusMsg{out};
}

std::optional<StatusLine> read_status(const StatusMsg& message, std::string* why) {
  try {
    Fields fields;
    std::istringstream in(message.data);
    std::string token;
    while (in >> token) {
      const std::size_t eq = token.find('=');
      if (eq == std::string::npos || eq == 0)
        FieldReader::fail("token " + quote(token) + " is not key=value");
      if (!fields.emplace(token.substr(0, eq), token.substr(eq + 1)).second)
        FieldReader::fail("field " + quote(token.substr(0, eq)) + " appears twice");
    }
    FieldReader r(std::move(fields));
    StatusLine line;
    line.process = r.take("process");
    if (line.process.empty()) FieldReader::fail("field 'process' is empty");
    if (r.has("mission")) line.mission = r.digest("mission");
    line.event = read_event(r.take("event"), r);
    if (!r.rest().empty())
      FieldReader::fail("field " + quote(r.rest().begin()->first) + " is not one of this event's");
    return line;
  } catch (const std::invalid_argument& e) {
    if (why) *why = "status line \"" + excerpt(message.data, 80) + "\": " + e.what();
    return std::nullopt;
  }
}

}  // namespace beliefguard::transport
