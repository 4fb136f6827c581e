// Environment: every observation/reward/termination term against hand-computed values on a small
// model, the action mapping and rejection, reset noise and seeds, every YAML error case, a
// MuJoCo sample model, and "step() allocates nothing".
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../common/allocation_counter.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/environment.h"
#include "adr_imitation/sim/rollout.h"

namespace adr_imitation::sim {
namespace {

// a cart (slide x) carrying an arm (hinge about y), no gravity: constant velocities
constexpr const char* kModel = R"(
<mujoco model="terms">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" gravity="0 0 0"/>
  <worldbody>
    <body name="cart" pos="0 0 1">
      <joint name="slide" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.1 0.1 0.1" mass="1" contype="0" conaffinity="0"/>
      <body name="arm" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 1" size="0.05" mass="1" contype="0" conaffinity="0"/>
        <site name="tip" pos="0 0 1"/>
      </body>
    </body>
    <body name="goal" mocap="true" pos="1 0 2"><site name="goal_site"/></body>
    <body name="fixed" pos="0 3 0"><geom type="sphere" size="0.1" contype="0" conaffinity="0"/></body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slide" ctrlrange="-4 2"/>
    <motor name="twist" joint="hinge" gear="2" ctrlrange="-1 1"/>
    <motor name="free_motor" joint="hinge"/>
  </actuator>
  <sensor><jointpos name="hinge_sensor" joint="hinge"/></sensor>
</mujoco>
)";

constexpr const char* kTask = R"(
name: terms
model: model.xml
frame_skip: 2
max_episode_steps: 3
observation:
  - {type: joint_pos, joints: [slide]}
  - {type: joint_pos, joints: [hinge], cos_sin: true}
  - {type: joint_vel, joints: [slide, hinge]}
  - {type: joint_vel, joints: [slide], clip: [-1, 1]}
  - {type: sensor, sensors: [hinge_sensor]}
  - {type: body_pos, bodies: [arm]}
  - {type: body_quat, bodies: [arm]}
  - {type: body_linvel, bodies: [cart]}
  - {type: site_pos, sites: [tip]}
  - {type: difference, a: {site: tip}, b: {site: goal_site}}
  - {type: actuator, actuators: [push], field: ctrl}
action: {actuators: [push, twist]}
reward:
  - {type: forward_velocity, body: cart, axis: x, weight: 2.0}
  - {type: alive, weight: 0.5}
  - {type: control_cost, weight: -1.0}
  - {type: distance, a: {site: tip}, b: {site: goal_site}, weight: -1.0}
  - {type: upright, body: arm, axis: z, weight: 3.0}
  - {type: joint_angle_cost, joint: hinge, target: -5.933185307179586, weight: -10.0}
  - {type: joint_velocity_cost, joint: slide, weight: -0.25}
termination:
  healthy:
    - {joint: slide, range: [-1, 0.55]}
reset:
  initial_qpos: {slide: 0.5, hinge: 0.3}
  initial_qvel: {slide: 2.0}
)";

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/adr_sim_test_XXXXXX";
    path_ = mkdtemp(pattern);
    write("model.xml", kModel);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string file = path_ + "/" + name;
    std::ofstream(file) << text;
    return file;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Environment from task text (origin "task.yaml" in errors), or the error message.
EnvironmentResult from_text(const TempDir& dir, const std::string& text) {
  const auto parsed = parse_task_spec_string(text, "task.yaml", dir.path());
  if (!parsed.ok()) {
    EnvironmentResult result;
    result.error = parsed.error;
    return result;
  }
  return Environment::create(*parsed.spec);
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos)
    ADD_FAILURE() << "test bug: '" << from << "' not in text";
  return text.replace(at, from.size(), to);
}

