// The pendulum's scripted expert ("pendulum_swingup").
#include <Eigen/Dense>
#include <cmath>

#include "experts.h"

namespace adr_imitation::sim::experts {

namespace {
// Pendulum: pump energy towards the upright energy, catch with LQR near the top.
class PendulumExpert : public Expert {
 public:
  static std::unique_ptr<PendulumExpert> create(const Environment& env, std::string& error) {
    const mjModel* m = env.model();
    std::unique_ptr<PendulumExpert> expert(new PendulumExpert());
    const int joint = joint_or_fail(m, "hinge", "pendulum_swingup", error);
    if (joint < 0)
      return nullptr;
    if (env.action_dim() != 1 || m->nq != 1 || m->nv != 1) {
      error = "expert 'pendulum_swingup' needs a 1-dof model with one actuator";
      return nullptr;
    }
    // inertia about the hinge and m*g*l from the model at the upright configuration
    DataPtr d = make_data(m);
    mj_forward(m, d.get());
    expert->inertia_ = d->qM[0];
    const int body = m->jnt_bodyid[joint];
    const double* com = d->subtree_com + 3 * body;
    const double* anchor = d->xanchor + 3 * joint;
    const double l = std::sqrt((com[0] - anchor[0]) * (com[0] - anchor[0]) +
                               (com[2] - anchor[2]) * (com[2] - anchor[2]));
    expert->mgl_ = m->body_subtreemass[body] * -m->opt.gravity[2] * l;
    expert->umax_ = env.ctrl_high()[0];
    Eigen::MatrixXd A, B;
    linearize_control_step(env, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1),
                           Eigen::VectorXd::Zero(1), A, B);
    Eigen::Matrix2d Q = Eigen::Vector2d(10.0, 1.0).asDiagonal();
    Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 0.1);
    expert->K_ = dlqr(A, B, Q, R);
    expert->ctrl_.resize(1);
    return expert;
  }

  const std::string& name() const override { return name_; }
  void reset(std::uint64_t) override {}
  void set_gain_scale(double scale) override { gain_scale_ = scale; }

  void act(const Environment& env, const Eigen::VectorXd&, Eigen::VectorXd& action) override {
    const double theta = wrap_angle(env.data()->qpos[0]);
    const double omega = env.data()->qvel[0];
    double u;
    if (std::abs(theta) < 0.5 && std::abs(omega) < 4.0) {
      // balance
      u = -gain_scale_ * (K_(0, 0) * theta + K_(0, 1) * omega);
    } else {
      // energy pumping (E = 0 upright)
      const double energy = 0.5 * inertia_ * omega * omega + mgl_ * (std::cos(theta) - 1.0);
      u = gain_scale_ * 5.0 * (-energy) * omega;
      if (std::abs(omega) < 1e-3 && std::abs(theta) > 3.0)
        u = umax_;  // kick off the bottom
    }
    ctrl_[0] = std::clamp(u, -umax_, umax_);
    env.ctrl_to_action(ctrl_, action);
  }

 private:
  std::string name_ = "expert";
  double inertia_ = 0, mgl_ = 0, umax_ = 0, gain_scale_ = 1.0;
  Eigen::MatrixXd K_;
  Eigen::VectorXd ctrl_;
};
}  // namespace

std::unique_ptr<Expert> make_pendulum_swingup(const Environment& env, std::string& error) {
  return PendulumExpert::create(env, error);
}

}  // namespace adr_imitation::sim::experts
