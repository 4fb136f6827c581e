#include "adr_imitation/ros/robot_topics.h"

#include "adr_imitation/ingest/message_fields.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace adr_imitation::ros_sim {

namespace {

// a MuJoCo (w, x, y, z) quaternion into a message's
template <typename Quaternion>
void set_quaternion(const mjtNum* q, Quaternion& out) {
  out.w = q[0];
  out.x = q[1];
  out.y = q[2];
  out.z = q[3];
}

int find(const mjModel* m, mjtObj type, const std::string& name, const std::string& key,
         std::string* error) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0 && error->empty())
    *error = "robot." + key + ": '" + name + "' is not in the model";
  return id;
}

// pose of frame b (position, rotation matrix) in frame a's coordinates, as a transform message
void relative_pose(const mjtNum* a_pos, const mjtNum* a_mat, const mjtNum* b_pos,
                   const mjtNum* b_mat, geometry_msgs::Transform& out) {
  mjtNum difference[3], position[3], rotation[9], quaternion[4];
  mju_sub3(difference, b_pos, a_pos);
  mju_mulMatTVec(position, a_mat, difference, 3, 3);
  mju_mulMatTMat(rotation, a_mat, b_mat, 3, 3, 3);
  mju_mat2Quat(quaternion, rotation);
  out.translation.x = position[0];
  out.translation.y = position[1];
  out.translation.z = position[2];
  set_quaternion(quaternion, out.rotation);
}

}  // namespace

