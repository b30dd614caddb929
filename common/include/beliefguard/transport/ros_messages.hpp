// ROS 2's own message types that the project publishes for ROS 2 tools (rviz, `ros2 topic echo`,
// the diagnostics aggregator), as plain C++ values: each mirrors its ROS 2 message field for field
// (idl/<package>/msg/, the layout of ROS 2 Humble and later), so the bytes on the wire are what a
// ROS 2 node of that type reads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace beliefguard::transport::ros {

/// builtin_interfaces/Time: seconds and nanoseconds since the epoch (wall clock).
struct Time {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  bool operator==(const Time&) const = default;
};
/// Now, as ROS 2 stamps a message (the system clock since the epoch).
Time wall_clock_now();

/// builtin_interfaces/Duration.
struct Duration {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  bool operator==(const Duration&) const = default;
};
/// std_msgs/Header.
struct Header {
  Time stamp;
  std::string frame_id;
  bool operator==(const Header&) const = default;
};
/// geometry_msgs/Point.
struct Point {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  bool operator==(const Point&) const = default;
};
/// geometry_msgs/Vector3.
struct Vector3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  bool operator==(const Vector3&) const = default;
};
/// geometry_msgs/Quaternion (the identity by default, as in ROS 2).
struct Quaternion {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double w = 1.0;
  bool operator==(const Quaternion&) const = default;
};
/// geometry_msgs/Pose.
struct Pose {
  Point position;
  Quaternion orientation;
  bool operator==(const Pose&) const = default;
};
/// std_msgs/ColorRGBA.
struct ColorRGBA {
  float r = 0.0F;
  float g = 0.0F;
  float b = 0.0F;
  float a = 0.0F;
  bool operator==(const ColorRGBA&) const = default;
};
/// nav_msgs/MapMetaData.
struct MapMetaData {
  Time map_load_time;
  float resolution = 0.0F;  // metres per cell
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  Pose origin;  // of cell (0, 0)'s corner
  bool operator==(const MapMetaData&) const = default;
};
/// sensor_msgs/CompressedImage (a marker's texture only).
struct CompressedImage {
  Header header;
  std::string format;
  std::vector<std::uint8_t> data;
  bool operator==(const CompressedImage&) const = default;
};
/// visualization_msgs/UVCoordinate.
struct UVCoordinate {
  float u = 0.0F;
  float v = 0.0F;
  bool operator==(const UVCoordinate&) const = default;
};
/// visualization_msgs/MeshFile.
struct MeshFile {
  std::string filename;
  std::vector<std::uint8_t> data;
  bool operator==(const MeshFile&) const = default;
};
/// visualization_msgs/Marker.
struct Marker {
  // type
  static constexpr std::int32_t kArrow = 0;
  static constexpr std::int32_t kSphere = 2;
  static constexpr std::int32_t kTextViewFacing = 9;
  // action
  static constexpr std::int32_t kAdd = 0;
  static constexpr std::int32_t kDeleteAll = 3;

  Header header;
  std::string ns;
  std::int32_t id = 0;
  std::int32_t type = kArrow;
  std::int32_t action = kAdd;
  Pose pose;
  Vector3 scale;
  ColorRGBA color;
  Duration lifetime;  // 0: until replaced or deleted
  bool frame_locked = false;
  std::vector<Point> points;  // ARROW: start and end
  std::vector<ColorRGBA> colors;
  std::string texture_resource;
  CompressedImage texture;
  std::vector<UVCoordinate> uv_coordinates;
  std::string text;  // TEXT_VIEW_FACING
  std::string mesh_resource;
  MeshFile mesh_file;
  bool mesh_use_embedded_materials = false;
  bool operator==(const Marker&) const = default;
};
/// diagnostic_msgs/KeyValue.
struct KeyValue {
  std::string key;
  std::string value;
  bool operator==(const KeyValue&) const = default;
};
/// diagnostic_msgs/DiagnosticStatus.
struct DiagnosticStatus {
  static constexpr std::uint8_t kOk = 0;
  static constexpr std::uint8_t kWarn = 1;
  static constexpr std::uint8_t kError = 2;
  static constexpr std::uint8_t kStale = 3;
  std::uint8_t level = kOk;
  std::string name;         // "beliefguard/<process>", under the mission's namespace
  std::string message;      // one line
  std::string hardware_id;  // the host
  std::vector<KeyValue> values;
  bool operator==(const DiagnosticStatus&) const = default;
};

}  // namespace beliefguard::transport::ros

namespace beliefguard::transport {

/// arbiter → ROS 2 tools (nav_msgs/OccupancyGrid): the belief b^t of a grid mission as a map, each
/// cell its probability of being uninhabitable in percent (walls 100).
struct OccupancyGridMsg {
  ros::Header header;
  ros::MapMetaData info;
  std::vector<std::int8_t> data;  // row-major from cell (0, 0): width · height, each 0..100 or -1
  bool operator==(const OccupancyGridMsg&) const = default;
};

/// arbiter → ROS 2 tools (visualization_msgs/MarkerArray): each step's interventions, after one
/// DELETEALL that clears the step before.
struct MarkerArrayMsg {
  std::vector<ros::Marker> markers;
  bool operator==(const MarkerArrayMsg&) const = default;
};

/// every process → ROS 2 tools (diagnostic_msgs/DiagnosticArray on /diagnostics): its health with
/// the counters it keeps.
struct DiagnosticArrayMsg {
  ros::Header header;
  std::vector<ros::DiagnosticStatus> status;
  bool operator==(const DiagnosticArrayMsg&) const = default;
};

}  // namespace beliefguard::transport
