#include "adr_imitation/sim/environment.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace adr_imitation::sim {

namespace {
constexpr int kSite = 0;
constexpr int kBody = 1;

double wrap_angle(double angle) {
  angle = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (angle < 0)
    angle += 2.0 * M_PI;
  return angle - M_PI;
}
}  // namespace

// A resolved observation term: ids and the slice of the observation vector it fills.
struct Environment::ObsTerm {
  ObservationType type;
  std::vector<int> ids;
  bool cos_sin = false;
  int field = 0;  // actuator: 0 ctrl, 1 force, 2 length, 3 velocity
  bool clip = false;
  double clip_low = 0, clip_high = 0;
  int a_kind = 0, a_id = 0, b_kind = 0, b_id = 0;
  int offset = 0, size = 0;
};

struct Environment::RewardTerm {
  RewardType type;
  double weight = 1.0;
  int id = 0;  // body or joint id
  int axis = 0;
  double target = 0.0;
  int a_kind = 0, a_id = 0, b_kind = 0, b_id = 0;
  double before = 0.0;  // forward velocity: position at the start of the step
};

struct Environment::HealthyTerm {
  HealthySpec::Kind kind;
  int id = 0;
  int address = 0;  // qpos address for joints
  double low = 0, high = 0;
  int axis = 2;
};

struct Environment::TargetTerm {
  std::vector<int> qpos_addresses;  // joints, or
  int mocap_id = -1;                // mocap index
  std::vector<double> low, high, center;
  bool use_norm = false;
  double norm_low = 0, norm_high = 0;
};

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

// Finds names in the model and keeps the first failure ("observation[2].sites: unknown site
// 'tip'"), so that a step can look up many names and check once.
struct Environment::NameLookup {
  const mjModel* m = nullptr;
  std::string error;
  int find(int type, const std::string& name, const char* what, const std::string& where) {
    const int id = mj_name2id(m, type, name.c_str());
    if (id < 0 && error.empty())
      error = where + ": unknown " + what + " '" + name + "'";
    return id;
  }
  void find_point(const PointRef& point, const std::string& where, int& kind, int& id) {
    if (!point.site.empty()) {
      kind = kSite;
      id = find(mjOBJ_SITE, point.site, "site", where + ".site");
    } else {
      kind = kBody;
      id = find(mjOBJ_BODY, point.body, "body", where + ".body");
    }
  }
};

// Resolves every name in the spec against the model and sizes all buffers, in named steps;
// the first problem ends it.
std::string Environment::resolve() {
  NameLookup names;
  names.m = model_.get();
  for (auto step : {&Environment::resolve_observation, &Environment::resolve_actions,
                    &Environment::resolve_rewards, &Environment::resolve_health,
                    &Environment::resolve_initial_state, &Environment::resolve_targets,
                    &Environment::collect_scene}) {
    const std::string error = (this->*step)(names);
    if (!error.empty())
      return error;
  }
  last_.observation = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(observation_names_.size()));
  return "";
}

