// The environment at run time: loading a task, reset, step, observation, reward and the
// scene queries; environment_resolve.cpp resolves a task's names against its model.
#include "adr_imitation/sim/environment.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "environment_terms.h"

namespace adr_imitation::sim {

namespace {
double wrap_angle(double angle) {
  angle = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (angle < 0)
    angle += 2.0 * M_PI;
  return angle - M_PI;
}
}  // namespace

Environment::Environment() = default;
Environment::~Environment() = default;

const char* termination_reason_name(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kNone:
      return "";
    case TerminationReason::kTruncated:
      return "truncated";
    case TerminationReason::kUnhealthy:
      return "unhealthy";
    case TerminationReason::kNonFinite:
      return "non_finite";
    case TerminationReason::kMujocoWarning:
      return "mujoco_warning";
  }
  return "";
}

EnvironmentResult Environment::load(const std::string& task_yaml_path) {
  TaskSpecResult parsed = parse_task_spec_file(task_yaml_path);
  if (!parsed.ok()) {
    EnvironmentResult result;
    result.error = parsed.error;
    return result;
  }
  return create(*parsed.spec);
}

EnvironmentResult Environment::create(const TaskSpec& spec) {
  EnvironmentResult result;
  std::unique_ptr<Environment> env(new Environment());
  env->spec_ = spec;
  std::string error;
  env->model_ = load_model(spec.model_path, error);
  if (!env->model_) {
    result.error = (spec.yaml_path.empty() ? std::string("task") : spec.yaml_path) + ": " + error;
    return result;
  }
  env->data_ = make_data(env->model_.get());
  error = env->resolve();
  if (!error.empty()) {
    result.error = (spec.yaml_path.empty() ? std::string("task") : spec.yaml_path) + ": " + error;
    return result;
  }
  env->reset(0);
  result.env = std::move(env);
  return result;
}

const Eigen::VectorXd& Environment::reset(std::uint64_t seed) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  seed_ = seed;
  rng_.seed(seed);
  mj_resetData(m, d);
  for (const auto& [address, value] : initial_qpos_)
    d->qpos[address] = value;
  for (const auto& [address, value] : initial_qvel_)
    d->qvel[address] = value;

  // uniform noise on hinge/slide positions (quaternions stay valid) and on all velocities
  if (spec_.qpos_noise > 0) {
    std::uniform_real_distribution<double> noise(-spec_.qpos_noise, spec_.qpos_noise);
    for (int address : scalar_joint_qpos_)
      d->qpos[address] += noise(rng_);
  }
  if (spec_.qvel_noise > 0) {
    std::uniform_real_distribution<double> noise(-spec_.qvel_noise, spec_.qvel_noise);
    for (int i = 0; i < m->nv; ++i)
      d->qvel[i] += noise(rng_);
  }

  // randomised targets (rejection sampling on the norm, bounded)
  double sample[16];
  for (const auto& target : target_terms_) {
    const std::size_t dim = target.low.size();
    for (int attempt = 0; attempt < 1000; ++attempt) {
      double norm2 = 0.0;
      for (std::size_t i = 0; i < dim && i < 16; ++i) {
        std::uniform_real_distribution<double> uniform(target.low[i], target.high[i]);
        sample[i] = uniform(rng_);
        norm2 += (sample[i] - target.center[i]) * (sample[i] - target.center[i]);
      }
      const double norm = std::sqrt(norm2);
      if (!target.use_norm || (norm >= target.norm_low && norm <= target.norm_high))
        break;
    }
    if (target.mocap_id >= 0) {
      for (std::size_t i = 0; i < 3; ++i)
        d->mocap_pos[3 * target.mocap_id + i] = sample[i];
    } else {
      for (std::size_t i = 0; i < dim; ++i)
        d->qpos[target.qpos_addresses[i]] = sample[i];
    }
  }

  applied_action_ = neutral_action_;
  action_to_ctrl(applied_action_, ctrl_);
  for (int i = 0; i < action_dim(); ++i)
    d->ctrl[actuator_ids_[i]] = ctrl_[i];
  mj_forward(m, d);

  step_count_ = 0;
  episode_return_ = 0.0;
  rejected_actions_ = 0;
  compute_observation(last_.observation);
  last_.reward = 0.0;
  last_.terminated = last_.truncated = last_.action_rejected = false;
  last_.reason = TerminationReason::kNone;
  reward_values_.setZero();
  return last_.observation;
}

void Environment::forward() {
  mj_forward(model_.get(), data_.get());
  compute_observation(last_.observation);
}

