// The mobile base's scripted expert ("mobile_base_navigation"): a unicycle steered towards
// the goal along a potential field that the obstacles bend, from the true state.
#include <algorithm>
#include <cmath>

#include "experts.h"

namespace adr_imitation::sim::experts {

namespace {
// heading = direction of (goal - p)/|goal - p| + sum over obstacles within reach of a push away
// from them and around them; forward speed falls with the heading error and near the goal.
class MobileBaseExpert : public Expert {
 public:
  static std::unique_ptr<MobileBaseExpert> create(const Environment& env, std::string& error) {
    const mjModel* m = env.model();
    std::unique_ptr<MobileBaseExpert> expert(new MobileBaseExpert());
    expert->base_ = mj_name2id(m, mjOBJ_BODY, "base");
    expert->goal_ = mj_name2id(m, mjOBJ_BODY, "goal");
    if (expert->base_ < 0 || expert->goal_ < 0 || env.action_dim() != 2) {
      error = "expert 'mobile_base_navigation' needs bodies 'base' and 'goal' and a 2-entry "
              "action (forward speed, yaw rate)";
      return nullptr;
    }
    for (int body = 0; body < m->nbody; ++body) {
      const char* name = mj_id2name(m, mjOBJ_BODY, body);
      if (name != nullptr && std::string(name).rfind("obstacle", 0) == 0)
        expert->obstacles_.push_back(body);
    }
    expert->ctrl_.resize(2);
    return expert;
  }

  const std::string& name() const override { return name_; }
  void reset(std::uint64_t) override {}
  void set_gain_scale(double scale) override { gain_scale_ = scale; }

  void act(const Environment& env, const Eigen::VectorXd&, Eigen::VectorXd& action) override {
    const mjData* d = env.data();
    const double* p = d->xpos + 3 * base_;
    const double* g = d->xpos + 3 * goal_;
    const double* x_axis = d->xmat + 9 * base_;  // row-major: column 0 = (m[0], m[3], m[6])
    const double yaw = std::atan2(x_axis[3], x_axis[0]);
    const double gx = g[0] - p[0], gy = g[1] - p[1];
    const double distance = std::hypot(gx, gy);
    double fx = gx / std::max(distance, 1e-6), fy = gy / std::max(distance, 1e-6);
    for (const int obstacle : obstacles_) {
      const double* o = d->xpos + 3 * obstacle;
      const double ox = p[0] - o[0], oy = p[1] - o[1];
      const double clearance = std::hypot(ox, oy) - kObstacleRadius - kBaseRadius;
      if (clearance > kReach)
        continue;
      const double push = kPush * (1.0 / std::max(clearance, 0.02) - 1.0 / kReach);
      const double norm = std::max(std::hypot(ox, oy), 1e-6);
      // away from the obstacle, and around it on the side the goal is on
      const double side = (gx * oy - gy * ox) > 0 ? -1.0 : 1.0;
      fx += push * (ox / norm - side * 0.8 * oy / norm);
      fy += push * (oy / norm + side * 0.8 * ox / norm);
    }
    const double heading_error = wrap_angle(std::atan2(fy, fx) - yaw);
    const double turn = kTurnGain * gain_scale_ * heading_error;
    const double forward = kMaxSpeed * std::clamp(distance / kSlowDown, 0.0, 1.0) *
                           std::max(0.0, std::cos(heading_error));
    ctrl_[0] = std::clamp(forward, env.ctrl_low()[0], env.ctrl_high()[0]);
    ctrl_[1] = std::clamp(turn, env.ctrl_low()[1], env.ctrl_high()[1]);
    env.ctrl_to_action(ctrl_, action);
  }

 private:
  static constexpr double kBaseRadius = 0.15, kObstacleRadius = 0.2;
  static constexpr double kReach = 0.45, kPush = 0.25;
  static constexpr double kTurnGain = 3.0, kMaxSpeed = 0.6, kSlowDown = 0.5;
  std::string name_ = "expert";
  int base_ = -1, goal_ = -1;
  std::vector<int> obstacles_;
  Eigen::VectorXd ctrl_;
  double gain_scale_ = 1.0;
};
}  // namespace

std::unique_ptr<Expert> make_mobile_base_navigation(const Environment& env, std::string& error) {
  return MobileBaseExpert::create(env, error);
}

}  // namespace adr_imitation::sim::experts