std::unique_ptr<RobotTopics> RobotTopics::create(const sim::Environment& env, std::string* error) {
  error->clear();
  if (!env.spec().robot)
    return nullptr;
  const mjModel* m = env.model();
  std::unique_ptr<RobotTopics> robot(new RobotTopics());
  robot->spec_ = *env.spec().robot;
  const sim::RobotInterfaceSpec& spec = robot->spec_;
  if (spec.odometry) {
    robot->odometry_body_ = find(m, mjOBJ_BODY, spec.odometry->body, "odometry.body", error);
    robot->odometry_.header.frame_id = spec.odometry->frame_id;
    robot->odometry_.child_frame_id = spec.odometry->child_frame_id;
    if (spec.odometry->publish_tf) {
      geometry_msgs::TransformStamped base;
      base.header.frame_id = spec.odometry->frame_id;
      base.child_frame_id = spec.odometry->child_frame_id;
      robot->dynamic_.transforms.push_back(base);
    }
  }
  if (spec.imu) {
    const auto sensor = [&](const std::string& name, const char* key) {
      return name.empty() ? -1 : find(m, mjOBJ_SENSOR, name, std::string("imu.") + key, error);
    };
    robot->gyro_ = sensor(spec.imu->gyro, "gyro");
    robot->accelerometer_ = sensor(spec.imu->accelerometer, "accelerometer");
    robot->orientation_ = sensor(spec.imu->orientation, "orientation");
    robot->imu_.header.frame_id = spec.imu->frame_id;
    // REP 145: -1 in a covariance's first entry says the field is not measured
    if (robot->orientation_ < 0)
      robot->imu_.orientation_covariance[0] = -1;
    if (robot->gyro_ < 0)
      robot->imu_.angular_velocity_covariance[0] = -1;
    if (robot->accelerometer_ < 0)
      robot->imu_.linear_acceleration_covariance[0] = -1;
  }
  if (spec.laser_scan) {
    for (const std::string& name : spec.laser_scan->sensors) {
      const int id = find(m, mjOBJ_SENSOR, name, "laser_scan.sensors", error);
      if (id >= 0 && m->sensor_type[id] != mjSENS_RANGEFINDER && error->empty())
        *error = "robot.laser_scan.sensors: '" + name + "' is not a rangefinder";
      robot->rays_.push_back(id);
    }
    sensor_msgs::LaserScan& scan = robot->scan_;
    scan.header.frame_id = spec.laser_scan->frame_id;
    scan.angle_min = static_cast<float>(spec.laser_scan->angle_min);
    scan.angle_increment = static_cast<float>(spec.laser_scan->angle_increment);
    scan.angle_max = static_cast<float>(spec.laser_scan->angle_min +
                                        spec.laser_scan->angle_increment *
                                            static_cast<double>(robot->rays_.size() - 1));
    scan.scan_time = static_cast<float>(env.control_period());
    scan.range_min = static_cast<float>(spec.laser_scan->range_min);
    scan.range_max = static_cast<float>(spec.laser_scan->range_max);
    scan.ranges.assign(robot->rays_.size(), 0.0F);
  }
  for (const sim::RobotInterfaceSpec::Frame& frame : spec.frames) {
    FrameSource source;
    source.kind = frame.point.site.empty() ? 0 : 1;
    source.id = source.kind == 0 ? find(m, mjOBJ_BODY, frame.point.body, "frames.body", error)
                                 : find(m, mjOBJ_SITE, frame.point.site, "frames.site", error);
    source.is_static = frame.is_static;
    if (frame.is_static && (!spec.odometry || frame.frame_id != spec.odometry->child_frame_id) &&
        error->empty())
      *error = "robot.frames: the static frame '" + frame.child_frame_id +
               "' must hang from the odometry's child frame (" +
               (spec.odometry ? spec.odometry->child_frame_id : std::string("no odometry")) + ")";
    if (!frame.is_static && spec.odometry && frame.frame_id != spec.odometry->frame_id &&
        error->empty())
      *error = "robot.frames: the frame '" + frame.child_frame_id +
               "' must hang from the odometry frame (" + spec.odometry->frame_id + ")";
    geometry_msgs::TransformStamped transform;
    transform.header.frame_id = frame.frame_id;
    transform.child_frame_id = frame.child_frame_id;
    (frame.is_static ? robot->static_ : robot->dynamic_).transforms.push_back(transform);
    robot->frames_.push_back(source);
  }
  if (spec.command && spec.command->type == "std_msgs/Float64MultiArray" &&
      !spec.command->fields.empty() && error->empty())
    *error =
        "robot.command.fields: a std_msgs/Float64MultiArray command carries the action as "
        "it is (no fields)";
  if (spec.command && spec.command->type == "geometry_msgs/Twist") {
    // the component codes of the data spec's table (ingest/message_fields.h)
    for (const std::string& field : spec.command->fields) {
      const int code = ingest::geometry_field_code(ingest::MessageType::kTwist, field);
      if (code < 0 && error->empty())
        *error = "robot.command.fields: unknown geometry_msgs/Twist component '" + field + "'";
      robot->twist_components_.push_back(code);
    }
    if (static_cast<int>(spec.command->fields.size()) != env.action_dim() && error->empty())
      *error = "robot.command.fields: " + std::to_string(spec.command->fields.size()) +
               " fields for an action of " + std::to_string(env.action_dim());
  }
  if (!error->empty())
    return nullptr;
  return robot;
}