void Environment::action_to_ctrl(const Eigen::VectorXd& action, Eigen::VectorXd& ctrl) const {
  for (int i = 0; i < action_dim(); ++i) {
    if (spec_.normalized_actions) {
      const double a = std::clamp(action[i], -1.0, 1.0);
      ctrl[i] = ctrl_low_[i] + 0.5 * (a + 1.0) * (ctrl_high_[i] - ctrl_low_[i]);
    } else {
      ctrl[i] = std::clamp(action[i], ctrl_low_[i], ctrl_high_[i]);
    }
  }
}

void Environment::ctrl_to_action(const Eigen::VectorXd& ctrl, Eigen::VectorXd& action) const {
  for (int i = 0; i < action_dim(); ++i) {
    const double c = std::clamp(ctrl[i], ctrl_low_[i], ctrl_high_[i]);
    if (spec_.normalized_actions) {
      const double span = ctrl_high_[i] - ctrl_low_[i];
      action[i] = span > 0 ? 2.0 * (c - ctrl_low_[i]) / span - 1.0 : 0.0;
    } else {
      action[i] = c;
    }
  }
}

const StepResult& Environment::step(const Eigen::VectorXd& action) {
  if (last_.done()) {
    return last_;
  }
  const mjModel* m = model_.get();
  mjData* d = data_.get();

  // reject bad input, hold the previous safe action
  bool valid = action.size() == action_dim() && action.allFinite();
  last_.action_rejected = !valid;
  if (valid) {
    for (int i = 0; i < action_dim(); ++i) {
      applied_action_[i] = spec_.normalized_actions
                               ? std::clamp(action[i], -1.0, 1.0)
                               : std::clamp(action[i], ctrl_low_[i], ctrl_high_[i]);
    }
  } else {
    ++rejected_actions_;
  }
  action_to_ctrl(applied_action_, ctrl_);
  for (int i = 0; i < action_dim(); ++i)
    d->ctrl[actuator_ids_[i]] = ctrl_[i];

  for (auto& term : reward_terms_) {
    if (term.type == RewardType::kForwardVelocity)
      term.before = d->xpos[3 * term.id + term.axis];
  }
  const int warnings_before = warning_count();

  // physics: the state's position/velocity stages are current (mj_forward at reset, mj_step1
  // at the end of every control step), so the first substep only needs mj_step2; the last
  // mj_step1 makes kinematics and sensors match the new state at no extra cost. RK4 has no
  // split form: step fully and recompute the position/velocity stages.
  if (m->opt.integrator == mjINT_RK4) {
    for (int k = 0; k < spec_.frame_skip; ++k)
      mj_step(m, d);
    mj_step1(m, d);
  } else {
    mj_step2(m, d);
    for (int k = 1; k < spec_.frame_skip; ++k)
      mj_step(m, d);
    mj_step1(m, d);
  }
  ++step_count_;

  compute_observation(last_.observation);
  last_.reward = compute_reward();
  episode_return_ += last_.reward;

  // termination, most severe first
  last_.terminated = true;
  if (spec_.terminate_mujoco_warnings && warning_count() != warnings_before) {
    last_.reason = TerminationReason::kMujocoWarning;
  } else if (spec_.terminate_non_finite &&
             (!state_finite() || !last_.observation.allFinite() || !std::isfinite(last_.reward))) {
    last_.reason = TerminationReason::kNonFinite;
  } else if (!is_healthy()) {
    last_.reason = TerminationReason::kUnhealthy;
  } else {
    last_.terminated = false;
    last_.reason = TerminationReason::kNone;
  }
  last_.truncated = !last_.terminated && step_count_ >= spec_.max_episode_steps;
  if (last_.truncated)
    last_.reason = TerminationReason::kTruncated;
  return last_;
}

int Environment::warning_count() const {
  const mjData* d = data_.get();
  return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number +
         d->warning[mjWARN_BADQACC].number;
}

bool Environment::state_finite() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  for (int i = 0; i < m->nq; ++i) {
    if (!std::isfinite(d->qpos[i]))
      return false;
  }
  for (int i = 0; i < m->nv; ++i) {
    if (!std::isfinite(d->qvel[i]))
      return false;
  }
  return true;
}

bool Environment::is_healthy() const {
  const mjData* d = data_.get();
  for (const auto& term : healthy_terms_) {
    double value = 0.0;
    switch (term.kind) {
      case HealthySpec::Kind::kJointRange:
        value = d->qpos[term.address];
        break;
      case HealthySpec::Kind::kBodyHeight:
        value = d->xpos[3 * term.id + 2];
        break;
      case HealthySpec::Kind::kBodyAngle:
        value = std::acos(std::clamp(d->xmat[9 * term.id + 6 + term.axis], -1.0, 1.0));
        break;
    }
    if (!(value >= term.low && value <= term.high))
      return false;
  }
  return true;
}

