// A mission's security material on disk, as `beliefguard keys` writes it and every process reads
// it (docs/security.md):
//
//   DIR/keyring.json                  every identity: role, index, and per vendor its certificate's
//                                     subject and participant key (written and read here only)
//   DIR/ca_cert.pem                   the mission CA (identity CA and permissions CA)
//   DIR/governance.xml, .p7s          the governance document, and signed
//   DIR/<identity>/permissions.xml, .p7s
//   DIR/<identity>/<vendor>/cert.pem, key.pem
//   DIR/private/ca_key.pem            the CA's key: only `keys` needs it; keep it off the robots
//
// Each identity has one certificate per vendor: the two vendors' handshake works only when the
// Cyclone DDS participant starts it, which the lower GUID does, and the GUID follows from the
// subject, so each vendor's subjects are chosen in their own band (transport::Vendor::guid_band).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "beliefguard/transport/security.hpp"

namespace beliefguard::services {

/// One identity's certificate for one vendor.
struct VendorCertificate {
  std::string subject;              // RFC 2253, e.g. "CN=arbiter,O=beliefguard"
  transport::ParticipantKey key{};  // what the vendor's GUID prefix starts with
  bool operator==(const VendorCertificate&) const = default;
};

struct KeyringEntry {
  transport::Identity identity;
  std::map<std::string, VendorCertificate> certificates;  // by vendor name
  bool operator==(const KeyringEntry&) const = default;
};

struct Keyring {
  std::vector<KeyringEntry> entries;
  // The domains the governance and permissions cover: Cyclone DDS reads domain ids up to 230 only.
  std::uint32_t first_domain = 0, last_domain = 230;
  std::string not_after;  // validity end, "YYYY-MM-DDTHH:MM:SS" (UTC)
  // The ROS 2 namespace its permissions name the topics under (normalized; "" = none): a secure
  // mission runs under this namespace only.
  std::string ros_namespace;
  bool operator==(const Keyring&) const = default;

  /// The entry of that identity name, or nullptr.
  const KeyringEntry* find(const std::string& name) const;
};

/// The files of one identity and of the mission.
struct KeyringPaths {
  std::filesystem::path dir;
  std::filesystem::path table() const { return dir / "keyring.json"; }
  std::filesystem::path ca_certificate() const { return dir / "ca_cert.pem"; }
  std::filesystem::path ca_key() const { return dir / "private" / "ca_key.pem"; }
  std::filesystem::path governance_xml() const { return dir / "governance.xml"; }
  std::filesystem::path governance() const { return dir / "governance.p7s"; }
  std::filesystem::path permissions_xml(const std::string& identity) const {
    return dir / identity / "permissions.xml";
  }
  std::filesystem::path permissions(const std::string& identity) const {
    return dir / identity / "permissions.p7s";
  }
  std::filesystem::path certificate(const std::string& identity, const std::string& vendor) const {
    return dir / identity / vendor / "cert.pem";
  }
  std::filesystem::path private_key(const std::string& identity, const std::string& vendor) const {
    return dir / identity / vendor / "key.pem";
  }
};

/// DIR/keyring.json as text, and back. read_keyring throws InputError naming the file and the
/// field or value at fault.
std::string keyring_text(const Keyring& keyring);
Keyring read_keyring(const std::filesystem::path& dir);

/// What `identity` needs to open a secure participant on `vendor` in `domain` under ROS 2
/// namespace `ros_namespace`: its files (absolute paths, each checked to exist) and every identity
/// of the keyring by its key. Throws InputError when the keyring has no such identity or
/// certificate, does not cover the domain or the namespace, or a file is missing.
transport::SecureParticipant secure_participant(const std::filesystem::path& dir,
                                                const std::string& identity,
                                                const std::string& vendor,
                                                std::uint32_t domain,
                                                const std::string& ros_namespace);

/// The identities of a mission with these agents (robot index order) and replicas: world,
/// agent-<name>, belief-<k>, planner, arbiter, and watch (an observer). Their names are the
/// processes' names.
std::vector<transport::Identity> mission_identities(const std::vector<std::string>& agents,
                                                    std::uint32_t replicas);

/// Hex of a participant key ("90ff582c7373"), as keyring.json stores it.
std::string key_hex(const transport::ParticipantKey& key);

}  // namespace beliefguard::services