TEST(SimEnvironment, ObservationTermsMatchHandComputedValues) {
  TempDir dir;
  auto loaded = Environment::load(dir.write("task.yaml", kTask));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  const Eigen::VectorXd& obs = env.reset(0);
  const double q = 0.3;
  // slide, cos, sin, vel slide, vel hinge, clipped vel, sensor, arm pos(3), arm quat(4),
  // cart linvel(3), tip(3), tip-goal(3), push ctrl
  ASSERT_EQ(env.observation_dim(), 1 + 2 + 2 + 1 + 1 + 3 + 4 + 3 + 3 + 3 + 1);
  const double expected[] = {0.5,
                             std::cos(q),
                             std::sin(q),
                             2.0,
                             0.0,
                             1.0,
                             q,
                             0.5,
                             0.0,
                             1.0,
                             std::cos(q / 2),
                             0.0,
                             std::sin(q / 2),
                             0.0,
                             2.0,
                             0.0,
                             0.0,
                             0.5 + std::sin(q),
                             0.0,
                             1.0 + std::cos(q),
                             0.5 + std::sin(q) - 1.0,
                             0.0,
                             1.0 + std::cos(q) - 2.0,
                             0.0};
  for (int i = 0; i < env.observation_dim(); ++i) {
    EXPECT_NEAR(obs[i], expected[i], 1e-12)
        << "entry " << i << " (" << env.observation_names()[i] << ")";
  }
  EXPECT_EQ(env.observation_names()[1], "hinge.cos");
  EXPECT_EQ(env.observation_names()[20], "tip-goal_site.x");
  EXPECT_EQ(env.action_dim(), 2);
}

