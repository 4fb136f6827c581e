// The environment's resolved terms (private to src/sim): what environment_resolve.cpp builds
// from a TaskSpec and a model, and environment.cpp reads at every step.
#pragma once

#include <vector>

#include "adr_imitation/sim/environment.h"

namespace adr_imitation::sim {

// kinds of a point reference (PointRef): a site or a body
constexpr int kSite = 0;
constexpr int kBody = 1;

// A resolved observation term: ids and the slice of the observation vector it fills.
struct Environment::ObsTerm {
  ObservationType type;
  std::vector<int> ids;
  bool cos_sin = false;
  int field = 0;  // actuator: 0 ctrl, 1 force, 2 length, 3 velocity
  bool clip = false;
  double clip_low = 0, clip_high = 0;
  int a_kind = 0, a_id = 0, b_kind = 0, b_id = 0;
  std::vector<int> components;  // local_velocity: components; local_position: axes
  int sectors = 0;              // rangefinders
  double range_min = 0, range_max = 0;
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

}  // namespace adr_imitation::sim
