// `beliefguard keys`: a mission's DDS Security material (services/runtime/keyring.hpp): the CA, one
// identity per process with one certificate per vendor, the governance document and one
// permissions document per identity, signed.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace beliefguard::cli {

struct KeysOptions {
  std::string scenario;  // a grid scenario, or
  std::string model;     // a .pomdp/.dpomdp model: the agents' identities follow its agents
  std::string out_dir;
  std::uint32_t days = 365;    // validity of certificates and permissions from now
  std::uint32_t replicas = 4;  // belief-0 … belief-(replicas−1)
  bool force = false;          // replace an existing keyring in out_dir
  std::string ros_namespace;   // the missions' --namespace: the permissions name its topics
};

/// 0 written, 2 bad input (files, names, an existing keyring without --force), 1 a libcrypto
/// failure.
int run_keys(const KeysOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