TEST(SimEnvironment, RewardTermsMatchHandComputedValues) {
  TempDir dir;
  auto loaded = Environment::load(dir.write("task.yaml", kTask));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  env.reset(0);
  // the neutral action: push ctrl 0 in [-4, 2] -> 1/3; twist 0
  Eigen::VectorXd action(2);
  action << 1.0 / 3.0, 0.0;
  const StepResult& result = env.step(action);
  const double q = 0.3, x = 0.5 + 2.0 * 0.02;  // constant velocity 2 over 2 x 0.01 s
  const Eigen::Vector3d tip(x + std::sin(q), 0.0, 1.0 + std::cos(q)), goal(1, 0, 2);
  const double values[] = {2.0, 1.0, 1.0 / 9.0, (tip - goal).norm(), std::cos(q), 0.05 * 0.05, 4.0};
  const double weights[] = {2.0, 0.5, -1.0, -1.0, 3.0, -10.0, -0.25};
  double total = 0.0;
  ASSERT_EQ(env.reward_term_values().size(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(env.reward_term_values()[i], values[i], 1e-9) << "reward term " << i;
    total += weights[i] * values[i];
  }
  EXPECT_NEAR(result.reward, total, 1e-9);
  EXPECT_NEAR(env.episode_return(), total, 1e-9);
  EXPECT_FALSE(result.done());
  EXPECT_EQ(env.episode_step(), 1);
  EXPECT_DOUBLE_EQ(env.episode_time(), 0.02);
}

TEST(SimEnvironment, HealthyJointRangeTerminates) {
  TempDir dir;
  auto loaded = Environment::load(dir.write("task.yaml", kTask));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  env.reset(0);
  Eigen::VectorXd action(2);
  action << 1.0 / 3.0, 0.0;
  EXPECT_FALSE(env.step(action).done());        // x = 0.54 <= 0.55
  const StepResult& second = env.step(action);  // x = 0.58
  EXPECT_TRUE(second.terminated);
  EXPECT_FALSE(second.truncated);
  EXPECT_EQ(second.reason, TerminationReason::kUnhealthy);
  EXPECT_STREQ(termination_reason_name(second.reason), "unhealthy");
  // stepping a finished episode does nothing
  env.step(action);
  EXPECT_EQ(env.episode_step(), 2);
}

TEST(SimEnvironment, BodyHeightAndAngleConditions) {
  TempDir dir;
  std::string task = replace(kTask, "    - {joint: slide, range: [-1, 0.55]}",
                             "    - {body: cart, height: [0.5, 1.5]}\n"
                             "    - {body: arm, angle: [0.0, 0.25]}");
  auto loaded = from_text(dir, task);
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  loaded.env->reset(0);
  // arm tilt is 0.3 rad > 0.25: unhealthy at once
  EXPECT_EQ(loaded.env->step(Eigen::VectorXd::Zero(2)).reason, TerminationReason::kUnhealthy);

  task = replace(kTask, "    - {joint: slide, range: [-1, 0.55]}",
                 "    - {body: cart, height: [0.5, 1.5]}\n"
                 "    - {body: arm, angle: [0.0, 0.35]}");
  loaded = from_text(dir, task);
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  loaded.env->reset(0);
  Eigen::VectorXd action(2);
  action << 1.0 / 3.0, 0.0;
  EXPECT_FALSE(loaded.env->step(action).done());
  EXPECT_FALSE(loaded.env->step(action).done());
  const StepResult& third = loaded.env->step(action);
  EXPECT_TRUE(third.truncated);
  EXPECT_FALSE(third.terminated);
  EXPECT_EQ(third.reason, TerminationReason::kTruncated);
}

TEST(SimEnvironment, MujocoWarningAndNonFiniteTerminate) {
  TempDir dir;
  auto loaded = Environment::load(dir.write("task.yaml", kTask));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  env.reset(0);
  env.mutable_data()->qvel[1] = 1e11;  // beyond mjMAXVAL: MuJoCo's bad-qvel warning
  env.forward();
  EXPECT_EQ(env.step(Eigen::VectorXd::Zero(2)).reason, TerminationReason::kMujocoWarning);
  EXPECT_STREQ(termination_reason_name(TerminationReason::kMujocoWarning), "mujoco_warning");

  env.reset(1);
  env.mutable_data()->mocap_pos[0] = std::nan("");  // not checked by MuJoCo
  env.forward();
  EXPECT_EQ(env.step(Eigen::VectorXd::Zero(2)).reason, TerminationReason::kNonFinite);
}

TEST(SimEnvironment, ActionMappingAndRejection) {
  TempDir dir;
  auto loaded = Environment::load(dir.write("task.yaml", kTask));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  Eigen::VectorXd ctrl(2), action(2), back(2);
  action << -1.0, 1.0;
  env.action_to_ctrl(action, ctrl);
  EXPECT_DOUBLE_EQ(ctrl[0], -4.0);
  EXPECT_DOUBLE_EQ(ctrl[1], 1.0);
  action << 0.0, 5.0;  // clipped to 1
  env.action_to_ctrl(action, ctrl);
  EXPECT_DOUBLE_EQ(ctrl[0], -1.0);
  EXPECT_DOUBLE_EQ(ctrl[1], 1.0);
  env.ctrl_to_action(ctrl, back);
  EXPECT_DOUBLE_EQ(back[0], 0.0);
  EXPECT_DOUBLE_EQ(back[1], 1.0);

  env.reset(0);
  action << 1.0, 0.5;
  env.step(action);
  EXPECT_DOUBLE_EQ(env.data()->ctrl[0], 2.0);
  EXPECT_DOUBLE_EQ(env.data()->ctrl[1], 0.5);
  // NaN and wrong size: rejected, previous action held, counted
  Eigen::VectorXd bad(2);
  bad << std::nan(""), 0.0;
  EXPECT_TRUE(env.step(bad).action_rejected);
  EXPECT_DOUBLE_EQ(env.data()->ctrl[0], 2.0);
  EXPECT_DOUBLE_EQ(env.data()->ctrl[1], 0.5);
  EXPECT_EQ(env.rejected_actions(), 1);
  env.reset(0);
  EXPECT_EQ(env.rejected_actions(), 0);
  EXPECT_TRUE(env.step(Eigen::VectorXd::Zero(3)).action_rejected);
  EXPECT_NEAR(env.data()->ctrl[0], 0.0, 1e-15);  // the neutral (zero ctrl) action is held
  Eigen::VectorXd inf(2);
  inf << 0.0, std::numeric_limits<double>::infinity();
  EXPECT_TRUE(env.step(inf).action_rejected);
  EXPECT_EQ(env.rejected_actions(), 2);

  // raw scaling: ctrl clipped to ctrlrange
  auto raw = from_text(dir, replace(kTask, "action: {actuators: [push, twist]}",
                                    "action: {actuators: [push, twist], scaling: raw}"));
  ASSERT_TRUE(raw.ok()) << raw.error;
  raw.env->reset(0);
  action << -7.0, 0.25;
  raw.env->step(action);
  EXPECT_DOUBLE_EQ(raw.env->data()->ctrl[0], -4.0);
  EXPECT_DOUBLE_EQ(raw.env->data()->ctrl[1], 0.25);
}

TEST(SimEnvironment, ResetNoiseAndTargetsAreSeeded) {
  TempDir dir;
  std::string task = replace(kTask, "  initial_qvel: {slide: 2.0}",
                             "  initial_qvel: {slide: 2.0}\n"
                             "  qpos_noise: 0.1\n"
                             "  qvel_noise: 0.2\n"
                             "  targets:\n"
                             "    - {mocap_body: goal, low: [-1, 0, 1], high: [1, 0, 3], "
                             "norm_range: [1.5, 2.0], center: [0, 0, 0]}");
  auto loaded = from_text(dir, task);
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  const Eigen::VectorXd first = env.reset(5);
  const Eigen::Vector3d goal = env.body_position(3);
  EXPECT_EQ(env.body_name(3), "goal");
  EXPECT_EQ(env.reset(5), first);  // bit-identical
  EXPECT_NE(env.reset(6), first);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    env.reset(seed);
    EXPECT_LE(std::abs(env.data()->qpos[0] - 0.5), 0.1);
    EXPECT_LE(std::abs(env.data()->qpos[1] - 0.3), 0.1);
    EXPECT_LE(std::abs(env.data()->qvel[0] - 2.0), 0.2);
    const Eigen::Vector3d target = env.body_position(3);
    EXPECT_GE(target.norm(), 1.5);
    EXPECT_LE(target.norm(), 2.0);
    EXPECT_GE(target.z(), 1.0);
  }
  env.reset(5);
  EXPECT_EQ(env.body_position(3), goal);

  // randomised target into joints
  auto joints = from_text(dir, replace(kTask, "  initial_qvel: {slide: 2.0}",
                                       "  targets: [{joints: [hinge], low: [1.0], high: [1.25]}]"));
  ASSERT_TRUE(joints.ok()) << joints.error;
  joints.env->reset(3);
  EXPECT_GE(joints.env->data()->qpos[1], 1.0);
  EXPECT_LE(joints.env->data()->qpos[1], 1.25);
}

