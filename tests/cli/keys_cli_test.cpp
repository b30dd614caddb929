// `beliefguard keys`: the keyring it writes, checked with the openssl command line (an independent
// reader of the certificates, subjects and signatures), and its refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;

const std::string kScenario = testing::repo_path_unquoted("deploy/scenarios/subt-12x12.yaml");

std::string sh(const std::string& command) {
  const fs::path out = testing::scratch_dir() / "sh.out";
  const int status = std::system((command + " > '" + out.string() + "' 2>&1").c_str());
  std::string text = testing::slurp(out);
  if (status != 0) text = "FAILED(" + std::to_string(status) + "): " + text;
  return text;
}

// What `openssl smime -verify` says of a signed document: "Verification successful" and the signed
// text (S/MIME's canonical CRLF line ends turned back into LF), or its failure.
std::string verified_text(const fs::path& ca, const fs::path& p7s) {
  std::string text =
      sh("openssl smime -verify -text -CAfile '" + ca.string() + "' -in '" + p7s.string() + "'");
  std::string out;
  for (const char c : text)
    if (c != '\r') out += c;
  return out;
}

fs::path make_keyring(const std::string& name) {
  const fs::path dir = testing::scratch_dir() / name;
  fs::remove_all(dir);
  const testing::CliRun r = testing::run_cli("keys --scenario " + kScenario +
                                             " --replicas 2 --days 30 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("9 identities"), std::string::npos) << r.out;
  return dir;
}

TEST(KeysCli, EveryIdentityHasACertificatePerVendorSignedByTheMissionCa) {
  const fs::path dir = make_keyring("keys-ok");
  const nlohmann::json keyring = nlohmann::json::parse(testing::slurp(dir / "keyring.json"));
  std::vector<std::string> names;
  for (const auto& id : keyring["identities"]) names.push_back(id["name"]);
  EXPECT_EQ(names,
            (std::vector<std::string>{"world", "agent-uav", "agent-flipper", "agent-segway",
                                      "belief-0", "belief-1", "planner", "arbiter", "watch"}));
  const std::string ca = (dir / "ca_cert.pem").string();
  for (const auto& id : keyring["identities"]) {
    const std::string name = id["name"];
    for (const auto& [vendor, cert] : id["certificates"].items()) {
      const fs::path pem = dir / name / vendor / "cert.pem";
      EXPECT_EQ(sh("openssl verify -CAfile '" + ca + "' '" + pem.string() + "'"),
                pem.string() + ": OK\n");
      // The subject the permissions name is the certificate's, in RFC 2253 form.
      EXPECT_EQ(sh("openssl x509 -noout -subject -nameopt RFC2253 -in '" + pem.string() + "'"),
                "subject=" + cert["subject"].get<std::string>() + "\n");
      EXPECT_EQ(fs::status(dir / name / vendor / "key.pem").permissions() & fs::perms::others_read,
                fs::perms::none)
          << "a private key is the owner's only";
      // Cyclone DDS participants must start every mixed handshake: their keys sort lower.
      const std::string key = cert["participant_key"];
      const int first = std::stoi(key.substr(0, 2), nullptr, 16);
      if (vendor == "cyclonedds") {
        EXPECT_LT(first, 0xc0) << name;
      } else {
        EXPECT_GE(first, 0xc0) << name;
      }
    }
    // The permissions are signed by the CA, and the signed text is the XML beside it.
    const fs::path p7s = dir / name / "permissions.p7s";
    EXPECT_EQ(verified_text(ca, p7s),
              "Verification successful\n" + testing::slurp(dir / name / "permissions.xml"));
  }
  EXPECT_EQ(verified_text(ca, dir / "governance.p7s"),
            "Verification successful\n" + testing::slurp(dir / "governance.xml"));
}

TEST(KeysCli, PermissionsGrantEachRoleOnlyItsTopicsInItsOwnPartition) {
  const fs::path dir = make_keyring("keys-roles");
  const std::string arbiter = testing::slurp(dir / "arbiter" / "permissions.xml");
  EXPECT_NE(arbiter.find("<publish><topics><topic>rt/beliefguard/command</topic>"),
            std::string::npos)
      << arbiter;
  EXPECT_NE(arbiter.find("<partitions><partition>arbiter</partition></partitions></publish>"),
            std::string::npos);
  const std::string uav = testing::slurp(dir / "agent-uav" / "permissions.xml");
  const std::string uav_publish =
      uav.substr(uav.find("<publish>"), uav.find("</publish>") - uav.find("<publish>"));
  EXPECT_EQ(uav_publish.find("command"), std::string::npos) << uav_publish;
  EXPECT_NE(uav_publish.find("rt/beliefguard/observation"), std::string::npos);
  EXPECT_NE(uav_publish.find("<partition>agent-uav</partition>"), std::string::npos);
  const std::string watch = testing::slurp(dir / "watch" / "permissions.xml");
  EXPECT_EQ(watch.find("<publish>"), std::string::npos) << "the observer publishes nothing";
  EXPECT_NE(watch.find("<default>DENY</default>"), std::string::npos);
}

// A keyring for missions under a namespace names its topics there (ROS 2's /diagnostics aside),
// and says so in keyring.json.
TEST(KeysCli, UnderANamespaceThePermissionsNameTheNamespacedTopics) {
  const fs::path dir = testing::scratch_dir() / "keys-namespace";
  fs::remove_all(dir);
  const testing::CliRun r =
      testing::run_cli("keys --scenario " + kScenario +
                       " --replicas 1 --namespace /site2/team_b --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string arbiter = testing::slurp(dir / "arbiter" / "permissions.xml");
  EXPECT_NE(arbiter.find("<topic>rt/site2/team_b/beliefguard/command</topic>"), std::string::npos)
      << arbiter;
  EXPECT_NE(arbiter.find("<topic>rt/diagnostics</topic>"), std::string::npos) << arbiter;
  EXPECT_EQ(arbiter.find("<topic>rt/beliefguard/"), std::string::npos) << arbiter;
  const nlohmann::json table = nlohmann::json::parse(testing::slurp(dir / "keyring.json"));
  EXPECT_EQ(table["namespace"], "site2/team_b");
  const testing::CliRun bad =
      testing::run_cli("keys --scenario " + kScenario + " --namespace 9lives --out " +
                       (testing::scratch_dir() / "keys-ns-bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("starting with a digit"), std::string::npos) << bad.err;
}

TEST(KeysCli, RefusesToOverwriteAKeyringAndBadArguments) {
  const fs::path dir = make_keyring("keys-again");
  testing::CliRun r = testing::run_cli("keys --scenario " + kScenario + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already holds a keyring (--force replaces it"), std::string::npos) << r.err;
  r = testing::run_cli("keys --scenario " + kScenario + " --force --out " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = testing::run_cli("keys --out " + (testing::scratch_dir() / "keys-none").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give one of --scenario FILE or --model FILE"), std::string::npos) << r.err;
  r = testing::run_cli("keys --scenario " + kScenario + " --days 0 --out " +
                       (testing::scratch_dir() / "keys-days").string());
  EXPECT_EQ(r.exit_code, 2);
}

TEST(KeysCli, AFlatModelsAgentsBecomeIdentities) {
  const fs::path dir = testing::scratch_dir() / "keys-tiger";
  fs::remove_all(dir);
  const testing::CliRun r =
      testing::run_cli("keys --model " + std::string(BELIEFGUARD_TEST_DATA_DIR) +
                       "/cli/tiger.pomdp --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "agent-0" / "fastdds" / "cert.pem"));
  EXPECT_TRUE(fs::exists(dir / "belief-3" / "permissions.p7s"));
}

}  // namespace
}  // namespace beliefguard
