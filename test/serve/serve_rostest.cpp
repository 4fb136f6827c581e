// rostests of the policy server node, one behaviour per .test file (test/serve/*.test select
// their case with --gtest_filter): NaN and wrong-length observations, stale input, clamp, rate
// limit, OOD trigger, reload of a good / truncated / other-dimension model, reload while
// observations stream at 500 Hz, the fixed-rate mode, and the trainer's new-model topic. The
// test trains its tiny models in-process and loads them through ~load_policy.
#include "serve_client.h"

namespace adr_imitation {
namespace {

using namespace serve_test;

const double kNan = std::numeric_limits<double>::quiet_NaN();

// launch: safe_action zero, clamp off
TEST(Serve, NanObservationGetsTheSafeAction) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd good = typical_state(models().a, 0.3);
  expect_near(client.ask(good), infer(models().a, good));
  Eigen::VectorXd bad = good;
  bad(2) = kNan;
  expect_near(client.ask(bad), Eigen::VectorXd::Zero(2));
  bad(2) = std::numeric_limits<double>::infinity();
  expect_near(client.ask(bad), Eigen::VectorXd::Zero(2));
  // serving goes on
  expect_near(client.ask(good), infer(models().a, good));
  client.wait_for_diagnostic("rejected observations: non_finite", "2");
  client.wait_for_diagnostic("safe actions: non_finite_observation", "2");
  // with ~inline_callbacks (the nodelet-mode run sets it) each of the 4 observations was
  // handled in the delivering thread or, when the control path was busy, queued
  bool inline_callbacks = false;
  ros::param::get("/policy_server/inline_callbacks", inline_callbacks);
  if (inline_callbacks) {
    auto count = [&](const std::string& key) {
      const std::string value = client.diagnostic(key);
      return value.empty() ? -1L : std::stol(value);
    };
    const std::string handled = "observations handled inline";
    const std::string queued = "observations queued (control path busy)";
    EXPECT_TRUE(wait_for([&] { return count(handled) + count(queued) == 4; }, 5.0))
        << handled << " " << count(handled) << ", " << queued << " " << count(queued);
    EXPECT_GT(count(handled), 0);
  }
}

// launch: safe_action fixed [0.1, -0.2], clamp off
TEST(Serve, WrongLengthObservationGetsTheSafeAction) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd good = typical_state(models().a, -0.2);
  expect_near(client.ask(good), infer(models().a, good));
  expect_near(client.ask(good.head(3)), Eigen::Vector2d(0.1, -0.2));
  Eigen::VectorXd longer(6);
  longer << good, 1.0, 2.0;
  expect_near(client.ask(longer), Eigen::Vector2d(0.1, -0.2));
  expect_near(client.ask(Eigen::VectorXd(0)), Eigen::Vector2d(0.1, -0.2));
  expect_near(client.ask(good), infer(models().a, good));
  client.wait_for_diagnostic("rejected observations: wrong_length", "3");
}

// launch: stale_timeout 0.2, watchdog_rate 50, safe_action zero, clamp off
TEST(Serve, StaleInputPublishesTheSafeActionUntilFreshInput) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd good = typical_state(models().a, 0.5);
  const Eigen::VectorXd expected = infer(models().a, good);
  ASSERT_GT(expected.cwiseAbs().maxCoeff(), 1e-6);
  const std::vector<double> first = client.ask(good);
  client.clear();
  // nothing new for 0.6 s: safe (zero) actions from ~0.2 s on, at the watchdog rate
  ros::WallDuration(0.6).sleep();
  const std::vector<adr_imitation::Action> stale = client.actions();
  ASSERT_GE(stale.size(), 10u);
  ASSERT_LE(stale.size(), 30u);
  for (const auto& action : stale) {
    EXPECT_EQ(action.data, std::vector<double>({0.0, 0.0}));
  }
  client.wait_for_diagnostic("input stale", "True");
  // fresh input: the policy again, and the watchdog stops
  expect_near(client.ask(good), expected);
  ros::WallDuration(0.1).sleep();
  client.clear();
  const std::vector<double> again = client.ask(good);
  expect_near(again, expected);
  ros::WallDuration(0.1).sleep();
  EXPECT_EQ(client.actions().size(), 1u);
  client.wait_for_diagnostic("stale periods", "1");
}

// launch: action_min -0.05, action_max [0.05, 0.02]
TEST(Serve, ActionsAreClampedToTheLimits) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  int clamped = 0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::VectorXd state = typical_state(models().a, -2.0 + 0.1 * k);
    const Eigen::VectorXd raw = infer(models().a, state);
    const std::vector<double> action = client.ask(state);
    ASSERT_EQ(action.size(), 2u);
    const double high[2] = {0.05, 0.02};
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(action[i], -0.05);
      EXPECT_LE(action[i], high[i]);
      EXPECT_DOUBLE_EQ(action[i], std::min(std::max(raw(i), -0.05), high[i]));
      clamped += action[i] != raw(i);
    }
  }
  EXPECT_GT(clamped, 0);
}

