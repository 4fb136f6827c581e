// ROS message helpers for the simulator, shared by the sim node and the collect CLI: default
// topic names, and Environment -> tf / markers / JointState / Observation / EpisodeResult.
#pragma once

#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "adr_imitation/sim/environment.h"
#include "adr_imitation/sim/rollout.h"

namespace adr_imitation::ros_sim {

// Default topic names (the node uses them relative to its namespace; collected bags use them
// with a leading '/'). All remappable. See config/sim_topics.yaml.
namespace topics {
constexpr const char* kObservation = "adr/observation";       // adr_imitation/Observation
constexpr const char* kAction = "adr/action";                 // adr_imitation/Action
constexpr const char* kCommand = "adr/command";               // std_msgs/Float64MultiArray
constexpr const char* kEpisodeResult = "adr/episode_result";  // adr_imitation/EpisodeResult
constexpr const char* kJointStates = "joint_states";          // sensor_msgs/JointState
constexpr const char* kMarkers = "adr/sim/markers";           // visualization_msgs/MarkerArray
constexpr const char* kRealTimeFactor = "adr/sim/real_time_factor";  // std_msgs/Float64
constexpr const char* kTf = "tf";                                    // tf2_msgs/TFMessage
}  // namespace topics

// The fixed frame of all transforms and markers.
constexpr const char* kWorldFrame = "world";

// First simulated stamp of a node or a collection (ros::Time(0) means "no time" to many tools).
inline ros::Time sim_time_origin() {
  return ros::Time(1.0);
}

// Sizes `out` to one transform world -> body for every body but the world (child frame = body
// name). Call once; then update_body_transforms() fills poses and stamps without allocating.
void init_body_transforms(const sim::Environment& env,
                          std::vector<geometry_msgs::TransformStamped>& out);
void update_body_transforms(const sim::Environment& env, const ros::Time& stamp,
                            std::vector<geometry_msgs::TransformStamped>& out);

// One marker per geom in the world frame (namespace "geoms", id = geom index); meshes and
// height fields are drawn as their bounding spheres. init once, update poses per publish.
void init_geom_markers(const sim::Environment& env, visualization_msgs::MarkerArray& out);
void update_geom_markers(const sim::Environment& env, const ros::Time& stamp,
                         visualization_msgs::MarkerArray& out);

// Names of the model's hinge and slide joints; update fills positions and velocities.
void init_joint_state(const sim::Environment& env, sensor_msgs::JointState& out);
void update_joint_state(const sim::Environment& env, const ros::Time& stamp,
                        sensor_msgs::JointState& out);

// Copies an observation vector into the message (resizing data only when the size changes).
void fill_observation(const Eigen::VectorXd& observation, const ros::Time& stamp,
                      adr_imitation::Observation& out);

// The episode-result message for the env's current (finished or interrupted) episode.
// `reason` overrides the env's reason when non-empty (e.g. "reset").
adr_imitation::EpisodeResult make_episode_result(const sim::Environment& env, std::uint32_t episode,
                                                 const std::string& behaviour,
                                                 const ros::Time& stamp,
                                                 const std::string& reason = "");

}  // namespace adr_imitation::ros_sim
