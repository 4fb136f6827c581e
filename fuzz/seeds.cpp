// Writes the seed corpora of the fuzz targets into <dir>/<target>/: a small trained model, the
// data-spec template and variants, and short simulator-like bags (uncompressed, lz4, bz2).
//   fuzz_seeds <dir> <data_spec_template.yaml>
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <rosbag/bag.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/ingest/data_spec.h"

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

void write_bag(const std::string& path, rosbag::compression::CompressionType compression) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  bag.setChunkThreshold(1024);  // several chunks
  double t = 1.0;
  for (int episode = 0; episode < 2; ++episode) {
    for (int k = 0; k < 12; ++k, t += 0.02) {
      adr_imitation::Observation observation;
      observation.header.stamp = ros::Time(t);
      observation.data = {std::sin(t), std::cos(t), 0.1 * k};
      bag.write("/adr/observation", ros::Time(t + 0.003), observation);
      adr_imitation::Action action;
      action.header.stamp = ros::Time(t + 0.001);
      action.observation_stamp = ros::Time(t);
      action.data = {-0.5 * std::sin(t)};
      bag.write("/adr/action", ros::Time(t + 0.005), action);
    }
    adr_imitation::EpisodeResult result;
    result.header.stamp = ros::Time(t - 0.01);
    result.episode_return = -1.0 - episode;
    result.length = 12;
    bag.write("/adr/episode_result", ros::Time(t + 0.02), result);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_seeds <dir> <data_spec_template.yaml>\n");
    return 2;
  }
  const std::string dir = argv[1];
  for (const char* target : {"model_file", "data_spec", "bag_check"})
    std::filesystem::create_directories(dir + "/" + target);

  const auto trained = adr_imitation::core::train_sized_synthetic_model(3, 1, {8}, {8}, 20);
  if (!trained.ok()) {
    std::fprintf(stderr, "fuzz_seeds: training the seed model failed: %s\n",
                 trained.message.c_str());
    return 1;
  }
  write_text(dir + "/model_file/tiny.adr", adr_imitation::core::serialize_model(trained.model));

  std::ifstream template_file(argv[2]);
  std::stringstream template_text;
  template_text << template_file.rdbuf();
  write_text(dir + "/data_spec/template.yaml", template_text.str());
  write_text(dir + "/data_spec/default.yaml",
             adr_imitation::ingest::to_yaml(adr_imitation::ingest::default_data_spec()));
  write_text(dir + "/data_spec/robot.yaml", R"(observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [a, b], fields: [position, effort]}
  - {topic: /pose, type: geometry_msgs/PoseStamped, fields: [position.x, orientation], time_offset: -0.01}
  - {topic: /array, type: std_msgs/Float64MultiArray, indices: [0, 2], stamp: receive}
action: {topic: /command, type: std_msgs/Float64MultiArray, dim: 2}
max_slop: 0.1
repeated_observation: every_answer
episodes: {split: time_gap, gap: 0.5, min_length: 3, action_gap: 2.5, drop_with_gaps: true}
reward: {source: topic, topic: /reward}
bags: {demonstrations: [a.bag], suboptimal: []}
)");
  // the standard robot types: a base on tf and /scan, an arm on a trajectory, a joystick label
  write_text(dir + "/data_spec/mobile_base.yaml", R"(observation:
  - {topic: /odom, type: nav_msgs/Odometry, fields: [linear.x, angular.z, orientation], orientation: yaw}
  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 12, dim: 360}
  - {topic: /imu, type: sensor_msgs/Imu, fields: [angular_velocity.z]}
  - {type: tf2_msgs/TFMessage, target_frame: base_link, source_frame: goal, fields: [translation]}
  - {topic: /ft, type: geometry_msgs/WrenchStamped, fields: [force.z]}
  - {topic: /joy, type: sensor_msgs/Joy, axes: [0, 3], buttons: [1]}
action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
max_slop: 0.03
)");
  write_text(dir + "/data_spec/arm.yaml", R"(observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [a, b]}
action: {topic: /arm/command, type: trajectory_msgs/JointTrajectory, joints: [a, b], fields: [positions, velocities], time_from_start: 0.2}
)");
  write_text(dir + "/data_spec/joy.yaml", R"(observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [a]}
action: {topic: /joy, type: sensor_msgs/Joy, axes: [1, 0], scale: [0.5, 2], output: {type: geometry_msgs/TwistStamped, fields: [linear.x, angular.z]}}
)");
  write_text(dir + "/data_spec/per_role.yaml",
             R"(action: {topic: /adr/action, type: adr_imitation/Action}
episodes:
  split: topic
  topic: /adr/episode_result
  demonstrations: {split: time_gap, gap: 2.0}
  suboptimal: {min_length: 5}
reward: {source: episode_return}
)");

  write_bag(dir + "/bag_check/plain.bag", rosbag::compression::Uncompressed);
  write_bag(dir + "/bag_check/lz4.bag", rosbag::compression::LZ4);
  write_bag(dir + "/bag_check/bz2.bag", rosbag::compression::BZ2);
  std::printf("fuzz_seeds: wrote the seed corpora into %s\n", dir.c_str());
  return 0;
}
