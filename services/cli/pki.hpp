// The public-key pieces `beliefguard keys` needs, on OpenSSL's libcrypto: EC P-256 keys, X.509
// certificates signed by the mission CA, S/MIME signatures of the governance and permissions
// documents, and the participant key DDS Security derives from a subject name.
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "beliefguard/transport/security.hpp"

namespace beliefguard::cli::pki {

/// A subject name, most significant attribute first: {{"O", "beliefguard"}, {"CN", "arbiter"}}
/// (RFC 2253 prints it the other way round: "CN=arbiter,O=beliefguard").
using Subject = std::vector<std::pair<std::string, std::string>>;

/// The subject as RFC 2253 text without spaces, as both vendors compare it with the permissions.
std::string rfc2253(const Subject& subject);

/// 0x80 | the first 47 bits of SHA-256(DER(subject)): the start of the GUID prefix both vendors
/// give a participant with a certificate of this subject.
transport::ParticipantKey participant_key(const Subject& subject);

/// PEM texts of a certificate and its unencrypted PKCS#8 private key.
struct Credential {
  std::string certificate;
  std::string private_key;
};

/// Validity from `not_before` to `not_after`.
struct Validity {
  std::chrono::system_clock::time_point not_before, not_after;
};

/// A self-signed CA certificate (certificate and CRL signing) with a new key.
Credential make_authority(const Subject& subject, const Validity& validity);
/// A certificate for `subject` with a new key, signed by `authority` (digital signature and key
/// agreement, not a CA).
Credential issue(const Credential& authority, const Subject& subject, const Validity& validity);

/// `text` clear-signed by `authority` as S/MIME (what `openssl smime -sign -text` writes).
std::string smime_sign(const std::string& text, const Credential& authority);

/// Throws std::runtime_error with OpenSSL's error queue when a libcrypto call fails.
class PkiError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace beliefguard::cli::pki