// launch: max_action_change 0.01, clamp off
TEST(Serve, RateLimitBoundsTheChangePerAction) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  std::vector<double> previous = client.ask(typical_state(models().a));
  int limited = 0;
  for (int k = 0; k < 30; ++k) {
    const Eigen::VectorXd state = typical_state(models().a, (k % 2) ? 2.5 : -2.5);
    const Eigen::VectorXd raw = infer(models().a, state);
    const std::vector<double> action = client.ask(state);
    ASSERT_EQ(action.size(), 2u);
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(std::abs(action[i] - previous[i]), 0.01 + 1e-12);
      limited += std::abs(action[i] - raw(i)) > 1e-12;
    }
    previous = action;
  }
  EXPECT_GT(limited, 0);
}

// launch: ood_safe_action true, safe_action fixed [0, 0], clamp off
TEST(Serve, OodMonitorTriggersOnFarStates) {
  Client client;
  const auto response = client.load(models().a_path);
  ASSERT_TRUE(response.success);
  EXPECT_NE(response.message.find("calibrated"), std::string::npos) << response.message;
  // a state the training data covered: scored, not flagged, the policy's action
  const Eigen::VectorXd near = typical_state(models().a);
  expect_near(client.ask(near), infer(models().a, near));
  // far states: flagged, the safe action
  for (double offset : {30.0, -30.0}) {
    const Eigen::VectorXd far = typical_state(models().a, offset);
    expect_near(client.ask(far), Eigen::VectorXd::Zero(2));
  }
  ASSERT_TRUE(wait_for([&] { return client.ood().size() >= 3; }, 2.0));
  const auto scores = client.ood();
  EXPECT_FALSE(scores[0].out_of_distribution)
      << scores[0].log_density << " " << scores[0].threshold;
  EXPECT_EQ(scores[0].state_support, 0.0);
  // 30 standard deviations out: flagged by the state-support test (the tiny VAE's density
  // extrapolates there and need not fall below the threshold calibrated on the policy's actions)
  for (int i = 1; i < 3; ++i) {
    EXPECT_TRUE(scores[i].out_of_distribution)
        << scores[i].log_density << " " << scores[i].threshold;
    EXPECT_GT(scores[i].state_support, 10.0);
  }
  client.wait_for_diagnostic("safe actions: out_of_distribution", "2");
  client.wait_for_diagnostic("ood out of distribution", "True");
  // back in distribution
  expect_near(client.ask(near), infer(models().a, near));
}

// launch: clamp off
TEST(Serve, ReloadOfAGoodModelSwitchesPolicies) {
  Client client;
  const Eigen::VectorXd state = typical_state(models().a, 0.4);
  ASSERT_TRUE(client.load(models().a_path).success);
  expect_near(client.ask(state), infer(models().a, state));
  const auto response = client.load(models().b_path);
  EXPECT_TRUE(response.success) << response.message;
  EXPECT_NE(response.summary.find("b.adrmodel"), std::string::npos) << response.summary;
  expect_near(client.ask(state), infer(models().b, state));
  client.wait_for_diagnostic("policy swaps", "2");
  EXPECT_NE(client.diagnostic("model path").find("b.adrmodel"), std::string::npos);
}

// launch: clamp off
TEST(Serve, ReloadOfATruncatedFileKeepsServing) {
  Client client;
  const Eigen::VectorXd state = typical_state(models().a, 0.4);
  ASSERT_TRUE(client.load(models().a_path).success);
  const auto response = client.load(models().truncated_path);
  EXPECT_FALSE(response.success);
  EXPECT_NE(response.message.find("truncated.adrmodel"), std::string::npos) << response.message;
  EXPECT_NE(response.message.find("keeps serving"), std::string::npos) << response.message;
  EXPECT_NE(response.summary.find("a.adrmodel"), std::string::npos) << response.summary;
  expect_near(client.ask(state), infer(models().a, state));
  const auto missing = client.load(temp_dir() + "/nothing_here.adrmodel");
  EXPECT_FALSE(missing.success);
  EXPECT_NE(missing.message.find("cannot open"), std::string::npos) << missing.message;
  expect_near(client.ask(state), infer(models().a, state));
  client.wait_for_diagnostic("loads failed", "2");
}

