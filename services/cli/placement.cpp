// Reads placement files and puts a child's command line into its namespace (ip netns exec).
#include "placement.hpp"

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace beliefguard::cli {
namespace {

namespace fs = std::filesystem;

// posix_spawn does not search PATH, and sbin is often not on a user's PATH.
std::string find_ip() {
  std::vector<fs::path> dirs;
  if (const char* path = std::getenv("PATH")) {
    std::stringstream s(path);
    for (std::string d; std::getline(s, d, ':');)
      if (!d.empty()) dirs.emplace_back(d);
  }
  for (const char* d : {"/usr/sbin", "/sbin", "/usr/bin", "/bin"}) dirs.emplace_back(d);
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::is_regular_file(d / "ip", ec)) return (d / "ip").string();
  }
  throw std::runtime_error(
      "placement: ip(8) not found on PATH or in /usr/sbin, /sbin (Debian package iproute2)");
}

}  // namespace

Placement read_placement(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("placement file " + path + ": cannot be read");
  static const std::regex line_re(R"(^\s*(\S+)\s+(\S+)\s*$)");
  static const std::regex process_re(
      R"(^(world|planner|arbiter|belief-[0-9]+|agent-[A-Za-z0-9_-]+)$)");
  static const std::regex netns_re(R"(^[A-Za-z0-9_.-]{1,64}$)");
  Placement p;
  p.file = path;
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    const std::string where = path + ":" + std::to_string(n);
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::smatch m;
    if (!std::regex_match(line, m, line_re))
      throw std::runtime_error(where + ": '" + line + "': expected PROCESS NAMESPACE");
    const std::string process = m[1], ns = m[2];
    if (!std::regex_match(process, process_re))
      throw std::runtime_error(where + ": process '" + process +
                               "': expected world, planner, arbiter, belief-<k> or agent-<robot>");
    if (!std::regex_match(ns, netns_re))
      throw std::runtime_error(where + ": namespace '" + ns + "': not a namespace name");
    if (p.netns.count(process))
      throw std::runtime_error(where + ": process '" + process + "' placed twice");
    std::error_code ec;
    if (!fs::exists(fs::path("/run/netns") / ns, ec) &&
        !fs::exists(fs::path("/var/run/netns") / ns, ec))
      throw std::runtime_error(where + ": namespace '" + ns +
                               "' does not exist (deploy/netns/netns.sh up PREFIX)");
    p.netns.emplace(process, ns);
  }
  if (p.netns.empty()) throw std::runtime_error("placement file " + path + ": places no process");
  return p;
}

void place(const Placement& placement, const std::string& process, std::vector<std::string>& argv) {
  const auto it = placement.netns.find(process);
  if (it == placement.netns.end())
    throw std::runtime_error("placement file " + placement.file + ": no host for process '" +
                             process + "'");
  static const std::string ip = find_ip();
  argv.insert(argv.begin(), {ip, "netns", "exec", it->second});
}

}  // namespace beliefguard::cli