// The observation terms: ids of their joints, actuators, sensors, bodies and sites, and the
// name of every observation value.
std::string Environment::resolve_observation(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  int offset = 0;
  for (std::size_t t = 0; t < spec_.observation.size(); ++t) {
    const auto& ts = spec_.observation[t];
    const std::string where = "observation[" + std::to_string(t) + "]";
    ObsTerm term;
    term.type = ts.type;
    term.cos_sin = ts.cos_sin;
    if (ts.clip) {
      term.clip = true;
      term.clip_low = ts.clip->first;
      term.clip_high = ts.clip->second;
    }
    term.offset = offset;
    auto add_names = [&](const std::string& name, const std::vector<std::string>& suffixes) {
      for (const auto& suffix : suffixes)
        observation_names_.push_back(name + "." + suffix);
    };
    for (const auto& name : ts.names) {
      int id = -1;
      switch (ts.type) {
        case ObservationType::kJointPos: {
          id = names.find(mjOBJ_JOINT, name, "joint", where + ".joints");
          if (id < 0)
            break;
          const int type = m->jnt_type[id];
          if (type == mjJNT_FREE) {
            add_names(name, {"x", "y", "z", "qw", "qx", "qy", "qz"});
          } else if (type == mjJNT_BALL) {
            add_names(name, {"qw", "qx", "qy", "qz"});
          } else if (type == mjJNT_HINGE && ts.cos_sin) {
            add_names(name, {"cos", "sin"});
          } else {
            add_names(name, {"pos"});
          }
          break;
        }
        case ObservationType::kJointVel: {
          id = names.find(mjOBJ_JOINT, name, "joint", where + ".joints");
          if (id < 0)
            break;
          const int type = m->jnt_type[id];
          if (type == mjJNT_FREE) {
            add_names(name, {"vx", "vy", "vz", "wx", "wy", "wz"});
          } else if (type == mjJNT_BALL) {
            add_names(name, {"wx", "wy", "wz"});
          } else {
            add_names(name, {"vel"});
          }
          break;
        }
        case ObservationType::kActuator:
          id = names.find(mjOBJ_ACTUATOR, name, "actuator", where + ".actuators");
          add_names(name, {ts.field});
          break;
        case ObservationType::kSensor: {
          id = names.find(mjOBJ_SENSOR, name, "sensor", where + ".sensors");
          if (id < 0)
            break;
          for (int i = 0; i < m->sensor_dim[id]; ++i)
            add_names(name, {std::to_string(i)});
          break;
        }
        case ObservationType::kBodyPos:
          id = names.find(mjOBJ_BODY, name, "body", where + ".bodies");
          add_names(name, {"x", "y", "z"});
          break;
        case ObservationType::kBodyQuat:
          id = names.find(mjOBJ_BODY, name, "body", where + ".bodies");
          add_names(name, {"qw", "qx", "qy", "qz"});
          break;
        case ObservationType::kBodyLinVel:
          id = names.find(mjOBJ_BODY, name, "body", where + ".bodies");
          add_names(name, {"vx", "vy", "vz"});
          break;
        case ObservationType::kBodyAngVel:
          id = names.find(mjOBJ_BODY, name, "body", where + ".bodies");
          add_names(name, {"wx", "wy", "wz"});
          break;
        case ObservationType::kSitePos:
          id = names.find(mjOBJ_SITE, name, "site", where + ".sites");
          add_names(name, {"x", "y", "z"});
          break;
        case ObservationType::kSiteQuat:
          id = names.find(mjOBJ_SITE, name, "site", where + ".sites");
          add_names(name, {"qw", "qx", "qy", "qz"});
          break;
        case ObservationType::kDifference:
          break;
      }
      if (!error.empty())
        return error;
      term.ids.push_back(id);
    }
    if (ts.type == ObservationType::kActuator) {
      term.field = ts.field == "ctrl" ? 0 : ts.field == "force" ? 1 : ts.field == "length" ? 2 : 3;
    }
    if (ts.type == ObservationType::kDifference) {
      names.find_point(ts.a, where + ".a", term.a_kind, term.a_id);
      names.find_point(ts.b, where + ".b", term.b_kind, term.b_id);
      if (!error.empty())
        return error;
      const std::string a = ts.a.site.empty() ? ts.a.body : ts.a.site;
      const std::string b = ts.b.site.empty() ? ts.b.body : ts.b.site;
      add_names(a + "-" + b, {"x", "y", "z"});
    }
    term.size = static_cast<int>(observation_names_.size()) - offset;
    offset += term.size;
    obs_terms_.push_back(term);
  }
  return error;
}

