// ROS 2 names for the project's topics: a mission's topics may live under a ROS 2 namespace, so
// several missions share one DDS domain (rt/NS/beliefguard/<name>). No vendor headers.
#pragma once

#include <string>
#include <string_view>

#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport {

/// Why `ns` is not a ROS 2 namespace, "" when it is: tokens of letters, digits and underscores
/// separated by '/', none empty or starting with a digit, no "__", no trailing '/'; one leading
/// '/' (fully qualified) is allowed. The empty namespace is the default (topic_name()).
std::string ros_namespace_error(std::string_view ns);

/// `ns` (a valid namespace) without its leading '/': "/team_a" and "team_a" are one namespace.
std::string normalized_namespace(std::string_view ns);

/// The DDS topic of `t` under namespace `ns` (normalized_namespace()): "rt/NS/beliefguard/belief",
/// or topic_name(t) when `ns` is empty; ROS 2's one /diagnostics topic (kDiagnostics) whatever
/// `ns`.
std::string dds_topic_name(Topic t, std::string_view ns);

/// The name of a process's diagnostic status: "NS/beliefguard/<process>", or
/// "beliefguard/<process>" without a namespace (the diagnostics aggregator groups by these paths).
std::string diagnostic_name(std::string_view ns, std::string_view process);

/// Whether diagnostic status `name` is `process`'s under some namespace (diagnostic_name()).
bool names_process(std::string_view name, std::string_view process);

}  // namespace beliefguard::transport
