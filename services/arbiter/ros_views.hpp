// What the arbiter shows ROS 2 tools of each step (rviz): the belief's map as a
// nav_msgs/OccupancyGrid and the step's interventions as a visualization_msgs/MarkerArray. The
// grid's rows run north to south and ROS 2's map frame's y runs south to north, so grid cell (x, y)
// is map cell (x, height − 1 − y), its centre at ((x + ½)·r, (height − 1 − y + ½)·r) in frame
// `map`, r = kMapResolution: north is up in rviz as in the mission's pictures.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/ros_messages.hpp"

namespace beliefguard::services {

inline constexpr const char* kMapFrame = "map";
inline constexpr float kMapResolution = 1.0F;  // metres per cell

/// The map of `view`: each cell's P(uninhabitable) in percent, rounded (walls 100).
transport::OccupancyGridMsg occupancy_grid(const sim::MapView& view, transport::ros::Time stamp);

/// What one step's decision changed, for its markers.
struct StepDecision {
  std::size_t step = 0;
  std::optional<std::size_t> proposed;  // the nominal joint action, if one arrived
  std::size_t taken = 0;                // the commanded one
  bool fallback = false;                // the scenario's fallback (late or inconsistent input)
  std::string reason;                   // the decision's report
};

/// The markers of one step: a DELETEALL (the step before's go), then for each robot whose move was
/// changed an arrow of the nominal move (red), one of the commanded move (green; a sphere for a
/// stay) and a text "<robot>: <nominal> → <commanded>" above it, the robots where `view` has them;
/// and, when any was changed or the fallback was commanded, the step and the reason as a text
/// above the map.
transport::MarkerArrayMsg intervention_markers(const sim::MissionModel& model,
                                               const sim::MapView& view,
                                               const StepDecision& decision,
                                               transport::ros::Time stamp);

}  // namespace beliefguard::services
