// The mobile base's scripted expert ("mobile_base_navigation"): a unicycle steered towards
// the goal along a potential field bent by what its laser sees. It reads only the task's
// observation (the twist, the twelve scan sectors, the goal in the base frame), so its
// behaviour is a function a policy can learn from the same observation.
#include <algorithm>
#include <cmath>

#include "experts.h"

namespace adr_imitation::sim::experts {

namespace {
// heading = direction of goal/|goal| + for every sector nearer than kReach a push away from it
// and around it on the goal's side; the forward speed falls with the heading error, near the
// goal and when something is close ahead.
class MobileBaseExpert : public Expert {
 public:
  static std::unique_ptr<MobileBaseExpert> create(const Environment& env, std::string& error) {
    if (env.observation_dim() != 2 + kSectors + 2 || env.action_dim() != 2) {
      error = "expert 'mobile_base_navigation' needs the observation [forward speed, yaw rate, " +
              std::to_string(kSectors) +
              " scan sectors from -pi, goal x, goal y in the base frame] and the action "
              "[forward speed, yaw rate]";
      return nullptr;
    }
    std::unique_ptr<MobileBaseExpert> expert(new MobileBaseExpert());
    expert->ctrl_.resize(2);
    return expert;
  }

  const std::string& name() const override { return name_; }
  void reset(std::uint64_t) override {}
  void set_gain_scale(double scale) override { gain_scale_ = scale; }

  void act(const Environment& env, const Eigen::VectorXd& observation,
           Eigen::VectorXd& action) override {
    const double gx = observation[2 + kSectors], gy = observation[3 + kSectors];
    const double distance = std::hypot(gx, gy);
    double fx = gx / std::max(distance, 1e-6), fy = gy / std::max(distance, 1e-6);
    double ahead = kReach;  // the nearest range within 45 degrees of straight ahead
    for (int k = 0; k < kSectors; ++k) {
      const double range = observation[2 + k];
      const double angle = -M_PI + (k + 0.5) * 2.0 * M_PI / kSectors;  // the sector's centre
      if (std::abs(angle) < M_PI / 4)
        ahead = std::min(ahead, range);
      if (range >= kReach)
        continue;
      const double push =
          kPush * (1.0 / std::max(range - kBaseRadius, 0.02) - 1.0 / (kReach - kBaseRadius));
      const double ox = std::cos(angle), oy = std::sin(angle);
      // away from what is seen, and around it on the side the goal is on
      const double side = (gx * oy - gy * ox) > 0 ? 1.0 : -1.0;
      fx += push * (-ox + side * 0.8 * oy);
      fy += push * (-oy - side * 0.8 * ox);
    }
    const double heading_error = std::atan2(fy, fx);
    const double turn = kTurnGain * gain_scale_ * heading_error;
    const double clear = std::clamp((ahead - kBaseRadius - 0.05) / 0.3, 0.0, 1.0);
    const double forward = kMaxSpeed * std::clamp(distance / kSlowDown, 0.0, 1.0) *
                           std::max(0.0, std::cos(heading_error)) * std::max(clear, 0.2);
    ctrl_[0] = std::clamp(forward, env.ctrl_low()[0], env.ctrl_high()[0]);
    ctrl_[1] = std::clamp(turn, env.ctrl_low()[1], env.ctrl_high()[1]);
    env.ctrl_to_action(ctrl_, action);
  }

 private:
  static constexpr int kSectors = 12;
  static constexpr double kBaseRadius = 0.15, kReach = 0.7, kPush = 0.15;
  static constexpr double kTurnGain = 3.0, kMaxSpeed = 0.6, kSlowDown = 0.5;
  std::string name_ = "expert";
  Eigen::VectorXd ctrl_;
  double gain_scale_ = 1.0;
};
}  // namespace

std::unique_ptr<Expert> make_mobile_base_navigation(const Environment& env, std::string& error) {
  return MobileBaseExpert::create(env, error);
}

}  // namespace adr_imitation::sim::experts