TEST(SimEnvironment, NormalizedScoreAndReferences) {
  TempDir dir;
  auto loaded =
      from_text(dir, std::string(kTask) + "reference_returns: {expert: 110, random: 10}\n");
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  EXPECT_DOUBLE_EQ(loaded.env->normalized_score(60.0), 50.0);
  EXPECT_DOUBLE_EQ(loaded.env->reference_expert(), 110.0);
  auto none = from_text(dir, kTask);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(std::isnan(none.env->normalized_score(1.0)));
}

TEST(SimEnvironment, BodiesGeomsAndJointsForRos) {
  TempDir dir;
  auto loaded = Environment::load(dir.write("task.yaml", kTask));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  env.reset(0);
  ASSERT_EQ(env.num_bodies(), 5);
  EXPECT_EQ(env.body_name(0), "world");
  EXPECT_EQ(env.body_name(2), "arm");
  EXPECT_EQ(env.body_parent(2), 1);
  EXPECT_NEAR(env.body_position(2).x(), 0.5, 1e-12);
  EXPECT_NEAR(env.body_orientation(2).y(), std::sin(0.15), 1e-12);
  ASSERT_EQ(env.geoms().size(), 3u);
  EXPECT_EQ(env.geoms()[1].type, mjGEOM_CAPSULE);
  EXPECT_EQ(env.geoms()[1].body, 2);
  // capsule centre: half way along the rotated arm
  EXPECT_NEAR(env.geom_position(1).x(), 0.5 + 0.5 * std::sin(0.3), 1e-12);
  ASSERT_EQ(env.scalar_joint_names().size(), 2u);
  Eigen::VectorXd position(2), velocity(2);
  env.scalar_joint_state(position.data(), velocity.data());
  EXPECT_DOUBLE_EQ(position[1], 0.3);
  EXPECT_DOUBLE_EQ(velocity[0], 2.0);
}

struct ErrorCase {
  std::string from, to, message;
};

