// What ROS 2's tools see of a live mission, read as they read it: plain Cyclone DDS and Fast DDS
// participants with ROS 2's type names and QoS (rviz's map display: transient local; the markers
// and /diagnostics: ROS 2's default, deeper), nothing of the project's transport. Every map is
// the belief of a decided step, computed here from the mission replayed in this process; every
// marker array is that step's interventions; every process reports its health, and the arbiter
// ends with its counters.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "beliefguard/config/scenario.hpp"
#include "beliefguard/sim/mission.hpp"
#include "beliefguard/transport/transport.hpp"
#include "cyclonedds_types/beliefguard/msg/Clock.h"
#include "cyclonedds_types/beliefguard/msg/Proposal.h"
#include "cyclonedds_types/diagnostic_msgs/msg/DiagnosticArray.h"
#include "cyclonedds_types/nav_msgs/msg/OccupancyGrid.h"
#include "cyclonedds_types/visualization_msgs/msg/MarkerArray.h"
#include "fastdds_in_one_process.hpp"
#include "fastdds_types/diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "fastdds_types/nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "fastdds_types/visualization_msgs/msg/MarkerArrayPubSubTypes.h"
#include "run_is_simulate.hpp"

namespace beliefguard {
namespace {

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

const std::string kNamespace = "team_a";
const std::string kMapTopic = "rt/" + kNamespace + "/beliefguard/map";
const std::string kMarkersTopic = "rt/" + kNamespace + "/beliefguard/interventions";
const std::string kDiagnosticsTopic = "rt/diagnostics";

// What a tool keeps of each sample, the same from either vendor.
struct SeenMap {
  std::uint32_t width = 0, height = 0;
  float resolution = 0.0F;
  std::string frame;
  std::vector<std::int8_t> data;
};
struct SeenMarker {
  std::int32_t action = 0, type = 0;
  std::string frame, text;
  std::vector<std::pair<double, double>> points;  // x, y
};
struct SeenStatus {
  std::uint8_t level = 0;
  std::string name, message, hardware_id;
  std::map<std::string, std::string> values;
};
struct Seen {
  std::vector<SeenMap> maps;
  std::vector<std::vector<SeenMarker>> marker_arrays;
  std::vector<SeenStatus> statuses;
};

// ---- a ROS 2 tool on Cyclone DDS (as rmw_cyclonedds reads)

dds_qos_t* ros_qos(bool transient_local, std::int32_t depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q,
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

class CycloneTool {
 public:
  explicit CycloneTool(std::uint32_t domain)
      : pp_(dds_create_participant(domain, nullptr, nullptr)) {
    EXPECT_GT(pp_, 0) << dds_strretcode(pp_);
    map_ = reader(&nav_msgs_msg_dds__OccupancyGrid__desc, kMapTopic, true, 1);
    markers_ = reader(&visualization_msgs_msg_dds__MarkerArray__desc, kMarkersTopic, false, 1000);
    diagnostics_ =
        reader(&diagnostic_msgs_msg_dds__DiagnosticArray__desc, kDiagnosticsTopic, false, 1000);
  }
  ~CycloneTool() { dds_delete(pp_); }
  CycloneTool(const CycloneTool&) = delete;
  CycloneTool& operator=(const CycloneTool&) = delete;

  void poll(Seen& seen) {
    take<nav_msgs_msg_dds__OccupancyGrid_>(map_, [&](const auto& m) {
      seen.maps.push_back(
          {m.info.width, m.info.height, m.info.resolution, m.header.frame_id,
           std::vector<std::int8_t>(m.data._buffer, m.data._buffer + m.data._length)});
    });
    take<visualization_msgs_msg_dds__MarkerArray_>(markers_, [&](const auto& a) {
      std::vector<SeenMarker> markers;
      for (std::uint32_t i = 0; i < a.markers._length; ++i) {
        const auto& m = a.markers._buffer[i];
        SeenMarker s{m.action, m.type, m.header.frame_id, m.text, {}};
        for (std::uint32_t k = 0; k < m.points._length; ++k)
          s.points.emplace_back(m.points._buffer[k].x, m.points._buffer[k].y);
        markers.push_back(std::move(s));
      }
      seen.marker_arrays.push_back(std::move(markers));
    });
    take<diagnostic_msgs_msg_dds__DiagnosticArray_>(diagnostics_, [&](const auto& a) {
      for (std::uint32_t i = 0; i < a.status._length; ++i) {
        const auto& st = a.status._buffer[i];
        SeenStatus s{st.level, st.name, st.message, st.hardware_id, {}};
        for (std::uint32_t k = 0; k < st.values._length; ++k)
          s.values[st.values._buffer[k].key] = st.values._buffer[k].value;
        seen.statuses.push_back(std::move(s));
      }
    });
  }

 private:
  dds_entity_t reader(const dds_topic_descriptor_t* desc,
                      const std::string& name,
                      bool transient_local,
                      std::int32_t depth) {
    const dds_entity_t topic = dds_create_topic(pp_, desc, name.c_str(), nullptr, nullptr);
    EXPECT_GT(topic, 0) << name << ": " << dds_strretcode(topic);
    dds_qos_t* qos = ros_qos(transient_local, depth);
    const dds_entity_t r = dds_create_reader(pp_, topic, qos, nullptr);
    dds_delete_qos(qos);
    EXPECT_GT(r, 0) << name << ": " << dds_strretcode(r);
    return r;
  }

  template <typename C, typename F>
  static void take(dds_entity_t reader, F&& f) {
    for (;;) {
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i)
        if (infos[i].valid_data) f(*static_cast<const C*>(samples[i]));
      dds_return_loan(reader, samples, n);
    }
  }

  dds_entity_t pp_;
  dds_entity_t map_ = 0, markers_ = 0, diagnostics_ = 0;
};

// ---- a ROS 2 tool on Fast DDS (as rmw_fastrtps reads)

class FastTool {
 public:
  explicit FastTool(std::uint32_t domain) {
    fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
    const std::string file = std::string(BELIEFGUARD_QOS_DIR) + "/fastdds.xml";
    EXPECT_EQ(factory->load_XML_profiles_file(file), ReturnCode_t::RETCODE_OK) << file;
    fdds::DomainParticipantQos pqos;
    EXPECT_EQ(factory->get_participant_qos_from_profile("beliefguard.participant.loopback", pqos),
              ReturnCode_t::RETCODE_OK);
    participant_ = factory->create_participant(domain, pqos);
    EXPECT_NE(participant_, nullptr);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    map_ = reader(new nav_msgs::msg::OccupancyGridPubSubType(), kMapTopic, true, 1);
    markers_ =
        reader(new visualization_msgs::msg::MarkerArrayPubSubType(), kMarkersTopic, false, 1000);
    diagnostics_ = reader(new diagnostic_msgs::msg::DiagnosticArrayPubSubType(), kDiagnosticsTopic,
                          false, 1000);
  }
  ~FastTool() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  FastTool(const FastTool&) = delete;
  FastTool& operator=(const FastTool&) = delete;