// The action mapping: the actuators driven, in order, and their control ranges.
std::string Environment::resolve_actions(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  if (spec_.actuators.empty()) {
    for (int i = 0; i < m->nu; ++i) {
      actuator_ids_.push_back(i);
      const char* name = mj_id2name(m, mjOBJ_ACTUATOR, i);
      action_names_.push_back(name ? name : "actuator" + std::to_string(i));
    }
  } else {
    for (const auto& name : spec_.actuators) {
      const int id = names.find(mjOBJ_ACTUATOR, name, "actuator", "action.actuators");
      if (id < 0)
        return error;
      actuator_ids_.push_back(id);
      action_names_.push_back(name);
    }
  }
  if (actuator_ids_.empty()) {
    return "action: the model has no actuators";
  }
  const int nu = static_cast<int>(actuator_ids_.size());
  ctrl_low_.resize(nu);
  ctrl_high_.resize(nu);
  for (int i = 0; i < nu; ++i) {
    const int id = actuator_ids_[i];
    if (m->actuator_ctrllimited[id]) {
      ctrl_low_[i] = m->actuator_ctrlrange[2 * id];
      ctrl_high_[i] = m->actuator_ctrlrange[2 * id + 1];
    } else {
      if (spec_.normalized_actions) {
        return "action: actuator '" + action_names_[i] +
               "' has no ctrlrange; normalized actions need one (or use scaling: raw)";
      }
      ctrl_low_[i] = -std::numeric_limits<double>::infinity();
      ctrl_high_[i] = std::numeric_limits<double>::infinity();
    }
  }
  ctrl_ = Eigen::VectorXd::Zero(nu);
  neutral_action_.resize(nu);
  ctrl_to_action(Eigen::VectorXd::Zero(nu).cwiseMax(ctrl_low_).cwiseMin(ctrl_high_),
                 neutral_action_);
  applied_action_ = neutral_action_;
  return error;
}

// The reward terms and what they read.
std::string Environment::resolve_rewards(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  for (std::size_t t = 0; t < spec_.reward.size(); ++t) {
    const auto& rs = spec_.reward[t];
    const std::string where = "reward[" + std::to_string(t) + "]";
    RewardTerm term;
    term.type = rs.type;
    term.weight = rs.weight;
    term.axis = rs.axis;
    term.target = rs.target;
    switch (rs.type) {
      case RewardType::kForwardVelocity:
      case RewardType::kUpright:
        term.id = names.find(mjOBJ_BODY, rs.body, "body", where + ".body");
        break;
      case RewardType::kJointAngleCost:
      case RewardType::kJointVelocityCost:
        term.id = names.find(mjOBJ_JOINT, rs.joint, "joint", where + ".joint");
        if (term.id >= 0 && m->jnt_type[term.id] != mjJNT_HINGE &&
            m->jnt_type[term.id] != mjJNT_SLIDE && error.empty()) {
          error = where + ".joint: joint '" + rs.joint + "' is not a hinge or slide joint";
        }
        break;
      case RewardType::kDistance:
        names.find_point(rs.a, where + ".a", term.a_kind, term.a_id);
        names.find_point(rs.b, where + ".b", term.b_kind, term.b_id);
        break;
      default:
        break;
    }
    if (!error.empty())
      return error;
    reward_terms_.push_back(term);
  }
  reward_values_ = Eigen::VectorXd::Zero(static_cast<int>(reward_terms_.size()));
  return error;
}

// The healthy conditions (termination when one fails).
std::string Environment::resolve_health(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  for (std::size_t t = 0; t < spec_.healthy.size(); ++t) {
    const auto& hs = spec_.healthy[t];
    const std::string where = "termination.healthy[" + std::to_string(t) + "]";
    HealthyTerm term;
    term.kind = hs.kind;
    term.low = hs.low;
    term.high = hs.high;
    term.axis = hs.axis;
    if (hs.kind == HealthySpec::Kind::kJointRange) {
      term.id = names.find(mjOBJ_JOINT, hs.name, "joint", where + ".joint");
      if (term.id >= 0 && m->jnt_type[term.id] != mjJNT_HINGE &&
          m->jnt_type[term.id] != mjJNT_SLIDE && error.empty()) {
        error = where + ".joint: joint '" + hs.name + "' is not a hinge or slide joint";
      }
      if (error.empty())
        term.address = m->jnt_qposadr[term.id];
    } else {
      term.id = names.find(mjOBJ_BODY, hs.name, "body", where + ".body");
    }
    if (!error.empty())
      return error;
    healthy_terms_.push_back(term);
  }
  return error;
}

