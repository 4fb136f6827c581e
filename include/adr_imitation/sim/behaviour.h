// Behaviours: anything that produces actions for an Environment. Scripted experts for the
// built-in tasks and the dataset generators (noisy expert, degraded expert, uniform random, a
// replay-like mixture). Everything is seeded: same seed, same actions, bit for bit.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "adr_imitation/sim/environment.h"

namespace adr_imitation::sim {

class Behaviour {
 public:
  virtual ~Behaviour() = default;
  // A short name recorded in EpisodeResult.behaviour ("expert", "random", ...).
  virtual const std::string& name() const = 0;
  // Called at the start of every episode (after env.reset(seed)) with the episode's seed.
  virtual void reset(std::uint64_t seed) = 0;
  // Writes the action for the current state into `action` (already sized env.action_dim(),
  // holding the previous action), in the env's action convention. `observation` is
  // env.observation(); experts may also read the simulator state through env.data().
  virtual void act(const Environment& env, const Eigen::VectorXd& observation,
                   Eigen::VectorXd& action) = 0;
};

// A scripted expert. gain_scale multiplies its feedback gains (1 = the tuned expert).
class Expert : public Behaviour {
 public:
  virtual void set_gain_scale(double scale) = 0;
};

// The task's scripted expert named in its YAML (`expert:`): "pendulum_swingup" (energy pumping +
// LQR), "cartpole_swingup" (energy pumping with cart centring + LQR), "reacher_jacobian_pd"
// (Jacobian-transpose PD with gravity compensation). Returns nullptr with `error` set when the
// task names none, an unknown one, or the model lacks the joints/sites it needs.
std::unique_ptr<Expert> make_expert(const Environment& env, std::string& error);

// The expert names make_expert() knows (the registry in src/sim/experts/registry.cpp).
const std::vector<std::string>& expert_names();

// Dataset behaviours by name:
//   "expert"        the scripted expert, no noise
//   "noisy_expert"  expert + Gaussian action noise (std 0.05 of the half range): demonstrations
//   "imperfect_expert"  the expert with the task's `imperfect:` parameters (more action noise,
//                   occasional uniform-random actions): a human-like demonstrator that loses
//                   10-30 % of the expert's normalised score
//   "failing_expert"  the expert with the task's `failing:` parameters: a demonstrator whose
//                   mistakes fail the task (about 20-50 normalised)
//   "degraded"      expert with the task's `degraded:` parameters (action noise, gain scale,
//                   delay in control steps, probability of a uniform-random action); tuned per
//                   task to land roughly 30-60 normalised
//   "random"        uniform over the action range
//   "mixture"       per episode one of noisy_expert (25%), degraded (50%), random (25%), like a
//                   replay buffer of a learning agent
// Returns nullptr with `error` set for an unknown name or a task without an expert.
std::unique_ptr<Behaviour> make_behaviour(const std::string& name, const Environment& env,
                                          std::string& error);

// The names make_behaviour() accepts.
const std::vector<std::string>& behaviour_names();

// Discrete-time LQR gain K (u = -K x) for x' = A x + B u by iterating the Riccati equation.
Eigen::MatrixXd dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, int iterations = 5000);

// Linearises one control step of env (frame_skip physics steps, ctrl held) around the state
// (qpos, qvel) with ctrl = u0 by central differences, on a scratch mjData; the state is
// x = [qpos; qvel] (models with nq == nv only), u = ctrl of the action's actuators.
void linearize_control_step(const Environment& env, const Eigen::VectorXd& qpos,
                            const Eigen::VectorXd& qvel, const Eigen::VectorXd& u0,
                            Eigen::MatrixXd& A, Eigen::MatrixXd& B);

// A seed for a behaviour's generator derived from the episode seed (decorrelated from the
// environment's reset noise).
std::uint64_t behaviour_seed(std::uint64_t episode_seed, std::uint64_t salt);

}  // namespace adr_imitation::sim
