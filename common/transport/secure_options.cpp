// The secure participant's topic rules, shared by both vendors.
#include "secure_options.hpp"

#include <algorithm>

namespace beliefguard::transport::detail {

namespace {
bool contains(const std::vector<Topic>& topics, Topic t) {
  return std::find(topics.begin(), topics.end(), t) != topics.end();
}
std::string who(const TransportOptions& o) {
  return "identity " + o.security->self.name + " (role " + to_string(o.security->self.role) + ")";
}
}  // namespace

std::optional<std::map<ParticipantKey, Identity>> secure_writers(const TransportOptions& o) {
  if (!o.security) return std::nullopt;
  return o.security->identities;
}

bool may_publish(const TransportOptions& o, Topic t) {
  return !o.security || contains(publishes(o.security->self.role), t);
}
bool may_read(const TransportOptions& o, Topic t) {
  return !o.security || contains(reads(o.security->self.role), t);
}
bool may_use(const TransportOptions& o, Topic t) { return may_publish(o, t) || may_read(o, t); }

void check_may_publish(const TransportOptions& o, Topic t) {
  if (!may_publish(o, t))
    throw TransportError(who(o) + " may not publish " + topic_name(t) +
                         ": its permissions do not grant it");
}
void check_may_read(const TransportOptions& o, Topic t) {
  if (!may_read(o, t))
    throw TransportError(who(o) + " may not read " + topic_name(t) +
                         ": its permissions do not grant it");
}

std::string security_files(const TransportOptions& o) {
  if (!o.security) return "plain";
  const SecureParticipant& s = *o.security;
  return who(o) + ", certificate " + s.identity_certificate + ", CA " + s.identity_ca +
         ", governance " + s.governance + ", permissions " + s.permissions +
         "; the vendor's log above says why";
}

}  // namespace beliefguard::transport::detail
