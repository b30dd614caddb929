// keyring.json: the one writer and the one reader.
#include "keyring.hpp"

#include <fstream>
#include <sstream>

#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/transport/process_names.hpp"
#include "beliefguard/transport/ros_names.hpp"
#include "json_text.hpp"

namespace beliefguard::services {

namespace {

using nlohmann::ordered_json;
namespace fs = std::filesystem;

constexpr const char* kFormat = "beliefguard-keyring";
constexpr std::uint32_t kVersion = 1;

[[noreturn]] void bad(const fs::path& file, const std::string& what) {
  throw_input_error(file.string(), {}, what);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

transport::ParticipantKey key_from_hex(const fs::path& file, const std::string& text) {
  transport::ParticipantKey key{};
  if (text.size() != 2 * key.size())
    bad(file, "participant key \"" + text + "\" is not 12 hex digits");
  for (std::size_t i = 0; i < key.size(); ++i) {
    const int hi = hex_value(text[2 * i]), lo = hex_value(text[2 * i + 1]);
    if (hi < 0 || lo < 0) bad(file, "participant key \"" + text + "\" is not 12 hex digits");
    key[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return key;
}

template <class T>
T field(const fs::path& file,
        const ordered_json& object,
        const char* name,
        const std::string& where) {
  const auto it = object.find(name);
  if (it == object.end()) bad(file, where + ": no \"" + name + "\"");
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    bad(file, where + ": \"" + name + "\" has the wrong type (" + it->dump() + ")");
  }
}

KeyringEntry read_entry(const fs::path& file, const ordered_json& e, std::size_t i) {
  const std::string where = "identities[" + std::to_string(i) + "]";
  if (!e.is_object()) bad(file, where + " is not an object");
  KeyringEntry out;
  out.identity.name = field<std::string>(file, e, "name", where);
  const std::string role = field<std::string>(file, e, "role", where);
  const std::optional<transport::Role> r = transport::role_from_string(role);
  if (!r) bad(file, where + ": unknown role \"" + role + "\"");
  out.identity.role = *r;
  out.identity.index = field<std::uint32_t>(file, e, "index", where);
  const auto certs = e.find("certificates");
  if (certs == e.end() || !certs->is_object())
    bad(file, where + ": \"certificates\" is not an object");
  for (const auto& [vendor, c] : certs->items()) {
    const std::string at = where + ".certificates." + vendor;
    if (!c.is_object()) bad(file, at + " is not an object");
    VendorCertificate v;
    v.subject = field<std::string>(file, c, "subject", at);
    v.key = key_from_hex(file, field<std::string>(file, c, "participant_key", at));
    out.certificates.emplace(vendor, v);
  }
  return out;
}

}  // namespace

const KeyringEntry* Keyring::find(const std::string& name) const {
  for (const KeyringEntry& e : entries)
    if (e.identity.name == name) return &e;
  return nullptr;
}

std::vector<transport::Identity> mission_identities(const std::vector<std::string>& agents,
                                                    std::uint32_t replicas) {
  using transport::Role;
  std::vector<transport::Identity> out{{"world", Role::kWorld, 0}};
  for (std::size_t i = 0; i < agents.size(); ++i)
    out.push_back(
        {transport::agent_process(agents[i]), Role::kAgent, static_cast<std::uint32_t>(i)});
  for (std::uint32_t k = 0; k < replicas; ++k)
    out.push_back({transport::replica_process(k), Role::kReplica, k});
  out.push_back({"planner", Role::kPlanner, 0});
  out.push_back({"arbiter", Role::kArbiter, 0});
  out.push_back({"watch", Role::kObserver, 0});
  return out;
}

std::string key_hex(const transport::ParticipantKey& key) {
  static constexpr const char* kDigits = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : key) {
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
  }
  return out;
}

std::string keyring_text(const Keyring& keyring) {
  ordered_json identities = ordered_json::array();
  for (const KeyringEntry& e : keyring.entries) {
    ordered_json certs = ordered_json::object();
    for (const auto& [vendor, c] : e.certificates)
      certs[vendor] = {{"subject", c.subject}, {"participant_key", key_hex(c.key)}};
    identities.push_back({{"name", e.identity.name},
                          {"role", transport::to_string(e.identity.role)},
                          {"index", e.identity.index},
                          {"certificates", certs}});
  }
  const ordered_json doc = {{"format", kFormat},
                            {"version", kVersion},
                            {"domains", {keyring.first_domain, keyring.last_domain}},
                            {"not_after", keyring.not_after},
                            {"namespace", keyring.ros_namespace},
                            {"identities", identities}};
  return doc.dump(2) + "\n";
}

Keyring read_keyring(const fs::path& dir) {
  const fs::path file = KeyringPaths{dir}.table();
  std::ifstream in(file);
  if (!in) bad(file, "cannot be read (make one with `beliefguard keys`)");
  ordered_json doc;
  try {
    doc = ordered_json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    bad(file, std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object()) bad(file, "not a keyring (not a JSON object)");
  if (field<std::string>(file, doc, "format", "the file") != kFormat)
    bad(file, "not a beliefguard keyring (\"format\" is not \"" + std::string(kFormat) + "\")");
  if (const auto v = field<std::uint32_t>(file, doc, "version", "the file"); v != kVersion)
    bad(file, "keyring version " + std::to_string(v) + " (this build reads " +
                  std::to_string(kVersion) + ")");
  Keyring out;
  const auto domains = field<std::vector<std::uint32_t>>(file, doc, "domains", "the file");
  if (domains.size() != 2 || domains[0] > domains[1]) bad(file, "\"domains\" is not [first, last]");
  out.first_domain = domains[0];
  out.last_domain = domains[1];
  out.not_after = field<std::string>(file, doc, "not_after", "the file");
  // Absent in a keyring written before namespaces: its topics have none.
  if (doc.contains("namespace")) {
    out.ros_namespace = field<std::string>(file, doc, "namespace", "the file");
    if (const std::string why = transport::ros_namespace_error(out.ros_namespace); !why.empty())
      bad(file, "\"namespace\": " + why);
    out.ros_namespace = transport::normalized_namespace(out.ros_namespace);
  }
  const auto ids = doc.find("identities");
  if (ids == doc.end() || !ids->is_array()) bad(file, "\"identities\" is not an array");
  for (std::size_t i = 0; i < ids->size(); ++i) {
    KeyringEntry e = read_entry(file, (*ids)[i], i);
    if (out.find(e.identity.name) != nullptr)
      bad(file, "identity \"" + e.identity.name + "\" appears twice");
    out.entries.push_back(std::move(e));
  }
  return out;
}

transport::SecureParticipant secure_participant(const fs::path& dir,
                                                const std::string& identity,
                                                const std::string& vendor,
                                                std::uint32_t domain,
                                                const std::string& ros_namespace) {
  const fs::path root = fs::absolute(dir);
  const Keyring keyring = read_keyring(root);
  const KeyringPaths paths{root};
  const std::string ns = transport::normalized_namespace(ros_namespace);
  const auto shown = [](const std::string& n) {
    return n.empty() ? std::string("none") : "'" + n + "'";
  };
  if (ns != keyring.ros_namespace)
    bad(paths.table(), "its permissions name the topics under namespace " +
                           shown(keyring.ros_namespace) + ", not " + shown(ns) +
                           " (make a keyring for it: keys --namespace)");
  if (domain < keyring.first_domain || domain > keyring.last_domain)
    bad(paths.table(), "domain " + std::to_string(domain) + " is outside the keyring's domains " +
                           std::to_string(keyring.first_domain) + "–" +
                           std::to_string(keyring.last_domain));
  const KeyringEntry* self = keyring.find(identity);
  if (self == nullptr)
    bad(paths.table(), "no identity \"" + identity + "\" (was the keyring made for this mission?)");
  if (self->certificates.count(vendor) == 0)
    bad(paths.table(), "identity \"" + identity + "\" has no certificate for " + vendor);
  const auto existing = [&](const fs::path& p) {
    if (!fs::is_regular_file(p)) bad(p, "missing (part of the keyring " + root.string() + ")");
    return p.string();
  };
  transport::SecureParticipant out;
  out.identity_ca = existing(paths.ca_certificate());
  out.identity_certificate = existing(paths.certificate(identity, vendor));
  out.private_key = existing(paths.private_key(identity, vendor));
  out.governance = existing(paths.governance());
  out.permissions = existing(paths.permissions(identity));
  out.self = self->identity;
  for (const KeyringEntry& e : keyring.entries)
    for (const auto& [v, c] : e.certificates)
      if (!out.identities.emplace(c.key, e.identity).second)
        bad(paths.table(), "participant key " + key_hex(c.key) + " belongs to two certificates");
  return out;
}

}  // namespace beliefguard::services
