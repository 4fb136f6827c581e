#include "adr_imitation/sim/behaviour.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace adr_imitation::sim {

namespace {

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

const std::vector<std::string>& behaviour_names() {
  static const std::vector<std::string> names = {
      "expert",   "noisy_expert", "imperfect_expert", "failing_expert",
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
    std::string known;
    for (const std::string& each : behaviour_names())
      known += (known.empty() ? "" : ", ") + each;
    error = "unknown behaviour '" + name + "' (known: " + known + ")";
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
  if (name == "failing_expert") {
    return std::make_unique<PerturbedExpert>(std::move(expert), env, "failing_expert",
                                             env.spec().failing, 40);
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
