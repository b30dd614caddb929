#include "beliefguard/transport/ros_names.hpp"

namespace beliefguard::transport {

std::string ros_namespace_error(std::string_view ns) {
  const std::string shown = "namespace '" + std::string(ns) + "'";
  std::string_view rest = ns;
  if (!rest.empty() && rest.front() == '/') rest.remove_prefix(1);
  if (rest.empty()) return ns.empty() ? "" : shown + " names no token (use '' for none)";
  if (rest.back() == '/') return shown + " ends with '/'";
  std::size_t token_start = 0;
  for (std::size_t i = 0; i <= rest.size(); ++i) {
    if (i == rest.size() || rest[i] == '/') {
      if (i == token_start) return shown + " has an empty token ('//')";
      if (rest[token_start] >= '0' && rest[token_start] <= '9')
        return shown + " has a token starting with a digit ('" +
               std::string(rest.substr(token_start, i - token_start)) + "')";
      token_start = i + 1;
      continue;
    }
    const char c = rest[i];
    const bool word =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!word)
      return shown + " has '" + std::string(1, c) +
             "': ROS 2 names take letters, digits, '_' and '/' only";
    if (c == '_' && i + 1 < rest.size() && rest[i + 1] == '_') return shown + " has '__'";
  }
  return "";
}

std::string normalized_namespace(std::string_view ns) {
  if (!ns.empty() && ns.front() == '/') ns.remove_prefix(1);
  return std::string(ns);
}

std::string dds_topic_name(Topic t, std::string_view ns) {
  if (ns.empty() || t == Topic::kDiagnostics) return topic_name(t);
  return "rt/" + std::string(ns) + "/beliefguard/" + short_name(t);
}

std::string diagnostic_name(std::string_view ns, std::string_view process) {
  std::string name = ns.empty() ? std::string() : std::string(ns) + "/";
  return name + "beliefguard/" + std::string(process);
}

bool names_process(std::string_view name, std::string_view process) {
  const std::string tail = "beliefguard/" + std::string(process);
  if (name.size() < tail.size() || name.substr(name.size() - tail.size()) != tail) return false;
  return name.size() == tail.size() || name[name.size() - tail.size() - 1] == '/';
}

}  // namespace beliefguard::transport
