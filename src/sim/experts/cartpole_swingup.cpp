// The cart-pole's scripted expert ("cartpole_swingup").
#include <Eigen/Dense>
#include <cmath>

#include "experts.h"

namespace adr_imitation::sim::experts {

namespace {
// Cart-pole: cart acceleration a = k E theta' cos(theta) pumps the pole's energy (E = 0
// upright), with a weak PD pulling the cart back to the middle; LQR near the top.
class CartPoleExpert : public Expert {
 public:
  static std::unique_ptr<CartPoleExpert> create(const Environment& env, std::string& error) {
    const mjModel* m = env.model();
    std::unique_ptr<CartPoleExpert> expert(new CartPoleExpert());
    const int slider = joint_or_fail(m, "slider", "cartpole_swingup", error);
    const int hinge = joint_or_fail(m, "hinge", "cartpole_swingup", error);
    if (slider < 0 || hinge < 0)
      return nullptr;
    if (env.action_dim() != 1 || m->nq != 2 || m->nv != 2 || m->jnt_qposadr[slider] != 0) {
      error = "expert 'cartpole_swingup' needs a 2-dof model (slider, hinge) with one actuator";
      return nullptr;
    }
    DataPtr d = make_data(m);
    mj_forward(m, d.get());
    const int pole = m->jnt_bodyid[hinge];
    const double* com = d->subtree_com + 3 * pole;
    const double* anchor = d->xanchor + 3 * hinge;
    const double l = std::abs(com[2] - anchor[2]);
    expert->pole_mass_ = m->body_subtreemass[pole];
    expert->mgl_ = expert->pole_mass_ * -m->opt.gravity[2] * l;
    expert->pole_inertia_ = d->qM[m->dof_Madr[1]];  // about the hinge
    expert->total_mass_ = m->body_subtreemass[m->jnt_bodyid[slider]];
    expert->umax_ = env.ctrl_high()[0];
    Eigen::MatrixXd A, B;
    linearize_control_step(env, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2),
                           Eigen::VectorXd::Zero(1), A, B);
    Eigen::Vector4d q(1.0, 20.0, 1.0, 1.0);
    Eigen::MatrixXd Q = q.asDiagonal();
    Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, 0.05);
    expert->K_ = dlqr(A, B, Q, R);
    expert->ctrl_.resize(1);
    return expert;
  }

  const std::string& name() const override { return name_; }
  void reset(std::uint64_t) override {}
  void set_gain_scale(double scale) override { gain_scale_ = scale; }

  void act(const Environment& env, const Eigen::VectorXd&, Eigen::VectorXd& action) override {
    const double x = env.data()->qpos[0];
    const double theta = wrap_angle(env.data()->qpos[1]);
    const double v = env.data()->qvel[0];
    const double omega = env.data()->qvel[1];
    double force;
    if (std::abs(theta) < 0.35 && std::abs(omega) < 3.0) {
      const Eigen::Vector4d state(x, theta, v, omega);
      force = -gain_scale_ * (K_.row(0).dot(state));
    } else {
      const double energy = 0.5 * pole_inertia_ * omega * omega + mgl_ * (std::cos(theta) - 1.0);
      double accel = gain_scale_ * 24.0 * energy * omega * std::cos(theta) / mgl_;
      accel = std::clamp(accel, -9.0, 9.0);
      accel += -gain_scale_ * (2.0 * x + 2.0 * v);
      if (std::abs(omega) < 1e-3 && std::abs(theta) > 3.0)
        accel = 3.0;  // kick
      force = total_mass_ * accel;
    }
    ctrl_[0] = std::clamp(force, -umax_, umax_);
    env.ctrl_to_action(ctrl_, action);
  }

 private:
  std::string name_ = "expert";
  double pole_mass_ = 0, mgl_ = 0, pole_inertia_ = 0, total_mass_ = 0, umax_ = 0;
  double gain_scale_ = 1.0;
  Eigen::MatrixXd K_;
  Eigen::VectorXd ctrl_;
};
}  // namespace

std::unique_ptr<Expert> make_cartpole_swingup(const Environment& env, std::string& error) {
  return CartPoleExpert::create(env, error);
}

}  // namespace adr_imitation::sim::experts