void Environment::point_position(int kind, int id, double out[3]) const {
  const mjData* d = data_.get();
  const double* source = kind == kSite ? d->site_xpos + 3 * id : d->xpos + 3 * id;
  out[0] = source[0];
  out[1] = source[1];
  out[2] = source[2];
}

// Fills the observation vector term by term (no allocation).
void Environment::compute_observation(Eigen::VectorXd& out) const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  for (const auto& term : obs_terms_) {
    int k = term.offset;
    switch (term.type) {
      case ObservationType::kJointPos:
        for (int id : term.ids) {
          const int adr = m->jnt_qposadr[id];
          const int type = m->jnt_type[id];
          const int n = type == mjJNT_FREE ? 7 : (type == mjJNT_BALL ? 4 : 1);
          if (type == mjJNT_HINGE && term.cos_sin) {
            out[k++] = std::cos(d->qpos[adr]);
            out[k++] = std::sin(d->qpos[adr]);
          } else {
            for (int i = 0; i < n; ++i)
              out[k++] = d->qpos[adr + i];
          }
        }
        break;
      case ObservationType::kJointVel:
        for (int id : term.ids) {
          const int adr = m->jnt_dofadr[id];
          const int type = m->jnt_type[id];
          const int n = type == mjJNT_FREE ? 6 : (type == mjJNT_BALL ? 3 : 1);
          for (int i = 0; i < n; ++i)
            out[k++] = d->qvel[adr + i];
        }
        break;
      case ObservationType::kActuator:
        for (int id : term.ids) {
          const mjtNum* source = term.field == 0   ? d->ctrl
                                 : term.field == 1 ? d->actuator_force
                                 : term.field == 2 ? d->actuator_length
                                                   : d->actuator_velocity;
          out[k++] = source[id];
        }
        break;
      case ObservationType::kSensor:
        for (int id : term.ids) {
          for (int i = 0; i < m->sensor_dim[id]; ++i) {
            out[k++] = d->sensordata[m->sensor_adr[id] + i];
          }
        }
        break;
      case ObservationType::kBodyPos:
        for (int id : term.ids) {
          for (int i = 0; i < 3; ++i)
            out[k++] = d->xpos[3 * id + i];
        }
        break;
      case ObservationType::kBodyQuat:
        for (int id : term.ids) {
          for (int i = 0; i < 4; ++i)
            out[k++] = d->xquat[4 * id + i];
        }
        break;
      case ObservationType::kBodyLinVel:
      case ObservationType::kBodyAngVel:
        for (int id : term.ids) {
          mjtNum velocity[6];  // angular, linear (world frame, at the body origin)
          mj_objectVelocity(m, d, mjOBJ_BODY, id, velocity, 0);
          const int first = term.type == ObservationType::kBodyAngVel ? 0 : 3;
          for (int i = 0; i < 3; ++i)
            out[k++] = velocity[first + i];
        }
        break;
      case ObservationType::kSitePos:
        for (int id : term.ids) {
          for (int i = 0; i < 3; ++i)
            out[k++] = d->site_xpos[3 * id + i];
        }
        break;
      case ObservationType::kSiteQuat:
        for (int id : term.ids) {
          mjtNum quat[4];
          mju_mat2Quat(quat, d->site_xmat + 9 * id);
          for (int i = 0; i < 4; ++i)
            out[k++] = quat[i];
        }
        break;
      case ObservationType::kDifference: {
        double a[3], b[3];
        point_position(term.a_kind, term.a_id, a);
        point_position(term.b_kind, term.b_id, b);
        for (int i = 0; i < 3; ++i)
          out[k++] = a[i] - b[i];
        break;
      }
      case ObservationType::kLocalPosition: {
        double a[3], b[3];
        point_position(term.a_kind, term.a_id, a);
        point_position(term.b_kind, term.b_id, b);
        const mjtNum* rotation =
            term.b_kind == kSite ? d->site_xmat + 9 * term.b_id : d->xmat + 9 * term.b_id;
        // R^T (a - b): row-major xmat, column `axis` is the frame's axis in world coordinates
        for (const int axis : term.components) {
          double value = 0.0;
          for (int i = 0; i < 3; ++i)
            value += rotation[3 * i + axis] * (a[i] - b[i]);
          out[k++] = value;
        }
        break;
      }
      case ObservationType::kLocalVelocity:
        for (int id : term.ids) {
          mjtNum velocity[6];  // angular, linear (the body frame, at its origin: mjOBJ_XBODY)
          mj_objectVelocity(m, d, mjOBJ_XBODY, id, velocity, 1);
          for (const int component : term.components)
            out[k++] = component < 3 ? velocity[3 + component] : velocity[component - 3];
        }
        break;
      case ObservationType::kRangefinders: {
        // as a LaserScan carries the ranges (float32, no hit = +inf) and a data spec's sectors
        // reduce them (ingest::ObservationComposer): clamped to the limits, the minimum of each
        // sector
        const std::size_t rays = term.ids.size();
        const std::size_t count = term.sectors > 0 ? static_cast<std::size_t>(term.sectors) : rays;
        for (std::size_t s = 0; s < count; ++s) {
          double nearest = std::numeric_limits<double>::quiet_NaN();
          for (std::size_t r = s * rays / count; r < (s + 1) * rays / count; ++r) {
            const double raw = d->sensordata[m->sensor_adr[term.ids[r]]];
            const double range = raw < 0 ? std::numeric_limits<double>::infinity()
                                         : static_cast<double>(static_cast<float>(raw));
            const double clamped = std::clamp(range, term.range_min, term.range_max);
            if (!(clamped >= nearest))
              nearest = clamped;
          }
          out[k++] = nearest;
        }
        break;
      }
    }
    if (term.clip) {
      for (int i = term.offset; i < term.offset + term.size; ++i) {
        out[i] = std::clamp(out[i], term.clip_low, term.clip_high);
      }
    }
  }
}

