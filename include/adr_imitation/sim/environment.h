// A reinforcement-learning style environment built from an MJCF model plus a YAML task spec
// (task_spec.h). ROS-free; step() allocates nothing after construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "adr_imitation/sim/mujoco_handles.h"
#include "adr_imitation/sim/task_spec.h"

namespace adr_imitation::sim {

// Why an episode ended (kNone while it runs). Names match EpisodeResult.termination_reason.
enum class TerminationReason { kNone, kTruncated, kUnhealthy, kNonFinite, kMujocoWarning };

// "", "truncated", "unhealthy", "non_finite", "mujoco_warning".
const char* termination_reason_name(TerminationReason reason);

struct StepResult {
  Eigen::VectorXd observation;  // observation after the step
  double reward = 0.0;
  bool terminated = false;  // unhealthy / non-finite / MuJoCo warning
  bool truncated = false;   // max_episode_steps reached (and not terminated)
  TerminationReason reason = TerminationReason::kNone;
  bool action_rejected = false;  // the given action was NaN/Inf or of the wrong size
  bool done() const { return terminated || truncated; }
};

// Visual description of a geom (for rviz markers). Pose is the geom's world pose.
struct GeomInfo {
  int body = 0;                                    // body index
  int type = 0;                                    // mjtGeom
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // MuJoCo geom_size
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();
  std::string name;  // may be empty
};

class Environment;

struct EnvironmentResult {
  std::unique_ptr<Environment> env;
  std::string error;  // names the file and the offending entry when !env
  bool ok() const { return env != nullptr; }
};

class Environment {
 public:
  // Loads the task YAML and the MJCF it names. Errors (unreadable YAML, bad structure, MuJoCo
  // load errors, unknown joint/actuator/sensor/body/site names) come back in `error`, e.g.
  //   "tasks/x/task.yaml: observation[1].joints: unknown joint 'hinge2'".
  static EnvironmentResult load(const std::string& task_yaml_path);
  // Builds from an already parsed spec (spec.model_path must name the MJCF).
  static EnvironmentResult create(const TaskSpec& spec);

  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

  // Starts an episode: mj_resetData, initial qpos/qvel, uniform noise and randomised targets
  // drawn from a generator seeded with `seed`. Same seed => bit-identical episode.
  const Eigen::VectorXd& reset(std::uint64_t seed);

  // One control step (frame_skip physics steps) with `action` (action_dim values, in the task's
  // convention: [-1, 1] per actuator when normalized, clipped; raw ctrl otherwise, clipped to
  // ctrlrange). A NaN/Inf action or one of the wrong size is rejected: the previous safe action
  // is held and counted in rejected_actions(). Never throws, never allocates. Calling step()
  // after the episode ended (done) returns the last result again without stepping.
  const StepResult& step(const Eigen::VectorXd& action);

  int observation_dim() const { return static_cast<int>(last_.observation.size()); }
  int action_dim() const { return static_cast<int>(actuator_ids_.size()); }
  const Eigen::VectorXd& observation() const { return last_.observation; }
  const StepResult& last_result() const { return last_; }

  // Episode bookkeeping since the last reset().
  int episode_step() const { return step_count_; }
  double episode_return() const { return episode_return_; }
  int rejected_actions() const { return rejected_actions_; }
  // Value of each reward term (before weighting) at the last step, in task order.
  const Eigen::VectorXd& reward_term_values() const { return reward_values_; }
  std::uint64_t episode_seed() const { return seed_; }
  bool done() const { return last_.done(); }
  // Simulated seconds since reset (episode_step * control_period).
  double episode_time() const { return step_count_ * control_period(); }

  // Control period in seconds: frame_skip * timestep.
  double control_period() const { return spec_.frame_skip * model_->opt.timestep; }
  int max_episode_steps() const { return spec_.max_episode_steps; }
  // Overrides the truncation length (e.g. a shorter episode for a test). n >= 1.
  void set_max_episode_steps(int n) { spec_.max_episode_steps = n < 1 ? 1 : n; }

