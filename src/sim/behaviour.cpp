#include "adr_imitation/sim/behaviour.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace adr_imitation::sim {

namespace {

double wrap_angle(double angle) {
  angle = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (angle < 0)
    angle += 2.0 * M_PI;
  return angle - M_PI;
}

int joint_or_fail(const mjModel* m, const char* name, const std::string& expert,
                  std::string& error) {
  const int id = mj_name2id(m, mjOBJ_JOINT, name);
  if (id < 0 && error.empty()) {
    error = "expert '" + expert + "' needs a joint named '" + name + "'";
  }
  return id;
}

// Torque on a dof -> ctrl of the action's actuators (motor actuators on joints).
bool dof_actuators(const Environment& env, std::vector<int>& dof, std::vector<double>& gear) {
  const mjModel* m = env.model();
  for (int id : env.actuator_ids()) {
    if (m->actuator_trntype[id] != mjTRN_JOINT)
      return false;
    dof.push_back(m->jnt_dofadr[m->actuator_trnid[2 * id]]);
    gear.push_back(m->actuator_gear[6 * id]);
  }
  return true;
}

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

// Half range of each action entry (for noise in the action's units).
Eigen::VectorXd action_half_range(const Environment& env) {
  Eigen::VectorXd half = Eigen::VectorXd::Ones(env.action_dim());
  if (!env.normalized_actions()) {
    for (int i = 0; i < env.action_dim(); ++i) {
      const double span = env.ctrl_high()[i] - env.ctrl_low()[i];
      half[i] = std::isfinite(span) ? 0.5 * span : 1.0;
    }
  }
  return half;
}

void clip_action(const Environment& env, Eigen::VectorXd& action) {
  for (int i = 0; i < action.size(); ++i) {
    if (env.normalized_actions()) {
      action[i] = std::clamp(action[i], -1.0, 1.0);
    } else {
      action[i] = std::clamp(action[i], env.ctrl_low()[i], env.ctrl_high()[i]);
    }
  }
}

// Uniform over the action range (ctrlrange for raw actions, [-1, 1] when unlimited).
class RandomBehaviour : public Behaviour {
 public:
  explicit RandomBehaviour(const Environment& env, std::string name = "random")
      : name_(std::move(name)), low_(env.action_dim()), high_(env.action_dim()) {
    for (int i = 0; i < env.action_dim(); ++i) {
      const bool finite = std::isfinite(env.ctrl_low()[i]) && std::isfinite(env.ctrl_high()[i]);
      low_[i] = env.normalized_actions() ? -1.0 : (finite ? env.ctrl_low()[i] : -1.0);
      high_[i] = env.normalized_actions() ? 1.0 : (finite ? env.ctrl_high()[i] : 1.0);
    }
  }
  const std::string& name() const override { return name_; }
  void reset(std::uint64_t seed) override { rng_.seed(behaviour_seed(seed, 1)); }
  void act(const Environment&, const Eigen::VectorXd&, Eigen::VectorXd& action) override {
    for (int i = 0; i < action.size(); ++i) {
      action[i] = low_[i] + (high_[i] - low_[i]) * uniform_(rng_);
    }
  }