TEST(SimEnvironment, EveryYamlErrorIsNamed) {
  TempDir dir;
  const std::vector<ErrorCase> cases = {
      {"joints: [slide]}", "joints: [slid]}",
       "task.yaml: observation[0].joints: unknown joint 'slid'"},
      {"sensors: [hinge_sensor]", "sensors: [hinge_sensr]",
       "task.yaml: observation[4].sensors: unknown sensor 'hinge_sensr'"},
      {"sites: [tip]", "sites: [top]", "task.yaml: observation[8].sites: unknown site 'top'"},
      {"bodies: [arm]}", "bodies: [leg]}", "task.yaml: observation[5].bodies: unknown body 'leg'"},
      {"b: {site: goal_site}}\n  - {type: actuator", "b: {site: gole}}\n  - {type: actuator",
       "task.yaml: observation[9].b.site: unknown site 'gole'"},
      {"actuators: [push], field: ctrl", "actuators: [pull], field: ctrl",
       "task.yaml: observation[10].actuators: unknown actuator 'pull'"},
      {"field: ctrl", "field: torque",
       "task.yaml: observation[10].field: unknown actuator field 'torque' (allowed: ctrl, "
       "force, length, velocity)"},
      {"action: {actuators: [push, twist]}", "action: {actuators: [push, twirl]}",
       "task.yaml: action.actuators: unknown actuator 'twirl'"},
      {"action: {actuators: [push, twist]}", "action: {actuators: [push, free_motor]}",
       "task.yaml: action: actuator 'free_motor' has no ctrlrange; normalized actions need one "
       "(or use scaling: raw)"},
      {"action: {actuators: [push, twist]}", "action: {actuators: [push], scaling: linear}",
       "task.yaml: action.scaling: unknown scaling 'linear' (allowed: normalized, raw)"},
      {"{type: alive, weight: 0.5}", "{type: alive, wieght: 0.5}",
       "task.yaml: reward[1]: unknown key 'wieght' (allowed: type, weight)"},
      {"{type: alive, weight: 0.5}", "{type: alive, weight: heavy}",
       "task.yaml: reward[1].weight: expected a number"},
      {"{type: alive, weight: 0.5}", "{type: survive}",
       "task.yaml: reward[1].type: unknown reward type 'survive' (allowed: alive, "
       "control_cost, distance, forward_velocity, joint_angle_cost, joint_velocity_cost, "
       "upright)"},
      {"forward_velocity, body: cart", "forward_velocity, body: kart",
       "task.yaml: reward[0].body: unknown body 'kart'"},
      {"axis: x, weight: 2.0", "axis: w, weight: 2.0",
       "task.yaml: reward[0].axis: unknown axis 'w' (allowed: x, y, z)"},
      {"joint_velocity_cost, joint: slide", "joint_velocity_cost, joint: slider",
       "task.yaml: reward[6].joint: unknown joint 'slider'"},
      {"{type: distance, a: {site: tip}", "{type: distance, a: {site: tip, body: arm}",
       "task.yaml: reward[3].a: give exactly one of 'site' or 'body'"},
      {"{type: joint_pos, joints: [slide]}", "{type: joint_angle, joints: [slide]}",
       "task.yaml: observation[0].type: unknown observation type 'joint_angle' (allowed: "
       "actuator, body_angvel, body_linvel, body_pos, body_quat, difference, joint_pos, "
       "joint_vel, local_position, local_velocity, rangefinders, sensor, site_pos, site_quat)"},
      {"{type: joint_vel, joints: [slide], clip: [-1, 1]}",
       "{type: joint_vel, joints: [slide], clip: [1, -1]}",
       "task.yaml: observation[3].clip: low > high"},
      {"{joint: slide, range: [-1, 0.55]}", "{joint: slyde, range: [-1, 0.55]}",
       "task.yaml: termination.healthy[0].joint: unknown joint 'slyde'"},
      {"{joint: slide, range: [-1, 0.55]}", "{body: cart}",
       "task.yaml: termination.healthy[0]: a body condition takes exactly one of 'height' or "
       "'angle'"},
      {"initial_qpos: {slide: 0.5, hinge: 0.3}", "initial_qpos: {slide: 0.5, hing: 0.3}",
       "task.yaml: reset.initial_qpos: unknown joint 'hing'"},
      {"initial_qvel: {slide: 2.0}", "initial_qvel: {slide: 2.0}\n  qpos_noise: -1",
       "task.yaml: reset.qpos_noise: must be >= 0"},
      {"initial_qvel: {slide: 2.0}",
       "initial_qvel: {slide: 2.0}\n  targets: [{mocap_body: cart, low: [0,0,0], high: [1,1,1]}]",
       "task.yaml: reset.targets[0].mocap_body: body 'cart' is not a mocap body"},
      {"initial_qvel: {slide: 2.0}",
       "initial_qvel: {slide: 2.0}\n  targets: [{mocap_body: goal, low: [0,0], high: [1,1]}]",
       "task.yaml: reset.targets[0]: 'low' and 'high' need 3 values"},
      {"frame_skip: 2", "frame_skip: 0", "task.yaml: frame_skip: must be >= 1"},
      {"frame_skip: 2", "frame_skip: two", "task.yaml: frame_skip: expected an integer"},
      {"max_episode_steps: 3", "max_episode_step: 3",
       "task.yaml: task: unknown key 'max_episode_step' (allowed: action, degraded, expert, "
       "failing, frame_skip, imperfect, max_episode_steps, model, name, observation, "
       "reference_returns, reset, reward, robot, termination)"},
      {"name: terms", "name: terms\nfailing: {noise_std: -1, random_prob: 2}",
       "task.yaml: failing.random_prob: must be in [0, 1]"},
      {"name: terms", "name: terms\nimperfect: {random_prob: 1.5}",
       "task.yaml: imperfect.random_prob: must be in [0, 1]"},
      {"name: terms", "name: terms\nimperfect: {noise: 0.1}",
       "task.yaml: imperfect: unknown key 'noise' (allowed: delay_steps, gain_scale, noise_std, "
       "random_prob)"},
      {"model: model.xml\n", "", "task.yaml: task: missing key 'model'"},
      {"name: terms", "name: terms\nreference_returns: {expert: 1, random: 2}",
       "task.yaml: reference_returns: expert must be greater than random"},
      {"name: terms", "name: [terms",
       "task.yaml: YAML syntax error: yaml-cpp: error at line 3, "
       "column 6: end of sequence flow not found"},
      {"model: model.xml", "model: missing.xml",
       "task.yaml: cannot load MJCF '" + dir.path() +
           "/missing.xml': file does not exist or is not readable"},
  };
  for (const auto& c : cases) {
    const auto result = from_text(dir, replace(kTask, c.from, c.to));
    EXPECT_FALSE(result.ok()) << c.to;
    EXPECT_EQ(result.error, c.message) << "case: " << c.to;
  }
  // MuJoCo's own message, with the file
  dir.write("broken.xml", "<mujoco><worldbody><body><joint type=\"hinge\"/></body>");
  const auto broken = from_text(dir, replace(kTask, "model: model.xml", "model: broken.xml"));
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.error.rfind("task.yaml: cannot load MJCF '" + dir.path() + "/broken.xml': ", 0),
            0u)
      << broken.error;
  EXPECT_NE(broken.error.find("XML parse error"), std::string::npos) << broken.error;
  // a missing task file
  const auto missing = Environment::load(dir.path() + "/nope.yaml");
  EXPECT_EQ(missing.error, dir.path() + "/nope.yaml: cannot open task file");
}

