// The arbiter's views for ROS 2 tools, against hand-worked maps and markers: the map's rows run
// south to north (a flip of the grid's), percentages round, and a step's markers clear the step
// before and show each changed robot's nominal and commanded move.
#include "ros_views.hpp"

#include <gtest/gtest.h>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/transport/receipt.hpp"
#include "mission_fixture.hpp"

namespace beliefguard::services {
namespace {

using transport::ros::Marker;

TEST(RosViews, TheMapIsTheGridFlippedNorthUpInPercent) {
  sim::MapView view;
  view.width = 3;
  view.height = 2;
  // grid row y = 0 (north) first, as the grid numbers its cells
  view.uninhabitable = {0.0, 0.004, 0.006, 0.5, 0.996, 1.0};
  const transport::OccupancyGridMsg m = occupancy_grid(view, {12, 34});
  EXPECT_EQ(m.info.width, 3U);
  EXPECT_EQ(m.info.height, 2U);
  EXPECT_EQ(m.info.resolution, 1.0F);
  EXPECT_EQ(m.header.frame_id, "map");
  EXPECT_EQ(m.header.stamp, (transport::ros::Time{12, 34}));
  // OccupancyGrid row 0 is the south row (grid y = 1)
  EXPECT_EQ(m.data, (std::vector<std::int8_t>{50, 100, 100, 0, 0, 1}));
  EXPECT_TRUE(transport::validate(m).empty()) << transport::validate(m);
}

struct Fixture {
  GridScenario scenario = load_scenario(testing::repo_path("deploy/scenarios/subt-12x12.yaml"));
  std::unique_ptr<sim::GridMissionModel> model = testing::grid_mission(scenario);
  sim::MapView view = *model->map_view(*model->prior());
};

TEST(RosViews, AStepThatKeptItsProposalOnlyClearsTheStepBefore) {
  const Fixture f;
  StepDecision d;
  d.step = 4;
  d.proposed = 17;
  d.taken = 17;
  const transport::MarkerArrayMsg m = intervention_markers(*f.model, f.view, d, {});
  ASSERT_EQ(m.markers.size(), 1U);
  EXPECT_EQ(m.markers[0].action, Marker::kDeleteAll);
}

TEST(RosViews, AnInterventionShowsTheNominalAndTheCommandedMoveOfEachChangedRobot) {
  const Fixture f;
  const sim::GridMissionModel& model = *f.model;
  // Robot 2 proposed east, commanded stay; robots 0 and 1 keep north and south.
  StepDecision d;
  d.step = 7;
  d.proposed = model.joint_action({1, 2, 3});
  d.taken = model.joint_action({1, 2, 0});
  d.reason = "east would leave the segway's cell unsafe";
  const transport::MarkerArrayMsg m = intervention_markers(model, f.view, d, {5, 6});
  ASSERT_EQ(m.markers.size(), 5U);  // clear, nominal, commanded, robot text, step text
  EXPECT_EQ(m.markers[0].action, Marker::kDeleteAll);
  const grid::GridMap& map = model.grid().map();
  const std::size_t cell = f.view.robot_cells[2];
  const auto centre = [&](std::size_t c) {
    return transport::ros::Point{map.x(static_cast<grid::Cell>(c)) + 0.5,
                                 map.height() - 1 - map.y(static_cast<grid::Cell>(c)) + 0.5, 0.2};
  };
  const Marker& nominal = m.markers[1];
  EXPECT_EQ(nominal.type, Marker::kArrow);
  ASSERT_EQ(nominal.points.size(), 2U);
  EXPECT_EQ(nominal.points[0], centre(cell));
  EXPECT_EQ(nominal.points[1],
            centre(map.target(static_cast<grid::Cell>(cell), grid::Move::kEast)));
  EXPECT_GT(nominal.color.r, nominal.color.g) << "the nominal move is red";
  const Marker& commanded = m.markers[2];
  EXPECT_EQ(commanded.type, Marker::kSphere) << "a stay";
  EXPECT_EQ(commanded.pose.position, centre(cell));
  EXPECT_GT(commanded.color.g, commanded.color.r) << "the commanded move is green";
  EXPECT_EQ(m.markers[3].type, Marker::kTextViewFacing);
  EXPECT_EQ(m.markers[3].text, model.agent_names()[2] + ": east → stay");
  EXPECT_EQ(m.markers[4].text, "step 7: east would leave the segway's cell unsafe");
  for (const Marker& marker : m.markers) {
    EXPECT_EQ(marker.header.frame_id, "map");
    EXPECT_EQ(marker.header.stamp, (transport::ros::Time{5, 6}));
  }
  EXPECT_TRUE(transport::validate(m).empty()) << transport::validate(m);
}

TEST(RosViews, AFallbackWithoutAProposalShowsItsReasonOnly) {
  const Fixture f;
  sim::MapView robotless = f.view;
  robotless.robot_cells.clear();
  StepDecision d;
  d.step = 2;
  d.taken = 0;
  d.fallback = true;
  d.reason = "late: the proposal of step 2 did not arrive within 5000 ms";
  const transport::MarkerArrayMsg m = intervention_markers(*f.model, robotless, d, {});
  ASSERT_EQ(m.markers.size(), 2U);
  EXPECT_EQ(m.markers[1].text, "step 2: " + d.reason);
}

}  // namespace
}  // namespace beliefguard::services