// Weighted sum of the reward terms; also records each term's unweighted value.
double Environment::compute_reward() {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  double total = 0.0;
  for (std::size_t t = 0; t < reward_terms_.size(); ++t) {
    const auto& term = reward_terms_[t];
    double value = 0.0;
    switch (term.type) {
      case RewardType::kForwardVelocity:
        value = (d->xpos[3 * term.id + term.axis] - term.before) / control_period();
        break;
      case RewardType::kAlive:
        value = 1.0;
        break;
      case RewardType::kControlCost:
        value = applied_action_.squaredNorm();
        break;
      case RewardType::kDistance: {
        double a[3], b[3];
        point_position(term.a_kind, term.a_id, a);
        point_position(term.b_kind, term.b_id, b);
        value = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                          (a[2] - b[2]) * (a[2] - b[2]));
        break;
      }
      case RewardType::kUpright:
        value = d->xmat[9 * term.id + 6 + term.axis];
        break;
      case RewardType::kJointAngleCost: {
        const double q = d->qpos[m->jnt_qposadr[term.id]] - term.target;
        const double e = m->jnt_type[term.id] == mjJNT_HINGE ? wrap_angle(q) : q;
        value = e * e;
        break;
      }
      case RewardType::kJointVelocityCost: {
        const double v = d->qvel[m->jnt_dofadr[term.id]];
        value = v * v;
        break;
      }
    }
    reward_values_[static_cast<int>(t)] = value;
    total += term.weight * value;
  }
  return total;
}

double Environment::normalized_score(double episode_return) const {
  if (!has_reference_returns())
    return std::numeric_limits<double>::quiet_NaN();
  return 100.0 * (episode_return - *spec_.reference_random) /
         (*spec_.reference_expert - *spec_.reference_random);
}

bool Environment::has_reference_returns() const {
  return spec_.reference_expert.has_value() && spec_.reference_random.has_value();
}

double Environment::reference_expert() const {
  return spec_.reference_expert.value_or(std::numeric_limits<double>::quiet_NaN());
}

double Environment::reference_random() const {
  return spec_.reference_random.value_or(std::numeric_limits<double>::quiet_NaN());
}

Eigen::Vector3d Environment::body_position(int body) const {
  const double* p = data_->xpos + 3 * body;
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

Eigen::Quaterniond Environment::body_orientation(int body) const {
  const double* q = data_->xquat + 4 * body;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

Eigen::Vector3d Environment::geom_position(int geom) const {
  const double* p = data_->geom_xpos + 3 * geom;
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

Eigen::Quaterniond Environment::geom_orientation(int geom) const {
  mjtNum quat[4];
  mju_mat2Quat(quat, data_->geom_xmat + 9 * geom);
  return Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]);
}

void Environment::scalar_joint_state(double* position, double* velocity) const {
  const int n = static_cast<int>(scalar_joint_qpos_.size());
  for (int i = 0; i < n; ++i) {
    position[i] = data_->qpos[scalar_joint_qpos_[i]];
    velocity[i] = data_->qvel[scalar_joint_dof_[i]];
  }
}

}  // namespace adr_imitation::sim