 private:
  std::string name_;
  Eigen::VectorXd low_, high_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

// The expert perturbed: gain scale, action delay (ring buffer), Gaussian noise, random actions.
class PerturbedExpert : public Behaviour {
 public:
  PerturbedExpert(std::unique_ptr<Expert> expert, const Environment& env, std::string name,
                  const DegradedSpec& spec, std::uint64_t salt)
      : name_(std::move(name)),
        expert_(std::move(expert)),
        random_(env),
        spec_(spec),
        salt_(salt),
        half_range_(action_half_range(env)),
        history_(spec.delay_steps + 1, Eigen::VectorXd::Zero(env.action_dim())) {
    expert_->set_gain_scale(spec.gain_scale);
  }
  const std::string& name() const override { return name_; }
  void reset(std::uint64_t seed) override {
    expert_->reset(seed);
    random_.reset(behaviour_seed(seed, salt_ + 1));
    rng_.seed(behaviour_seed(seed, salt_));
    filled_ = 0;
    head_ = 0;
  }
  void act(const Environment& env, const Eigen::VectorXd& observation,
           Eigen::VectorXd& action) override {
    // the expert's answer enters the delay line; the oldest one comes out
    Eigen::VectorXd& slot = history_[head_];
    slot = action;
    expert_->act(env, observation, slot);
    head_ = (head_ + 1) % static_cast<int>(history_.size());
    if (filled_ < static_cast<int>(history_.size()))
      ++filled_;
    if (filled_ == static_cast<int>(history_.size())) {
      action = history_[head_];  // oldest entry (== slot when there is no delay)
    }                            // else: hold the previous action until the delay line has filled
    if (spec_.random_prob > 0 && uniform_(rng_) < spec_.random_prob) {
      random_.act(env, observation, action);
    }
    if (spec_.noise_std > 0) {
      for (int i = 0; i < action.size(); ++i)
        action[i] += spec_.noise_std * half_range_[i] * gauss_(rng_);
    }
    clip_action(env, action);
  }

 private:
  std::string name_;
  std::unique_ptr<Expert> expert_;
  RandomBehaviour random_;
  DegradedSpec spec_;
  std::uint64_t salt_;
  Eigen::VectorXd half_range_;
  std::vector<Eigen::VectorXd> history_;
  int head_ = 0, filled_ = 0;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

// Per episode one of the member behaviours, drawn with the given weights.
class MixtureBehaviour : public Behaviour {
 public:
  MixtureBehaviour(std::vector<std::unique_ptr<Behaviour>> members, std::vector<double> weights)
      : members_(std::move(members)), weights_(std::move(weights)) {}
  const std::string& name() const override { return name_; }
  void reset(std::uint64_t seed) override {
    std::mt19937_64 rng(behaviour_seed(seed, 99));
    std::discrete_distribution<int> pick(weights_.begin(), weights_.end());
    current_ = pick(rng);
    members_[current_]->reset(seed);
    name_ = "mixture/" + members_[current_]->name();
  }
  void act(const Environment& env, const Eigen::VectorXd& observation,
           Eigen::VectorXd& action) override {
    members_[current_]->act(env, observation, action);
  }