  // Maps an action in the task convention to actuator ctrl values (what step() applies).
  void action_to_ctrl(const Eigen::VectorXd& action, Eigen::VectorXd& ctrl) const;
  // Inverse: ctrl values to the task's action convention (for experts that compute torques).
  void ctrl_to_action(const Eigen::VectorXd& ctrl, Eigen::VectorXd& action) const;
  // The ctrlrange of each action entry's actuator (low, high); +-inf when not limited.
  const Eigen::VectorXd& ctrl_low() const { return ctrl_low_; }
  const Eigen::VectorXd& ctrl_high() const { return ctrl_high_; }
  bool normalized_actions() const { return spec_.normalized_actions; }
  const std::vector<int>& actuator_ids() const { return actuator_ids_; }
  // Names of the action entries (actuator names), of the observation entries ("hinge.cos", ...).
  const std::vector<std::string>& action_names() const { return action_names_; }
  const std::vector<std::string>& observation_names() const { return observation_names_; }

  // Normalised score 100*(R - R_random)/(R_expert - R_random); NaN without reference returns.
  double normalized_score(double episode_return) const;
  bool has_reference_returns() const;
  double reference_expert() const;  // NaN if not given
  double reference_random() const;  // NaN if not given

  // Bodies (index 0 is "world") and their current world poses, e.g. for tf.
  int num_bodies() const { return model_->nbody; }
  const std::string& body_name(int body) const { return body_names_[body]; }
  int body_parent(int body) const { return model_->body_parentid[body]; }
  Eigen::Vector3d body_position(int body) const;
  Eigen::Quaterniond body_orientation(int body) const;

  // Geoms and their current world poses, e.g. for rviz markers.
  const std::vector<GeomInfo>& geoms() const { return geoms_; }
  Eigen::Vector3d geom_position(int geom) const;
  Eigen::Quaterniond geom_orientation(int geom) const;

  // Hinge/slide joints (names, qpos/qvel) for sensor_msgs/JointState.
  const std::vector<std::string>& scalar_joint_names() const { return scalar_joint_names_; }
  /// Writes the position and velocity of each scalar joint (scalar_joint_names() order) to
  /// `position` and `velocity` (scalar_joint_names().size() values each).
  void scalar_joint_state(double* position, double* velocity) const;

  const TaskSpec& spec() const { return spec_; }
  const std::string& task_name() const { return spec_.name; }
  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  // Mutable access for tools and tests; call forward() after changing the state so that
  // kinematics, sensors and observation() match it again.
  mjData* mutable_data() { return data_.get(); }
  void forward();

 private:
  struct ObsTerm;
  struct RewardTerm;
  struct HealthyTerm;
  struct TargetTerm;
  Environment();
  std::string resolve();  // names -> ids, sizes buffers; returns error or ""
  // the steps of resolve(), each "" or the error
  struct NameLookup;
  std::string resolve_observation(NameLookup& names);
  std::string resolve_actions(NameLookup& names);
  std::string resolve_rewards(NameLookup& names);
  std::string resolve_health(NameLookup& names);
  std::string resolve_initial_state(NameLookup& names);
  std::string resolve_targets(NameLookup& names);
  std::string collect_scene(NameLookup& names);
  void compute_observation(Eigen::VectorXd& out) const;
  double compute_reward();
  void point_position(int kind, int id, double out[3]) const;
  bool is_healthy() const;
  bool state_finite() const;
  int warning_count() const;

  TaskSpec spec_;
  ModelPtr model_;
  DataPtr data_;

  std::vector<ObsTerm> obs_terms_;
  std::vector<RewardTerm> reward_terms_;
  std::vector<HealthyTerm> healthy_terms_;
  std::vector<TargetTerm> target_terms_;
  std::vector<std::pair<int, double>> initial_qpos_, initial_qvel_;  // qpos/qvel address, value

  std::vector<int> actuator_ids_;
  Eigen::VectorXd ctrl_low_, ctrl_high_;
  Eigen::VectorXd applied_action_;  // last safe action (task convention, clipped)
  Eigen::VectorXd neutral_action_;  // the action for zero ctrl (held at episode start)
  Eigen::VectorXd ctrl_;            // scratch
  Eigen::VectorXd reward_values_;
  std::vector<std::string> action_names_, observation_names_, body_names_, scalar_joint_names_;
  std::vector<int> scalar_joint_qpos_, scalar_joint_dof_;
  std::vector<GeomInfo> geoms_;

  std::mt19937_64 rng_;
  std::uint64_t seed_ = 0;
  StepResult last_;
  int step_count_ = 0;
  double episode_return_ = 0.0;
  int rejected_actions_ = 0;
};

}  // namespace adr_imitation::sim
