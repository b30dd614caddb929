// `beliefguard keys`: identities from the mission's agents, subjects in each vendor's GUID band,
// certificates, the governance and permissions documents (XML in the OMG schemas' element order,
// which Fast DDS 2.9 insists on), signed.
#include "keys_command.hpp"

#include <ctime>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/sim/flat_mission_model.hpp"
#include "beliefguard/transport/ros_names.hpp"
#include "beliefguard/transport/topics.hpp"
#include "commands.hpp"
#include "keyring.hpp"
#include "pki.hpp"
#include "transport_factory.hpp"

namespace beliefguard::cli {

namespace {

namespace fs = std::filesystem;
using services::Keyring;
using services::KeyringEntry;
using services::KeyringPaths;
using services::VendorCertificate;
using transport::Identity;

/// A bad argument or destination (exit 2); files that fail to parse throw InputError.
class BadArgument : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr const char* kOrganisation = "beliefguard";

std::vector<std::string> agent_names(const KeysOptions& o) {
  if (!o.scenario.empty()) {
    std::vector<std::string> names;
    for (const grid::RobotSpec& r : load_scenario(o.scenario).params.robots)
      names.push_back(r.name);
    return names;
  }
  return sim::flat_agent_names(load_model(o.model).model);
}

// Names become certificate subjects, partitions and file names: letters, digits, '-' and '_'.
void check_name(const std::string& name) {
  const bool ok = !name.empty() && name.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789-_") == std::string::npos;
  if (!ok)
    throw BadArgument("identity \"" + name +
                      "\": an agent's name must be letters, digits, '-' or '_' to name a DDS "
                      "identity and partition");
}

// A subject whose participant key falls in the vendor's band: bands split the first hash byte
// evenly by handshake rank, so every lower-ranked vendor's participant has the lower GUID and
// starts the handshake. OU=kN varies the hash until it lands (about `ranks` tries).
pki::Subject subject_in_band(const std::string& name, unsigned rank, unsigned ranks) {
  for (unsigned n = 0; n < 4096; ++n) {
    pki::Subject s{{"O", kOrganisation}};
    if (n > 0) s.emplace_back("OU", "k" + std::to_string(n));
    s.emplace_back("CN", name);
    const unsigned hash0 = (pki::participant_key(s)[0] & 0x7fU) << 1;  // the hash's first 7 bits
    if (hash0 * ranks / 256 == rank) return s;
  }
  throw pki::PkiError("no subject for " + name + " in handshake band " + std::to_string(rank));
}

std::string utc(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];  // NOLINT(modernize-avoid-c-arrays): strftime's buffer
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

constexpr const char* kXmlHead =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
    "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/";

std::string domains_xml(const Keyring& k) {
  return "<domains><id_range><min>" + std::to_string(k.first_domain) + "</min><max>" +
         std::to_string(k.last_domain) + "</max></id_range></domains>";
}

// Everything protected: join access control, encrypted discovery, liveliness, messages, metadata
// and payloads (data SIGN or metadata NONE break Fast DDS → Cyclone DDS; docs/security.md).
std::string governance_xml(const Keyring& k) {
  std::string x = std::string(kXmlHead) + "omg_shared_ca_governance.xsd\">\n";
  x += "  <domain_access_rules>\n    <domain_rule>\n      " + domains_xml(k) + "\n";
  x += "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
       "      <topic_access_rules>\n        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n      </topic_access_rules>\n"
       "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x;
}

std::string topics_xml(const std::vector<transport::Topic>& topics, const std::string& ns) {
  std::string x = "<topics>";
  for (const transport::Topic t : topics)
    x += "<topic>" + transport::dds_topic_name(t, ns) + "</topic>";
  return x + "</topics>";
}

// One grant per vendor certificate of the identity: it publishes its role's topics in its own
// partition only, and reads its role's topics in any partition.
std::string permissions_xml(const Keyring& k,
                            const KeyringEntry& e,
                            const std::string& not_before) {
  std::string x = std::string(kXmlHead) + "omg_shared_ca_permissions.xsd\">\n  <permissions>\n";
  for (const auto& [vendor, cert] : e.certificates) {
    x += "    <grant name=\"" + e.identity.name + "-" + vendor + "\">\n";
    x += "      <subject_name>" + cert.subject + "</subject_name>\n";
    x += "      <validity><not_before>" + not_before + "</not_before><not_after>" + k.not_after +
         "</not_after></validity>\n";
    x += "      <allow_rule>\n        " + domains_xml(k) + "\n";
    const std::vector<transport::Topic> pub = transport::publishes(e.identity.role);
    if (!pub.empty())
      x += "        <publish>" + topics_xml(pub, k.ros_namespace) + "<partitions><partition>" +
           e.identity.name + "</partition></partitions></publish>\n";
    x += "        <subscribe>" + topics_xml(transport::reads(e.identity.role), k.ros_namespace) +
         "<partitions><partition>*</partition></partitions></subscribe>\n";
    x += "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n";
  }
  return x + "  </permissions>\n</dds>\n";
}

void write_file(const fs::path& path, const std::string& text, bool secret) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw BadArgument(path.string() + ": cannot be written");
  if (secret) fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write);
}