// launch: clamp off
TEST(Serve, ReloadOfAModelWithOtherDimensionsKeepsServing) {
  Client client;
  const Eigen::VectorXd state = typical_state(models().a, 0.4);
  ASSERT_TRUE(client.load(models().a_path).success);
  const auto response = client.load(models().other_path);
  EXPECT_FALSE(response.success);
  EXPECT_NE(response.message.find("dimensions"), std::string::npos) << response.message;
  expect_near(client.ask(state), infer(models().a, state));
}

// launch: clamp off, queue_size 100
TEST(Serve, ReloadWhileObservationsStreamAt500HzMissesNoResponse) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const int count = 1000;  // 2 s at 500 Hz
  std::vector<ros::Time> stamps(count);
  std::vector<Eigen::VectorXd> states(count);
  std::atomic<bool> done{false};
  std::atomic<int> reloads{0};
  // reloads from another thread: the service (b, a, b) and the trainer's topic (a)
  std::thread reloader([&] {
    const std::string paths[] = {models().b_path, models().a_path, models().b_path};
    for (const auto& path : paths) {
      ros::WallDuration(0.4).sleep();
      if (client.load(path).success)
        ++reloads;
    }
    ros::WallDuration(0.3).sleep();
    client.announce(models().a_path);
  });
  ros::WallTime next = ros::WallTime::now();
  for (int k = 0; k < count; ++k) {
    states[k] = typical_state(models().a, std::sin(0.01 * k));
    stamps[k] = client.next_stamp();
    client.send(states[k], stamps[k]);
    next += ros::WallDuration(0.002);
    const ros::WallDuration left = next - ros::WallTime::now();
    if (left > ros::WallDuration(0))
      left.sleep();
  }
  reloader.join();
  done = true;
  EXPECT_EQ(reloads.load(), 3);
  int from_a = 0, from_b = 0;
  for (int k = 0; k < count; ++k) {
    std::vector<double> answer;
    ASSERT_TRUE(wait_for([&] { return client.answer_of(stamps[k], &answer); }, 2.0))
        << "observation " << k << " was not answered";
    const Eigen::VectorXd a = infer(models().a, states[k]);
    const Eigen::VectorXd b = infer(models().b, states[k]);
    const Eigen::Map<const Eigen::VectorXd> got(answer.data(), 2);
    const bool is_a = (got - a).cwiseAbs().maxCoeff() < 1e-12;
    const bool is_b = (got - b).cwiseAbs().maxCoeff() < 1e-12;
    EXPECT_TRUE(is_a || is_b) << "observation " << k << " answered by neither model";
    from_a += is_a;
    from_b += is_b;
  }
  EXPECT_GT(from_a, 100);
  EXPECT_GT(from_b, 100);
  EXPECT_EQ(client.action_count(), static_cast<std::size_t>(count));
  // the topic-announced model is the one serving at the end
  client.wait_for_diagnostic("loads ok", "5");
  const Eigen::VectorXd state = typical_state(models().a, 0.4);
  expect_near(client.ask(state), infer(models().a, state));
}

// launch: mode fixed_rate, rate 200, stale_timeout 0.2, safe_action zero, clamp off
TEST(Serve, FixedRateModeActsOnTheNewestObservation) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd state = typical_state(models().a, 0.7);
  const ros::Time stamp = client.next_stamp();
  client.send(state, stamp);
  std::vector<double> answer;
  ASSERT_TRUE(wait_for([&] { return client.answer_of(stamp, &answer); }, 2.0));
  expect_near(answer, infer(models().a, state));
  client.clear();
  ros::WallDuration(0.1).sleep();  // within the stale timeout: the same observation, 200 Hz
  auto actions = client.actions();
  EXPECT_GE(actions.size(), 12u);
  EXPECT_LE(actions.size(), 30u);
  for (const auto& action : actions) {
    EXPECT_EQ(action.observation_stamp, stamp);
    expect_near(action.data, infer(models().a, state));
  }
  ros::WallDuration(0.3).sleep();  // stale now: zeros
  actions = client.actions();
  EXPECT_EQ(actions.back().data, std::vector<double>({0.0, 0.0}));
  EXPECT_GT(client.command_count(), 20u);  // Float64MultiArray published alongside
}