TEST(SimEnvironment, MujocoSampleModelLoadsWithSmallYaml) {
  const std::string model = "/usr/share/mujoco/model/humanoid/humanoid.xml";
  ASSERT_TRUE(std::filesystem::exists(model))
      << model << " missing: install libmujoco-samples (scripts/install_deps.sh)";
  TempDir dir;
  const std::string task = "name: humanoid\nmodel: " + model + R"(
frame_skip: 5
max_episode_steps: 20
observation:
  - {type: joint_pos, joints: [abdomen_z, right_knee, root]}
  - {type: joint_vel, joints: [root]}
  - {type: body_pos, bodies: [torso]}
reward:
  - {type: forward_velocity, body: torso, axis: x, weight: 1.25}
  - {type: alive, weight: 5.0}
  - {type: control_cost, weight: -0.1}
termination:
  healthy: [{body: torso, height: [0.8, 2.0]}]
reset: {qpos_noise: 0.01, qvel_noise: 0.01}
)";
  auto loaded = from_text(dir, task);
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  Environment& env = *loaded.env;
  EXPECT_EQ(env.observation_dim(), 1 + 1 + 7 + 6 + 3);
  EXPECT_EQ(env.action_dim(), 21);
  env.reset(0);
  int steps = 0;
  while (!env.step(Eigen::VectorXd::Zero(21)).done())
    ++steps;
  EXPECT_GT(steps, 0);
  EXPECT_TRUE(env.observation().allFinite());
}