  void poll(Seen& seen) {
    take<nav_msgs::msg::OccupancyGrid>(map_, [&](const auto& m) {
      seen.maps.push_back({m.info().width(), m.info().height(), m.info().resolution(),
                           m.header().frame_id(), m.data()});
    });
    take<visualization_msgs::msg::MarkerArray>(markers_, [&](const auto& a) {
      std::vector<SeenMarker> markers;
      for (const auto& m : a.markers()) {
        SeenMarker s{m.action(), m.type(), m.header().frame_id(), m.text(), {}};
        for (const auto& p : m.points()) s.points.emplace_back(p.x(), p.y());
        markers.push_back(std::move(s));
      }
      seen.marker_arrays.push_back(std::move(markers));
    });
    take<diagnostic_msgs::msg::DiagnosticArray>(diagnostics_, [&](const auto& a) {
      for (const auto& st : a.status()) {
        SeenStatus s{st.level(), st.name(), st.message(), st.hardware_id(), {}};
        for (const auto& kv : st.values()) s.values[kv.key()] = kv.value();
        seen.statuses.push_back(std::move(s));
      }
    });
  }

 private:
  fdds::DataReader* reader(fdds::TopicDataType* type_support,
                           const std::string& name,
                           bool transient_local,
                           std::int32_t depth) {
    fdds::TypeSupport type(type_support);
    type->auto_fill_type_information(false);
    type->auto_fill_type_object(false);
    EXPECT_EQ(type.register_type(participant_), ReturnCode_t::RETCODE_OK);
    fdds::Topic* topic =
        participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    EXPECT_NE(topic, nullptr) << name;
    fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;  // then ROS 2's, as rmw sets it
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind =
        transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = depth;
    fdds::DataReader* r = subscriber_->create_datareader(topic, qos);
    EXPECT_NE(r, nullptr) << name;
    return r;
  }

