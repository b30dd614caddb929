// The arbiter's views for ROS 2 tools: the map and the interventions.
#include "ros_views.hpp"

#include <algorithm>
#include <cmath>

namespace beliefguard::services {
namespace {

using transport::ros::ColorRGBA;
using transport::ros::Marker;
using transport::ros::Point;

/// The centre of grid cell `c` in the map frame, `z` above the ground.
Point centre(const sim::MapView& view, std::size_t c, double z = 0.0) {
  const auto width = static_cast<std::size_t>(view.width);
  const std::size_t column = c % width;
  const std::size_t row = c / width;  // the grid's row, north first
  const auto x = static_cast<double>(column);
  const auto y = static_cast<double>(row);
  return {(x + 0.5) * kMapResolution, (view.height - 1 - y + 0.5) * kMapResolution, z};
}

Marker marker(transport::ros::Time stamp, std::int32_t id, std::int32_t type, ColorRGBA color) {
  Marker m;
  m.header = {stamp, kMapFrame};
  m.ns = "beliefguard/interventions";
  m.id = id;
  m.type = type;
  m.action = Marker::kAdd;
  m.color = color;
  return m;
}

constexpr ColorRGBA kNominal{0.9F, 0.1F, 0.1F, 0.9F};
constexpr ColorRGBA kCommanded{0.1F, 0.8F, 0.2F, 0.9F};
constexpr ColorRGBA kText{1.0F, 1.0F, 1.0F, 1.0F};
constexpr double kArrowHeight = 0.2;  // above the map, so the arrows are not hidden in it

/// The move from `from` to `to`: an arrow, or a sphere on the cell when they are one (a stay).
Marker move_marker(const sim::MapView& view,
                   std::size_t from,
                   std::size_t to,
                   transport::ros::Time stamp,
                   std::int32_t id,
                   ColorRGBA color) {
  if (from == to) {
    Marker m = marker(stamp, id, Marker::kSphere, color);
    m.pose.position = centre(view, from, kArrowHeight);
    m.scale = {0.4 * kMapResolution, 0.4 * kMapResolution, 0.4 * kMapResolution};
    return m;
  }
  Marker m = marker(stamp, id, Marker::kArrow, color);
  m.points = {centre(view, from, kArrowHeight), centre(view, to, kArrowHeight)};
  m.scale = {0.12 * kMapResolution, 0.25 * kMapResolution, 0.3 * kMapResolution};  // shaft, head
  return m;
}

Marker text_marker(Point at, std::string text, transport::ros::Time stamp, std::int32_t id) {
  Marker m = marker(stamp, id, Marker::kTextViewFacing, kText);
  m.pose.position = at;
  m.scale.z = 0.5 * kMapResolution;  // the letters' height
  m.text = std::move(text);
  return m;
}

}  // namespace

transport::OccupancyGridMsg occupancy_grid(const sim::MapView& view, transport::ros::Time stamp) {
  transport::OccupancyGridMsg m;
  m.header = {stamp, kMapFrame};
  m.info.map_load_time = stamp;
  m.info.resolution = kMapResolution;
  m.info.width = static_cast<std::uint32_t>(view.width);
  m.info.height = static_cast<std::uint32_t>(view.height);
  m.data.resize(view.uninhabitable.size());
  const auto width = static_cast<std::size_t>(view.width);
  for (std::size_t c = 0; c < view.uninhabitable.size(); ++c) {
    const std::size_t x = c % width;
    const std::size_t y = c / width;
    const std::size_t row = static_cast<std::size_t>(view.height) - 1 - y;
    const double percent = std::round(100.0 * view.uninhabitable[c]);
    m.data[row * width + x] = static_cast<std::int8_t>(std::clamp(percent, 0.0, 100.0));
  }
  return m;
}

transport::MarkerArrayMsg intervention_markers(const sim::MissionModel& model,
                                               const sim::MapView& view,
                                               const StepDecision& decision,
                                               transport::ros::Time stamp) {
  transport::MarkerArrayMsg out;
  Marker clear = marker(stamp, 0, Marker::kArrow, {});
  clear.action = Marker::kDeleteAll;
  out.markers.push_back(std::move(clear));
  std::int32_t id = 1;
  for (std::size_t robot = 0; decision.proposed && robot < view.robot_cells.size(); ++robot) {
    const std::size_t nominal = model.local_action(*decision.proposed, robot);
    const std::size_t taken = model.local_action(decision.taken, robot);
    if (nominal == taken) continue;
    const std::size_t cell = view.robot_cells[robot];
    out.markers.push_back(
        move_marker(view, cell, view.aims[robot][nominal], stamp, id++, kNominal));
    out.markers.push_back(
        move_marker(view, cell, view.aims[robot][taken], stamp, id++, kCommanded));
    out.markers.push_back(text_marker(centre(view, cell, 1.0),
                                      model.agent_names()[robot] + ": " +
                                          model.local_action_name(robot, nominal) + " → " +
                                          model.local_action_name(robot, taken),
                                      stamp, id++));
  }
  if (out.markers.size() > 1 || decision.fallback) {
    const Point above{0.5 * view.width * kMapResolution, (view.height + 1.0) * kMapResolution, 1.0};
    out.markers.push_back(text_marker(
        above, "step " + std::to_string(decision.step) + ": " + decision.reason, stamp, id++));
  }
  return out;
}

}  // namespace beliefguard::services
