// Resolution of a task spec against its MuJoCo model: every name the task uses (joints,
// actuators, sensors, bodies, sites) becomes an id, every buffer gets its size, and the first
// unknown name ends it with an error naming the key ("observation[2].sites: unknown site 'tip'").
#include <limits>
#include <string>

#include "adr_imitation/sim/environment.h"
#include "environment_terms.h"

namespace adr_imitation::sim {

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
        case ObservationType::kLocalVelocity: {
          id = names.find(mjOBJ_BODY, name, "body", where + ".bodies");
          static const char* kComponents[] = {"vx", "vy", "vz", "wx", "wy", "wz"};
          for (const int component : ts.components)
            add_names(name, {std::string("local_") + kComponents[component]});
          break;
        }
        case ObservationType::kRangefinders:
          id = names.find(mjOBJ_SENSOR, name, "sensor", where + ".sensors");
          if (id >= 0 && m->sensor_type[id] != mjSENS_RANGEFINDER)
            error = where + ".sensors: sensor '" + name + "' is not a rangefinder";
          if (ts.sectors == 0)
            add_names(name, {"range"});
          break;
        case ObservationType::kDifference:
        case ObservationType::kLocalPosition:
          break;
      }
      if (!error.empty())
        return error;
      term.ids.push_back(id);
    }
    if (ts.type == ObservationType::kLocalVelocity)
      term.components = ts.components;
    if (ts.type == ObservationType::kRangefinders) {
      term.sectors = ts.sectors;
      // the limits as a LaserScan carries them (float32)
      term.range_min = static_cast<float>(ts.range_min);
      term.range_max = static_cast<float>(ts.range_max);
      for (int k = 0; k < ts.sectors; ++k)
        observation_names_.push_back("sector" + std::to_string(k) + ".range");
    }
    if (ts.type == ObservationType::kActuator) {
      term.field = ts.field == "ctrl" ? 0 : ts.field == "force" ? 1 : ts.field == "length" ? 2 : 3;
    }
    // the two-point terms: a - b in the world, or a in b's frame (the chosen axes)
    if (ts.type == ObservationType::kDifference || ts.type == ObservationType::kLocalPosition) {
      names.find_point(ts.a, where + ".a", term.a_kind, term.a_id);
      names.find_point(ts.b, where + ".b", term.b_kind, term.b_id);
      if (!error.empty())
        return error;
      const std::string a = ts.a.site.empty() ? ts.a.body : ts.a.site;
      const std::string b = ts.b.site.empty() ? ts.b.body : ts.b.site;
      if (ts.type == ObservationType::kDifference) {
        add_names(a + "-" + b, {"x", "y", "z"});
      } else {
        static const char* kAxes[] = {"x", "y", "z"};
        term.components = ts.axes;
        for (const int axis : ts.axes)
          add_names(a + "_in_" + b, {kAxes[axis]});
      }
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

}  // namespace adr_imitation::sim
