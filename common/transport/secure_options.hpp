// What both vendor transports do alike with TransportOptions::security: which topics the identity
// may create, publish and read, the sender table for its inboxes, and the words of its errors.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "beliefguard/transport/security.hpp"
#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport::detail {

/// Readers of a secure participant read every partition; each writer publishes in its own.
inline constexpr const char* kAnyPartition = "*";

/// The identities by participant key, for Inboxes; nullopt for a plain participant.
std::optional<std::map<ParticipantKey, Identity>> secure_writers(const TransportOptions& o);

/// A plain participant may do anything; a secure one only what its role's permissions grant.
bool may_publish(const TransportOptions& o, Topic t);
bool may_read(const TransportOptions& o, Topic t);
bool may_use(const TransportOptions& o, Topic t);  // publish or read: the topic is created

/// Throw TransportError naming the identity, its role and the topic.
void check_may_publish(const TransportOptions& o, Topic t);
void check_may_read(const TransportOptions& o, Topic t);

/// "identity arbiter, certificate …, permissions …": what a failed secure participant was given.
std::string security_files(const TransportOptions& o);

}  // namespace beliefguard::transport::detail