// The initial state by joint name.
std::string Environment::resolve_initial_state(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  auto resolve_initial = [&](const std::vector<std::pair<std::string, double>>& values,
                             const std::string& where, bool velocity,
                             std::vector<std::pair<int, double>>& out) {
    for (const auto& [name, value] : values) {
      const int id = names.find(mjOBJ_JOINT, name, "joint", where);
      if (id < 0)
        return;
      if (m->jnt_type[id] != mjJNT_HINGE && m->jnt_type[id] != mjJNT_SLIDE) {
        error = where + ": joint '" + name + "' is not a hinge or slide joint";
        return;
      }
      out.emplace_back(velocity ? m->jnt_dofadr[id] : m->jnt_qposadr[id], value);
    }
  };
  resolve_initial(spec_.initial_qpos, "reset.initial_qpos", false, initial_qpos_);
  resolve_initial(spec_.initial_qvel, "reset.initial_qvel", true, initial_qvel_);
  if (!error.empty())
    return error;
  return error;
}

// The randomised targets (mocap bodies or joints set at every reset).
std::string Environment::resolve_targets(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  for (std::size_t t = 0; t < spec_.targets.size(); ++t) {
    const auto& ts = spec_.targets[t];
    const std::string where = "reset.targets[" + std::to_string(t) + "]";
    TargetTerm term;
    if (!ts.mocap_body.empty()) {
      const int body = names.find(mjOBJ_BODY, ts.mocap_body, "body", where + ".mocap_body");
      if (body < 0)
        return error;
      term.mocap_id = m->body_mocapid[body];
      if (term.mocap_id < 0) {
        return where + ".mocap_body: body '" + ts.mocap_body + "' is not a mocap body";
      }
    } else {
      for (const auto& name : ts.joints) {
        const int id = names.find(mjOBJ_JOINT, name, "joint", where + ".joints");
        if (id < 0)
          return error;
        if (m->jnt_type[id] != mjJNT_HINGE && m->jnt_type[id] != mjJNT_SLIDE) {
          return where + ".joints: joint '" + name + "' is not a hinge or slide joint";
        }
        term.qpos_addresses.push_back(m->jnt_qposadr[id]);
      }
    }
    term.low = ts.low;
    term.high = ts.high;
    term.center = ts.center;
    if (ts.norm_range) {
      term.use_norm = true;
      term.norm_low = ts.norm_range->first;
      term.norm_high = ts.norm_range->second;
    }
    target_terms_.push_back(term);
  }
  return error;
}

// Bodies, geoms and scalar joints, for tf, markers and joint states.
std::string Environment::collect_scene(NameLookup& names) {
  const mjModel* m = model_.get();
  std::string& error = names.error;
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    body_names_.push_back(name && *name ? name : "body" + std::to_string(b));
  }
  for (int g = 0; g < m->ngeom; ++g) {
    GeomInfo info;
    info.body = m->geom_bodyid[g];
    info.type = m->geom_type[g];
    info.size =
        Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
    const float* rgba = m->geom_rgba + 4 * g;
    if (m->geom_matid[g] >= 0)
      rgba = m->mat_rgba + 4 * m->geom_matid[g];
    info.rgba = Eigen::Vector4f(rgba[0], rgba[1], rgba[2], rgba[3]);
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    info.name = name ? name : "";
    geoms_.push_back(info);
  }
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_SLIDE) {
      const char* name = mj_id2name(m, mjOBJ_JOINT, j);
      scalar_joint_names_.push_back(name ? name : "joint" + std::to_string(j));
      scalar_joint_qpos_.push_back(m->jnt_qposadr[j]);
      scalar_joint_dof_.push_back(m->jnt_dofadr[j]);
    }
  }
  return error;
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
