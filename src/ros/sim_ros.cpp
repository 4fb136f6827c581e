#include "adr_imitation/ros/sim_ros.h"

#include <mujoco/mujoco.h>

#include <algorithm>

namespace adr_imitation::ros_sim {

void init_body_transforms(const sim::Environment& env,
                          std::vector<geometry_msgs::TransformStamped>& out) {
  out.clear();
  for (int body = 1; body < env.num_bodies(); ++body) {
    geometry_msgs::TransformStamped transform;
    transform.header.frame_id = kWorldFrame;
    transform.child_frame_id = env.body_name(body);
    out.push_back(transform);
  }
}

void update_body_transforms(const sim::Environment& env, const ros::Time& stamp,
                            std::vector<geometry_msgs::TransformStamped>& out) {
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int body = static_cast<int>(i) + 1;
    const Eigen::Vector3d p = env.body_position(body);
    const Eigen::Quaterniond q = env.body_orientation(body);
    auto& t = out[i];
    t.header.stamp = stamp;
    t.transform.translation.x = p.x();
    t.transform.translation.y = p.y();
    t.transform.translation.z = p.z();
    t.transform.rotation.w = q.w();
    t.transform.rotation.x = q.x();
    t.transform.rotation.y = q.y();
    t.transform.rotation.z = q.z();
  }
}

void init_geom_markers(const sim::Environment& env, visualization_msgs::MarkerArray& out) {
  out.markers.clear();
  const auto& geoms = env.geoms();
  for (std::size_t g = 0; g < geoms.size(); ++g) {
    const auto& info = geoms[g];
    visualization_msgs::Marker marker;
    marker.header.frame_id = kWorldFrame;
    marker.ns = "geoms";
    marker.id = static_cast<int>(g);
    marker.action = visualization_msgs::Marker::ADD;
    marker.color.r = info.rgba[0];
    marker.color.g = info.rgba[1];
    marker.color.b = info.rgba[2];
    marker.color.a = info.rgba[3];
    const Eigen::Vector3d& s = info.size;
    switch (info.type) {
      case mjGEOM_PLANE:
        marker.type = visualization_msgs::Marker::CUBE;
        marker.scale.x = s.x() > 0 ? 2 * s.x() : 10.0;
        marker.scale.y = s.y() > 0 ? 2 * s.y() : 10.0;
        marker.scale.z = 0.001;
        break;
      case mjGEOM_SPHERE:
        marker.type = visualization_msgs::Marker::SPHERE;
        marker.scale.x = marker.scale.y = marker.scale.z = 2 * s.x();
        break;
      case mjGEOM_CAPSULE:  // drawn as a cylinder including the caps
        marker.type = visualization_msgs::Marker::CYLINDER;
        marker.scale.x = marker.scale.y = 2 * s.x();
        marker.scale.z = 2 * (s.y() + s.x());
        break;
      case mjGEOM_CYLINDER:
        marker.type = visualization_msgs::Marker::CYLINDER;
        marker.scale.x = marker.scale.y = 2 * s.x();
        marker.scale.z = 2 * s.y();
        break;
      case mjGEOM_ELLIPSOID:
        marker.type = visualization_msgs::Marker::SPHERE;
        marker.scale.x = 2 * s.x();
        marker.scale.y = 2 * s.y();
        marker.scale.z = 2 * s.z();
        break;
      case mjGEOM_BOX:
        marker.type = visualization_msgs::Marker::CUBE;
        marker.scale.x = 2 * s.x();
        marker.scale.y = 2 * s.y();
        marker.scale.z = 2 * s.z();
        break;
      default: {  // mesh, height field: bounding sphere from the model
        marker.type = visualization_msgs::Marker::SPHERE;
        const double r = std::max(env.model()->geom_rbound[g], 0.01);
        marker.scale.x = marker.scale.y = marker.scale.z = 2 * r;
        marker.color.a = std::min(marker.color.a, 0.3f);
        break;
      }
    }
    out.markers.push_back(marker);
  }
}

void update_geom_markers(const sim::Environment& env, const ros::Time& stamp,
                         visualization_msgs::MarkerArray& out) {
  for (std::size_t g = 0; g < out.markers.size(); ++g) {
    const Eigen::Vector3d p = env.geom_position(static_cast<int>(g));
    const Eigen::Quaterniond q = env.geom_orientation(static_cast<int>(g));
    auto& marker = out.markers[g];
    marker.header.stamp = stamp;
    marker.pose.position.x = p.x();
    marker.pose.position.y = p.y();
    marker.pose.position.z = p.z();
    marker.pose.orientation.w = q.w();
    marker.pose.orientation.x = q.x();
    marker.pose.orientation.y = q.y();
    marker.pose.orientation.z = q.z();
  }
}

void init_joint_state(const sim::Environment& env, sensor_msgs::JointState& out) {
  out.name = env.scalar_joint_names();
  out.position.assign(out.name.size(), 0.0);
  out.velocity.assign(out.name.size(), 0.0);
  out.effort.clear();
}

void update_joint_state(const sim::Environment& env, const ros::Time& stamp,
                        sensor_msgs::JointState& out) {
  out.header.stamp = stamp;
  // sized by init_joint_state() for this environment
  if (out.position.size() == env.scalar_joint_names().size() &&
      out.velocity.size() == out.position.size())
    env.scalar_joint_state(out.position.data(), out.velocity.data());
}

void fill_observation(const Eigen::VectorXd& observation, const ros::Time& stamp,
                      adr_imitation::Observation& out) {
  out.header.stamp = stamp;
  out.data.resize(observation.size());
  std::copy(observation.data(), observation.data() + observation.size(), out.data.begin());
}

adr_imitation::EpisodeResult make_episode_result(const sim::Environment& env, std::uint32_t episode,
                                                 const std::string& behaviour,
                                                 const ros::Time& stamp,
                                                 const std::string& reason) {
  adr_imitation::EpisodeResult result;
  result.header.stamp = stamp;
  result.task = env.task_name();
  result.episode = episode;
  result.seed = env.episode_seed();
  result.episode_return = env.episode_return();
  result.length = static_cast<std::uint32_t>(env.episode_step());
  result.termination_reason =
      reason.empty() ? sim::termination_reason_name(env.last_result().reason) : reason;
  result.normalized_score = env.normalized_score(env.episode_return());
  result.rejected_actions = static_cast<std::uint32_t>(env.rejected_actions());
  result.behaviour = behaviour;
  return result;
}

}  // namespace adr_imitation::ros_sim