 private:
  std::vector<std::unique_ptr<Behaviour>> members_;
  std::vector<double> weights_;
  int current_ = 0;
  std::string name_ = "mixture";
};

}  // namespace

std::uint64_t behaviour_seed(std::uint64_t episode_seed, std::uint64_t salt) {
  // splitmix64 of the seed mixed with the salt
  std::uint64_t z = episode_seed + 0x9E3779B97F4A7C15ull * (salt + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Eigen::MatrixXd dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, int iterations) {
  Eigen::MatrixXd P = Q;
  Eigen::MatrixXd K;
  for (int i = 0; i < iterations; ++i) {
    K = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
    const Eigen::MatrixXd next = Q + A.transpose() * P * (A - B * K);
    const double change = (next - P).cwiseAbs().maxCoeff();
    P = 0.5 * (next + next.transpose());
    if (change < 1e-10 * (1.0 + P.cwiseAbs().maxCoeff()))
      break;
  }
  return (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
}

void linearize_control_step(const Environment& env, const Eigen::VectorXd& qpos,
                            const Eigen::VectorXd& qvel, const Eigen::VectorXd& u0,
                            Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  const mjModel* m = env.model();
  const int nq = m->nq, nv = m->nv, nu = env.action_dim();
  const int n = nq + nv;
  const int frame_skip = env.spec().frame_skip;
  DataPtr d = make_data(m);
  auto simulate = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& out) {
    mj_resetData(m, d.get());
    for (int i = 0; i < nq; ++i)
      d->qpos[i] = x[i];
    for (int i = 0; i < nv; ++i)
      d->qvel[i] = x[nq + i];
    for (int i = 0; i < nu; ++i)
      d->ctrl[env.actuator_ids()[i]] = u[i];
    for (int k = 0; k < frame_skip; ++k)
      mj_step(m, d.get());
    out.resize(n);
    for (int i = 0; i < nq; ++i)
      out[i] = d->qpos[i];
    for (int i = 0; i < nv; ++i)
      out[nq + i] = d->qvel[i];
  };
  Eigen::VectorXd x0(n);
  x0 << qpos, qvel;
  A.resize(n, n);
  B.resize(n, nu);
  const double eps = 1e-6;
  Eigen::VectorXd plus, minus;
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd x = x0;
    x[j] += eps;
    simulate(x, u0, plus);
    x[j] -= 2 * eps;
    simulate(x, u0, minus);
    A.col(j) = (plus - minus) / (2 * eps);
  }
  for (int j = 0; j < nu; ++j) {
    Eigen::VectorXd u = u0;
    u[j] += eps;
    simulate(x0, u, plus);
    u[j] -= 2 * eps;
    simulate(x0, u, minus);
    B.col(j) = (plus - minus) / (2 * eps);
  }
}

std::unique_ptr<Expert> make_expert(const Environment& env, std::string& error) {
  const std::string& name = env.spec().expert;
  error.clear();
  std::unique_ptr<Expert> expert;
  if (name.empty()) {
    error = "task '" + env.task_name() + "' names no scripted expert (key 'expert')";
    return nullptr;
  } else if (name == "pendulum_swingup") {
    expert = PendulumExpert::create(env, error);
  } else if (name == "cartpole_swingup") {
    expert = CartPoleExpert::create(env, error);
  } else if (name == "reacher_jacobian_pd") {
    expert = ReacherExpert::create(env, error);
  } else {
    error = "unknown expert '" + name +
            "' (known: pendulum_swingup, cartpole_swingup, reacher_jacobian_pd)";
    return nullptr;
  }
  if (!expert && error.empty())
    error = "expert '" + name + "' could not be built";
  return expert;
}

const std::vector<std::string>& behaviour_names() {
  static const std::vector<std::string> names = {"expert",   "noisy_expert", "imperfect_expert",
                                                 "degraded", "random",       "mixture"};
  return names;
}

std::unique_ptr<Behaviour> make_behaviour(const std::string& name, const Environment& env,
                                          std::string& error) {
  error.clear();
  if (name == "random")
    return std::make_unique<RandomBehaviour>(env);
  if (std::find(behaviour_names().begin(), behaviour_names().end(), name) ==
      behaviour_names().end()) {
    error = "unknown behaviour '" + name +
            "' (known: expert, noisy_expert, imperfect_expert, degraded, random, mixture)";
    return nullptr;
  }
  auto expert = make_expert(env, error);
  if (!expert)
    return nullptr;
  if (name == "expert")
    return expert;
  DegradedSpec demo;
  demo.noise_std = 0.05;
  if (name == "noisy_expert") {
    return std::make_unique<PerturbedExpert>(std::move(expert), env, "noisy_expert", demo, 10);
  }
  if (name == "imperfect_expert") {
    return std::make_unique<PerturbedExpert>(std::move(expert), env, "imperfect_expert",
                                             env.spec().imperfect, 30);
  }
  if (name == "degraded") {
    return std::make_unique<PerturbedExpert>(std::move(expert), env, "degraded",
                                             env.spec().degraded, 20);
  }
  // mixture
  std::vector<std::unique_ptr<Behaviour>> members;
  members.push_back(
      std::make_unique<PerturbedExpert>(std::move(expert), env, "noisy_expert", demo, 10));
  members.push_back(std::make_unique<PerturbedExpert>(make_expert(env, error), env, "degraded",
                                                      env.spec().degraded, 20));
  members.push_back(std::make_unique<RandomBehaviour>(env));
  return std::make_unique<MixtureBehaviour>(std::move(members), std::vector<double>{1, 2, 1});
}

}  // namespace adr_imitation::sim