TEST(SimEnvironment, StepAllocatesNothing) {
  TempDir dir;
  std::vector<std::string> tasks = {dir.write("task.yaml", kTask)};
  for (const auto& name : builtin_task_names())
    tasks.push_back(builtin_task_path(name));
  for (const auto& path : tasks) {
    auto loaded = Environment::load(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error;
    Environment& env = *loaded.env;
    env.set_max_episode_steps(100000);
    env.reset(0);
    Eigen::VectorXd action = Eigen::VectorXd::Zero(env.action_dim());
    Eigen::VectorXd bad = Eigen::VectorXd::Constant(env.action_dim(), std::nan(""));
    const long before = adr_imitation::testing::allocation_count();
    for (int i = 0; i < 200 && !env.done(); ++i)
      env.step(i % 10 == 0 ? bad : action);
    EXPECT_EQ(adr_imitation::testing::allocation_count() - before, 0) << path;
  }
}

TEST(SimEnvironment, CommentedTemplateParses) {
  const auto parsed =
      parse_task_spec_file(std::string(ADR_SOURCE_DIR) + "/config/sim_task_template.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.error;
  EXPECT_EQ(parsed.spec->observation.size(), 14u);
  EXPECT_EQ(parsed.spec->observation[12].type, ObservationType::kLocalVelocity);
  EXPECT_EQ(parsed.spec->observation[12].components, (std::vector<int>{0, 5}));
  EXPECT_EQ(parsed.spec->observation[13].sectors, 2);
  EXPECT_EQ(parsed.spec->reward.size(), 7u);
  EXPECT_EQ(parsed.spec->healthy.size(), 3u);
  EXPECT_EQ(parsed.spec->targets.size(), 2u);
  // the robot block: every part of it
  ASSERT_TRUE(parsed.spec->robot);
  const RobotInterfaceSpec& robot = *parsed.spec->robot;
  ASSERT_TRUE(robot.odometry && robot.imu && robot.laser_scan && robot.command);
  EXPECT_EQ(robot.odometry->child_frame_id, "base_link");
  EXPECT_EQ(robot.imu->accelerometer, "imu_acc");
  EXPECT_EQ(robot.laser_scan->sensors.size(), 2u);
  EXPECT_DOUBLE_EQ(robot.laser_scan->range_max, 3.0);
  ASSERT_EQ(robot.frames.size(), 2u);
  EXPECT_TRUE(robot.frames[0].is_static);
  EXPECT_EQ(robot.frames[1].point.body, "goal");
  EXPECT_EQ(robot.command->fields, (std::vector<std::string>{"linear.x", "angular.z"}));
  EXPECT_EQ(robot.data_spec, std::string(ADR_SOURCE_DIR) + "/config/data_spec.yaml");
}

TEST(SimEnvironment, BuiltinTaskPath) {
  EXPECT_EQ(builtin_task_path("pendulum"), builtin_tasks_dir() + "/pendulum/task.yaml");
  EXPECT_TRUE(std::filesystem::exists(builtin_task_path("pendulum")));
  const auto missing = Environment::load(builtin_task_path("nosuchtask"));
  EXPECT_EQ(missing.error, builtin_tasks_dir() + "/nosuchtask/task.yaml: cannot open task file");
}

}  // namespace
}  // namespace adr_imitation::sim