  template <typename T, typename F>
  static void take(fdds::DataReader* reader, F&& f) {
    T sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) f(sample);
  }

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader *map_ = nullptr, *markers_ = nullptr, *diagnostics_ = nullptr;
};

// ---- what the mission's steps should show, from the mission replayed here

struct ExpectedStep {
  std::vector<std::int8_t> map;         // rows south to north, as OccupancyGrid holds them
  std::vector<grid::Cell> robot_cells;  // the most likely cell of each robot at b_t
  std::size_t proposed = 0, taken = 0;
};

std::vector<ExpectedStep> replay(const GridScenario& sc, std::uint64_t seed) {
  const grid::GridModel model(sc.params);
  const grid::GridMap& map = model.map();
  sim::GridMission mission(model, sc.mission, sim::Policy::kFilter, seed);
  std::vector<ExpectedStep> steps;
  while (!mission.over()) {
    const grid::GridBelief& b = mission.belief();
    ExpectedStep e;
    e.map.assign(map.num_cells(), 0);
    for (int y = 0; y < map.height(); ++y)
      for (int x = 0; x < map.width(); ++x) {
        const grid::Cell c = map.cell(x, y);
        const double p = map.is_wall(c) ? 1.0 : 1.0 - b.habitable[static_cast<Eigen::Index>(c)];
        e.map[static_cast<std::size_t>((map.height() - 1 - y) * map.width() + x)] =
            static_cast<std::int8_t>(std::lround(100.0 * p));
      }
    for (const Eigen::VectorXd& position : b.position) {
      Eigen::Index best = 0;
      position.maxCoeff(&best);
      e.robot_cells.push_back(static_cast<grid::Cell>(best));
    }
    const sim::StepRecord record = mission.decide(std::nullopt);
    e.proposed = record.proposed;
    e.taken = record.taken;
    steps.push_back(std::move(e));
    mission.execute(record, record.taken);
  }
  return steps;
}

std::pair<double, double> centre(const grid::GridMap& map, grid::Cell c) {
  return {map.x(c) + 0.5, map.height() - 1 - map.y(c) + 0.5};
}

/// Every map is one decided step's, and the last is the last step's.
void expect_maps(const Seen& seen, const std::vector<ExpectedStep>& steps, const GridScenario& sc) {
  ASSERT_FALSE(seen.maps.empty()) << "no map arrived";
  for (const SeenMap& m : seen.maps) {
    EXPECT_EQ(m.width, static_cast<std::uint32_t>(sc.params.map.width()));
    EXPECT_EQ(m.height, static_cast<std::uint32_t>(sc.params.map.height()));
    EXPECT_EQ(m.resolution, 1.0F);
    EXPECT_EQ(m.frame, "map");
    const bool of_a_step = std::any_of(steps.begin(), steps.end(),
                                       [&](const ExpectedStep& e) { return e.map == m.data; });
    EXPECT_TRUE(of_a_step) << "a map that is no decided step's belief";
  }
  EXPECT_EQ(seen.maps.back().data, steps.back().map) << "the last map is not the last step's";
}

/// Every marker array clears the step before; an intervention's shows each changed robot's moves
/// from its most likely cell, named, and the step with its reason.
void expect_markers(const Seen& seen,
                    const std::vector<ExpectedStep>& steps,
                    const GridScenario& sc) {
  const grid::GridModel model(sc.params);
  const grid::GridMap& map = model.map();
  std::set<std::size_t> intervened, shown;
  for (std::size_t t = 0; t < steps.size(); ++t)
    if (steps[t].proposed != steps[t].taken) intervened.insert(t);
  ASSERT_FALSE(intervened.empty()) << "the test's mission must intervene";
  for (const std::vector<SeenMarker>& array : seen.marker_arrays) {
    ASSERT_FALSE(array.empty());
    EXPECT_EQ(array.front().action, 3) << "DELETEALL first";
    if (array.size() == 1) continue;
    const std::string& title = array.back().text;
    ASSERT_EQ(title.rfind("step ", 0), 0U) << title;
    const std::size_t t = std::stoul(title.substr(5));
    ASSERT_EQ(intervened.count(t), 1U) << "markers for step " << t << ", which kept its proposal";
    shown.insert(t);
    std::size_t k = 1;
    for (std::size_t robot = 0; robot < model.num_robots(); ++robot) {
      const grid::Move nominal = model.move_of(steps[t].proposed, robot);
      const grid::Move taken = model.move_of(steps[t].taken, robot);
      if (nominal == taken) continue;
      const grid::Cell cell = steps[t].robot_cells[robot];
      for (const grid::Move m : {nominal, taken}) {
        ASSERT_LT(k, array.size());
        const SeenMarker& marker = array[k++];
        EXPECT_EQ(marker.frame, "map");
        if (map.target(cell, m) == cell) {
          EXPECT_EQ(marker.type, 2) << "a stay is a sphere";
        } else {
          EXPECT_EQ(marker.type, 0) << "a move is an arrow";
          ASSERT_EQ(marker.points.size(), 2U);
          EXPECT_EQ(marker.points[0], centre(map, cell));
          EXPECT_EQ(marker.points[1], centre(map, map.target(cell, m)));
        }
      }
      ASSERT_LT(k, array.size());
      EXPECT_EQ(array[k++].text, sc.params.robots[robot].name + ": " + grid::to_string(nominal) +
                                     " → " + grid::to_string(taken));
    }
    EXPECT_EQ(k + 1, array.size()) << "one marker too many";
  }
  EXPECT_EQ(shown, intervened) << "every intervention reaches a live tool";
}

/// Every process of the mission reports under its namespaced name; the arbiter's last report
/// carries its counters and a clean exit.
void expect_diagnostics(const Seen& seen,
                        const std::vector<ExpectedStep>& steps,
                        const GridScenario& sc) {
  std::set<std::string> expected = {"world", "belief-0", "planner", "arbiter"};
  for (const auto& robot : sc.params.robots) expected.insert("agent-" + robot.name);
  std::map<std::string, const SeenStatus*> last;
  for (const SeenStatus& s : seen.statuses) {
    last[s.name] = &s;
    EXPECT_LE(s.level, 1) << s.name << ": " << s.message;
    EXPECT_FALSE(s.hardware_id.empty()) << s.name;
  }
  for (const std::string& process : expected) {
    const std::string name = kNamespace + "/beliefguard/" + process;
    ASSERT_EQ(last.count(name), 1U) << name << " reported nothing";
    EXPECT_EQ(last[name]->message, "finished") << name;
    EXPECT_EQ(last[name]->values.at("exit code"), "0") << name;
  }
  const SeenStatus& arbiter = *last[kNamespace + "/beliefguard/arbiter"];
  std::size_t interventions = 0;
  for (const ExpectedStep& e : steps) interventions += e.proposed != e.taken ? 1 : 0;
  EXPECT_EQ(arbiter.values.at("decisions"), std::to_string(steps.size()));
  EXPECT_EQ(arbiter.values.at("interventions"), std::to_string(interventions));
  EXPECT_EQ(arbiter.values.count("command accepted"), 0U) << "the arbiter reads no commands";
  EXPECT_NE(arbiter.values.count("proposal accepted"), 0U);
}

/// A Cyclone transport that configures the domain's loopback settings, which the raw Cyclone
/// participants of this process then share.
std::unique_ptr<transport::Transport> cyclone_domain_holder(std::uint32_t domain) {
  transport::TransportOptions o;
  o.domain = domain;
  o.participant_name = "test-domain-holder";
  o.qos_file = std::string(BELIEFGUARD_QOS_DIR) + "/cyclonedds.xml";
  o.loopback = true;
  return transport::make_transport("cyclonedds", o);
}

void expect_ros_tools_see_the_mission(const std::string& vendor, std::uint32_t domain) {
  constexpr std::uint64_t kSeed = 3;  // 11 steps, one intervention
  const GridScenario sc = load_scenario(testing::kScenario);
  const std::vector<ExpectedStep> steps = replay(sc, kSeed);
  const auto holder = cyclone_domain_holder(domain);
  CycloneTool cyclone(domain);
  FastTool fast(domain);
  Seen at_cyclone, at_fast;
  std::atomic<bool> finished{false};
  std::thread mission([&] {
    testing::expect_run_is_simulate(vendor, domain, kSeed, 1, "--namespace " + kNamespace);
    finished = true;
  });
  while (!finished) {
    std::this_thread::sleep_for(20ms);
    cyclone.poll(at_cyclone);
    fast.poll(at_fast);
  }
  mission.join();
  std::this_thread::sleep_for(500ms);  // the last reports in flight
  cyclone.poll(at_cyclone);
  fast.poll(at_fast);
  for (const auto& [tool, seen] : {std::pair{"Cyclone DDS", &at_cyclone}, {"Fast DDS", &at_fast}}) {
    SCOPED_TRACE(std::string("a ROS 2 tool on ") + tool);
    expect_maps(*seen, steps, sc);
    expect_markers(*seen, steps, sc);
    expect_diagnostics(*seen, steps, sc);
  }
}

// A ROS 2 planner node in the user's workflow (`run --planner external`): it follows the clock and
// publishes each opened step's proposal with ROS 2's default QoS, here the nominal planner's own
// (replayed in the test), so the mission must be simulate's, every decision on its proposals.
TEST(RosTools, AnOutsidePlannerProposesEveryStep) {
  constexpr std::uint32_t kDomain = 226;
  constexpr std::uint64_t kSeed = 3;
  const GridScenario sc = load_scenario(testing::kScenario);
  const std::vector<ExpectedStep> steps = replay(sc, kSeed);
  const auto holder = cyclone_domain_holder(kDomain);
  const dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(pp, 0) << dds_strretcode(pp);
  const dds_entity_t clock_topic = dds_create_topic(
      pp, &beliefguard_msg_dds__Clock__desc, "rt/team_p/beliefguard/clock", nullptr, nullptr);
  const dds_entity_t proposal_topic = dds_create_topic(
      pp, &beliefguard_msg_dds__Proposal__desc, "rt/team_p/beliefguard/proposal", nullptr, nullptr);
  ASSERT_GT(clock_topic, 0);
  ASSERT_GT(proposal_topic, 0);
  dds_qos_t* qos = ros_qos(false, 10);  // ROS 2's default
  const dds_entity_t clock = dds_create_reader(pp, clock_topic, qos, nullptr);
  const dds_entity_t proposals = dds_create_writer(pp, proposal_topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(clock, 0);
  ASSERT_GT(proposals, 0);

  std::atomic<bool> finished{false};
  const std::filesystem::path out = testing::scratch_dir() / "ros-planner";
  std::thread mission([&] {
    testing::expect_run_is_simulate("cyclonedds", kDomain, kSeed, 1,
                                    "--namespace team_p --planner external", testing::kScenario,
                                    out);
    finished = true;
  });
  const std::string source = "ros2-planner";
  std::optional<beliefguard_msg_dds__Proposal_> open;  // the open step's, sent until the next opens
  while (!finished) {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(clock, samples, infos, 8, 8);
    for (dds_return_t i = 0; i < n; ++i) {
      const auto& c = *static_cast<const beliefguard_msg_dds__Clock_*>(samples[i]);
      if (!infos[i].valid_data || c.event != 0 || c.step >= steps.size()) continue;
      beliefguard_msg_dds__Proposal_ p{};
      p.step = c.step;
      p.mission = c.mission;
      p.joint_action = static_cast<std::uint32_t>(steps[c.step].proposed);
      p.source = const_cast<char*>(source.c_str());
      open = p;
    }
    if (n > 0) dds_return_loan(clock, samples, n);
    if (open) {
      EXPECT_EQ(dds_write(proposals, &*open), DDS_RETCODE_OK);
    }
    std::this_thread::sleep_for(50ms);
  }
  mission.join();
  dds_delete(pp);
  std::ifstream log(out / "decisions.jsonl");
  std::size_t decided = 0;
  for (std::string line; std::getline(log, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (!j.contains("command")) continue;
    EXPECT_EQ(j["source"], source) << line;
    ++decided;
  }
  EXPECT_EQ(decided, steps.size());
}

TEST(RosTools, SeeAFastDdsMission) { expect_ros_tools_see_the_mission("fastdds", 224); }
TEST(RosTools, SeeACycloneDdsMission) { expect_ros_tools_see_the_mission("cyclonedds", 225); }

}  // namespace
}  // namespace beliefguard
