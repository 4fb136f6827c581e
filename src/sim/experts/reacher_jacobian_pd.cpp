// The reacher's scripted expert ("reacher_jacobian_pd").
#include <Eigen/Dense>
#include <cmath>

#include "experts.h"

namespace adr_imitation::sim::experts {

namespace {
// Reacher: tau = J^T (Kp (target - tip) - Kd tip_velocity) - Dq qvel + qfrc_bias.
class ReacherExpert : public Expert {
 public:
  static std::unique_ptr<ReacherExpert> create(const Environment& env, std::string& error) {
    const mjModel* m = env.model();
    std::unique_ptr<ReacherExpert> expert(new ReacherExpert());
    expert->tip_ = mj_name2id(m, mjOBJ_SITE, "fingertip");
    expert->target_ = mj_name2id(m, mjOBJ_SITE, "target");
    if (expert->tip_ < 0 || expert->target_ < 0) {
      error = "expert 'reacher_jacobian_pd' needs sites named 'fingertip' and 'target'";
      return nullptr;
    }
    if (!dof_actuators(env, expert->dof_, expert->gear_)) {
      error = "expert 'reacher_jacobian_pd' needs joint actuators";
      return nullptr;
    }
    expert->jacp_.resize(3 * m->nv);
    expert->ctrl_.resize(env.action_dim());
    expert->tau_.resize(m->nv);
    return expert;
  }

  const std::string& name() const override { return name_; }
  void reset(std::uint64_t) override {}
  void set_gain_scale(double scale) override { gain_scale_ = scale; }

  void act(const Environment& env, const Eigen::VectorXd&, Eigen::VectorXd& action) override {
    const mjModel* m = env.model();
    const mjData* d = env.data();
    const int nv = m->nv;
    mj_jacSite(m, d, jacp_.data(), nullptr, tip_);
    const double* tip = d->site_xpos + 3 * tip_;
    const double* target = d->site_xpos + 3 * target_;
    double force[3];
    for (int r = 0; r < 3; ++r) {
      double velocity = 0.0;
      for (int c = 0; c < nv; ++c)
        velocity += jacp_[r * nv + c] * d->qvel[c];
      force[r] = gain_scale_ * (kp_ * (target[r] - tip[r]) - kd_ * velocity);
    }
    for (int c = 0; c < nv; ++c) {
      double t = d->qfrc_bias[c] - gain_scale_ * joint_damping_ * d->qvel[c];
      for (int r = 0; r < 3; ++r)
        t += jacp_[r * nv + c] * force[r];
      tau_[c] = t;
    }
    for (int i = 0; i < env.action_dim(); ++i)
      ctrl_[i] = tau_[dof_[i]] / gear_[i];
    env.ctrl_to_action(ctrl_, action);
  }

 private:
  std::string name_ = "expert";
  int tip_ = -1, target_ = -1;
  std::vector<int> dof_;
  std::vector<double> gear_;
  std::vector<double> jacp_;
  Eigen::VectorXd ctrl_, tau_;
  double kp_ = 60.0, kd_ = 6.0, joint_damping_ = 0.3, gain_scale_ = 1.0;
};
}  // namespace

std::unique_ptr<Expert> make_reacher_jacobian_pd(const Environment& env, std::string& error) {
  return ReacherExpert::create(env, error);
}

}  // namespace adr_imitation::sim::experts