void check_destination(const KeysOptions& o) {
  const fs::path dir(o.out_dir);
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw BadArgument("--out " + o.out_dir + ": exists and is not a folder");
  if (fs::exists(KeyringPaths{dir}.table()) && !o.force)
    throw BadArgument("--out " + o.out_dir +
                      ": already holds a keyring (--force replaces it, and every process must then "
                      "get the new files)");
}

}  // namespace

int run_keys(const KeysOptions& o, std::ostream& out, std::ostream& err) {
  try {
    if (o.scenario.empty() == o.model.empty())
      throw BadArgument("give one of --scenario FILE or --model FILE");
    check_destination(o);
    const std::vector<transport::Vendor> vendors = services::registered_vendors();
    if (vendors.empty()) throw BadArgument("this build has no DDS vendor: nothing to secure");
    unsigned ranks = 0;
    for (const transport::Vendor& v : vendors) ranks = std::max(ranks, v.handshake_rank + 1U);

    std::vector<std::string> agents = agent_names(o);
    for (const std::string& a : agents) check_name(a);
    const auto now = std::chrono::system_clock::now();
    // A day back: a peer whose clock is a little behind still accepts the certificates.
    const pki::Validity validity{now - std::chrono::hours(24),
                                 now + std::chrono::hours(24) * o.days};
    Keyring keyring;
    keyring.not_after = utc(validity.not_after);
    keyring.ros_namespace = transport::normalized_namespace(o.ros_namespace);
    const KeyringPaths paths{o.out_dir};
    const pki::Credential ca =
        pki::make_authority({{"O", kOrganisation}, {"CN", "beliefguard-mission-ca"}}, validity);
    std::set<transport::ParticipantKey> keys;
    for (const Identity& id : services::mission_identities(agents, o.replicas)) {
      KeyringEntry e{id, {}};
      for (const transport::Vendor& v : vendors) {
        const pki::Subject subject = subject_in_band(id.name, v.handshake_rank, ranks);
        const pki::Credential c = pki::issue(ca, subject, validity);
        const VendorCertificate cert{pki::rfc2253(subject), pki::participant_key(subject)};
        if (!keys.insert(cert.key).second)
          throw pki::PkiError("two subjects share the participant key " +
                              services::key_hex(cert.key) + ": run keys again");
        write_file(paths.certificate(id.name, v.name), c.certificate, false);
        write_file(paths.private_key(id.name, v.name), c.private_key, true);
        e.certificates.emplace(v.name, cert);
      }
      keyring.entries.push_back(std::move(e));
    }
    write_file(paths.ca_certificate(), ca.certificate, false);
    write_file(paths.ca_key(), ca.private_key, true);
    const std::string governance = governance_xml(keyring);
    write_file(paths.governance_xml(), governance, false);
    write_file(paths.governance(), pki::smime_sign(governance, ca), false);
    for (const KeyringEntry& e : keyring.entries) {
      const std::string permissions = permissions_xml(keyring, e, utc(validity.not_before));
      write_file(paths.permissions_xml(e.identity.name), permissions, false);
      write_file(paths.permissions(e.identity.name), pki::smime_sign(permissions, ca), false);
    }
    write_file(paths.table(), services::keyring_text(keyring), false);
    out << "keys: " << keyring.entries.size() << " identities (" << agents.size() << " agents, "
        << o.replicas << " replicas, world, planner, arbiter, watch), one certificate per vendor, "
        << "valid until " << keyring.not_after << " UTC, in " << o.out_dir
        << "\n  every process: --secure " << o.out_dir
        << " (keep private/ca_key.pem off the robots)\n";
    return kExitOk;
  } catch (const BadArgument& e) {
    err << "beliefguard keys: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const InputError& e) {
    err << "beliefguard keys: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const fs::filesystem_error& e) {
    err << "beliefguard keys: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "beliefguard keys: " << e.what() << '\n';
    return kExitFailure;
  }
}

}  // namespace beliefguard::cli