void RobotTopics::update(const sim::Environment& env, const ros::Time& stamp) {
  const mjModel* m = env.model();
  const mjData* d = env.data();
  std::size_t dynamic = 0;
  if (odometry_body_ >= 0) {
    const int body = odometry_body_;
    odometry_.header.stamp = stamp;
    auto& pose = odometry_.pose.pose;
    pose.position.x = d->xpos[3 * body];
    pose.position.y = d->xpos[3 * body + 1];
    pose.position.z = d->xpos[3 * body + 2];
    set_quaternion(d->xquat + 4 * body, pose.orientation);
    mjtNum velocity[6];  // angular, linear, in the body's frame (the child frame)
    mj_objectVelocity(m, d, mjOBJ_XBODY, body, velocity, 1);
    auto& twist = odometry_.twist.twist;
    twist.angular.x = velocity[0];
    twist.angular.y = velocity[1];
    twist.angular.z = velocity[2];
    twist.linear.x = velocity[3];
    twist.linear.y = velocity[4];
    twist.linear.z = velocity[5];
    if (spec_.odometry->publish_tf) {
      geometry_msgs::TransformStamped& base = dynamic_.transforms[dynamic++];
      base.header.stamp = stamp;
      base.transform.translation.x = pose.position.x;
      base.transform.translation.y = pose.position.y;
      base.transform.translation.z = pose.position.z;
      base.transform.rotation = pose.orientation;
    }
  }
  if (spec_.imu) {
    imu_.header.stamp = stamp;
    if (gyro_ >= 0) {
      const mjtNum* w = d->sensordata + m->sensor_adr[gyro_];
      imu_.angular_velocity.x = w[0];
      imu_.angular_velocity.y = w[1];
      imu_.angular_velocity.z = w[2];
    }
    if (accelerometer_ >= 0) {
      const mjtNum* a = d->sensordata + m->sensor_adr[accelerometer_];
      imu_.linear_acceleration.x = a[0];
      imu_.linear_acceleration.y = a[1];
      imu_.linear_acceleration.z = a[2];
    }
    if (orientation_ >= 0)
      set_quaternion(d->sensordata + m->sensor_adr[orientation_], imu_.orientation);
  }
  if (spec_.laser_scan) {
    scan_.header.stamp = stamp;
    // MuJoCo's -1 (no surface along the ray) is REP 117's +inf (nothing within range)
    for (std::size_t r = 0; r < rays_.size(); ++r) {
      const double range = d->sensordata[m->sensor_adr[rays_[r]]];
      scan_.ranges[r] =
          range < 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(range);
    }
  }
  std::size_t fixed = 0;
  for (const FrameSource& frame : frames_) {
    const mjtNum* pos = frame.kind == 0 ? d->xpos + 3 * frame.id : d->site_xpos + 3 * frame.id;
    const mjtNum* mat = frame.kind == 0 ? d->xmat + 9 * frame.id : d->site_xmat + 9 * frame.id;
    if (frame.is_static) {
      geometry_msgs::TransformStamped& transform = static_.transforms[fixed++];
      transform.header.stamp = stamp;
      relative_pose(d->xpos + 3 * odometry_body_, d->xmat + 9 * odometry_body_, pos, mat,
                    transform.transform);
    } else {
      geometry_msgs::TransformStamped& transform = dynamic_.transforms[dynamic++];
      transform.header.stamp = stamp;
      const mjtNum identity_pos[3] = {0, 0, 0};
      const mjtNum identity_mat[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
      relative_pose(identity_pos, identity_mat, pos, mat, transform.transform);
    }
  }
}

std::string RobotTopics::command_topic() const {
  return spec_.command ? spec_.command->topic : std::string();
}

bool RobotTopics::action_of(const geometry_msgs::Twist& command, Eigen::VectorXd* action) const {
  if (!spec_.command || spec_.command->type != "geometry_msgs/Twist")
    return false;
  const auto& fields = ingest::GeometryFields<geometry_msgs::Twist>::kFields;
  if (action->size() != static_cast<Eigen::Index>(twist_components_.size()))
    action->resize(static_cast<Eigen::Index>(twist_components_.size()));
  for (std::size_t k = 0; k < twist_components_.size(); ++k)
    (*action)[static_cast<Eigen::Index>(k)] = fields[twist_components_[k]].read(command);
  return action->allFinite();
}

void RobotTopics::twist_of(const Eigen::VectorXd& action, geometry_msgs::Twist* command) const {
  *command = geometry_msgs::Twist();
  const auto& fields = ingest::GeometryFields<geometry_msgs::Twist>::kFields;
  for (std::size_t k = 0; k < twist_components_.size(); ++k)
    fields[twist_components_[k]].write(*command, action[static_cast<Eigen::Index>(k)]);
}

}  // namespace adr_imitation::ros_sim