// launch: observation_input data_spec from test/serve/serve_data_spec.yaml, safe_action zero,
// clamp off, stale_timeout 0
TEST(Serve, DataSpecComposerBuildsTheObservationFromItsTopics) {
  std::string spec_path;
  ASSERT_TRUE(ros::param::get("~data_spec", spec_path));
  const std::string spec = read_text(spec_path);
  ASSERT_FALSE(spec.empty());
  core::Model model = serve_test::train_tiny_model(5, 2, 4, false);
  model.data_spec = spec;
  const std::string path = temp_dir() + "/spec.adrmodel";
  ASSERT_TRUE(core::save_model(path, model).ok);
  core::Model other_spec = model;
  other_spec.data_spec = spec;
  other_spec.data_spec.replace(other_spec.data_spec.find("/serve_test/extra"), 17, "/elsewhere");
  const std::string other_path = temp_dir() + "/other_spec.adrmodel";
  ASSERT_TRUE(core::save_model(other_path, other_spec).ok);
  core::Model no_spec = model;
  no_spec.data_spec.clear();
  const std::string no_spec_path = temp_dir() + "/no_spec.adrmodel";
  ASSERT_TRUE(core::save_model(no_spec_path, no_spec).ok);

  Client client(false);
  ros::NodeHandle node;
  ros::Publisher joints_pub =
      node.advertise<sensor_msgs::JointState>("/serve_test/joint_states", 10);
  ros::Publisher extra_pub = node.advertise<adr_imitation::Observation>("/serve_test/extra", 10);
  ASSERT_TRUE(wait_for(
      [&] { return joints_pub.getNumSubscribers() > 0 && extra_pub.getNumSubscribers() > 0; },
      10.0));
  const auto loaded = client.load(path);
  ASSERT_TRUE(loaded.success) << loaded.message;

  // sends the extra value, then the joint state that triggers composition
  auto compose = [&](const ros::Time& stamp, const ros::Time& extra_stamp,
                     const std::vector<std::string>& names) {
    adr_imitation::Observation extra;
    extra.header.stamp = extra_stamp;
    extra.data = {0.5};
    extra_pub.publish(extra);
    ros::WallDuration(0.02).sleep();  // the extra value is stored before the trigger
    sensor_msgs::JointState joints;
    joints.header.stamp = stamp;
    joints.name = names;
    joints.position = {0.1, -0.2, 0.3};
    joints.velocity = {1.0, 2.0, 3.0};
    joints.position.resize(names.size());
    joints.velocity.resize(names.size());
    joints_pub.publish(joints);
    std::vector<double> answer;
    EXPECT_TRUE(wait_for([&] { return client.answer_of(stamp, &answer); }, 5.0));
    return answer;
  };
  // joints in another order than the spec's and an extra joint: remapped by name
  Eigen::VectorXd expected_observation(5);
  expected_observation << -0.2, 0.1, 2.0, 1.0, 0.5;
  const ros::Time t1(200.0);
  expect_near(compose(t1, t1, {"j2", "j1", "j3"}), infer(model, expected_observation));
  // a joint missing: wrong length, the safe action
  const ros::Time t2(201.0);
  expect_near(compose(t2, t2, {"j1"}), Eigen::VectorXd::Zero(2));
  // the extra source older than max_slop: incomplete, the safe action
  const ros::Time t3(202.0);
  expect_near(compose(t3, ros::Time(201.5), {"j2", "j1"}), Eigen::VectorXd::Zero(2));
  client.wait_for_diagnostic("rejected observations: incomplete", "1");
  client.wait_for_diagnostic("rejected observations: wrong_length", "1");

  // reloads: another spec, or none, are refused; the running policy keeps serving
  const auto refused = client.load(other_path);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("observation sources differ"), std::string::npos)
      << refused.message;
  EXPECT_FALSE(client.load(no_spec_path).success);
  const ros::Time t4(203.0);
  expect_near(compose(t4, t4, {"j1", "j2"}),
              infer(model, (Eigen::VectorXd(5) << 0.1, -0.2, 1.0, 2.0, 0.5).finished()));
  EXPECT_TRUE(client.load(path).success);

  // the extra source carries the trigger's stamps (as a simulator's topics of one step do):
  // when its message of a step arrives after the trigger, the trigger waits for it and the
  // observation holds this step's value, not the previous step's
  const ros::Time t5(204.0);
  sensor_msgs::JointState joints;
  joints.header.stamp = t5;
  joints.name = {"j1", "j2"};
  joints.position = {0.1, -0.2};
  joints.velocity = {1.0, 2.0};
  joints_pub.publish(joints);
  ros::WallDuration(0.05).sleep();
  adr_imitation::Observation late_extra;
  late_extra.header.stamp = t5;
  late_extra.data = {0.7};
  extra_pub.publish(late_extra);
  std::vector<double> answer;
  ASSERT_TRUE(wait_for([&] { return client.answer_of(t5, &answer); }, 5.0));
  expect_near(answer, infer(model, (Eigen::VectorXd(5) << 0.1, -0.2, 1.0, 2.0, 0.7).finished()));
}

}  // namespace
}  // namespace adr_imitation

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "serve_rostest");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
