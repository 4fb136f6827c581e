// rostests of the policy server under the conditions of a robot's computer, one behaviour per
// .test file (test/serve/serve_*.test select their case with --gtest_filter):
//   - the act path starts no thread team (the server's thread count stays fixed while the OOD
//     monitor of a default-size model runs);
//   - ROS time jumping back (a simulator restart) or forward, and observation stamps going back
//     without the clock (a bag replayed again): the policy serves the next observation;
//   - a start-up model wins over an older latched announcement; a newer one still hot-loads;
//   - two servers in two namespaces, each on its own stream;
//   - parameters of the wrong type, out of range or misspelt; a failed start's exit code;
//   - dynamic_reconfigure of the limits while serving, and the refusal of what start-up refuses;
//   - a dead input (nothing published on the server's topic) on /diagnostics and in the log;
//   - actions published below the ~expected_action_rate band, on /diagnostics and in the log.
// Cases that need a server started in a particular way start it themselves (POLICY_SERVER_BIN).
#include <dynamic_reconfigure/Config.h>
#include <ros/network.h>
#include <rosgraph_msgs/Clock.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <dirent.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "../common/node_process.h"
#include "serve_client.h"

namespace adr_imitation {
namespace {

using namespace serve_test;
using test_support::node_pid;

// --- helpers ---

// a command run with Debian's python first on PATH (the ROS tools), output discarded
int run(const std::string& command, const std::string& log = "/dev/null") {
  return std::system(
      ("PATH=/usr/sbin:/usr/bin:/sbin:/bin:$PATH " + command + " > " + log + " 2>&1").c_str());
}

// A policy_server_node started by the test, its output in a file.
class ServerProcess : public test_support::NodeProcess {
 public:
  explicit ServerProcess(const std::vector<std::string>& args)
      : NodeProcess(POLICY_SERVER_BIN, args,
                    temp_dir() + "/server_" + std::to_string(++count_) + ".log") {}

 private:
  static inline int count_ = 0;
};

int thread_count(int pid) {
  DIR* dir = opendir(("/proc/" + std::to_string(pid) + "/task").c_str());
  if (dir == nullptr)
    return -1;
  int count = 0;
  while (const dirent* entry = readdir(dir))
    count += entry->d_name[0] != '.';
  closedir(dir);
  return count;
}

// the simulator-bag data spec: one Observation source on an absolute topic
std::string observation_spec() {
  return "observation:\n  - topic: /adr/observation\n    type: adr_imitation/Observation\n"
         "action:\n  topic: /adr/action\n  type: adr_imitation/Action\nmax_slop: 0.05\n";
}

// a tiny model carrying the simulator-bag data spec, saved under `name`
std::string save_with_spec(const core::Model& base, const std::string& name) {
  core::Model model = base;
  model.data_spec = observation_spec();
  const std::string path = temp_dir() + "/" + name;
  EXPECT_TRUE(core::save_model(path, model).ok);
  return path;
}

// --- the act path ---

// launch: defaults (OOD monitor on), clamp off
TEST(ServeField, ActPathStartsNoThreadTeam) {
  // default network sizes: the OOD monitor's products are large enough for Eigen to
  // parallelise them if it may
  const core::Model model = serve_test::train_sized_model(11, 3, {256, 256}, {256, 256}, 20);
  const std::string path = temp_dir() + "/default_size.adrmodel";
  ASSERT_TRUE(core::save_model(path, model).ok);

  Client client;
  const int pid = node_pid("/policy_server");
  ASSERT_GT(pid, 0);
  // before any product ran: an OpenMP team, once started, stays (on the loader thread, which
  // warms the model up, and on the control thread)
  ros::WallDuration(0.3).sleep();
  const int before = thread_count(pid);
  ASSERT_GT(before, 0);
  ASSERT_TRUE(client.load(path).success);
  const Eigen::VectorXd state = model.normalizer.state_mean;
  expect_near(client.ask(state), infer(model, state));
  for (int k = 0; k < 100; ++k)
    expect_near(client.ask(state), infer(model, state));
  EXPECT_EQ(thread_count(pid), before) << "the server started threads while acting";
  // the monitor did run, on its own thread: every action scored, or counted as not scored
  // when the monitor fell behind
  EXPECT_TRUE(wait_for(
      [&] {
        const std::string evaluated = client.diagnostic("ood evaluations");
        const std::string dropped = client.diagnostic("ood steps not scored (monitor behind)");
        return !evaluated.empty() && !dropped.empty() &&
               std::stoul(evaluated) + std::stoul(dropped) == 101 && std::stoul(evaluated) > 0;
      },
      5.0))
      << client.diagnostic("ood evaluations") << " + "
      << client.diagnostic("ood steps not scored (monitor behind)");
  EXPECT_EQ(client.ood().size(),
            static_cast<std::size_t>(std::stoul(client.diagnostic("ood evaluations"))));
  client.wait_for_diagnostic("compute threads", "1");
}

// --- time ---

// launch: /use_sim_time, observation_input data_spec (observation_spec), stale_timeout 0,
// safe_action zero, clamp off
TEST(ServeField, TimeJumpsResetThePairingAndThePolicyServesAgain) {
  ros::NodeHandle node;
  ros::Publisher clock_pub = node.advertise<rosgraph_msgs::Clock>("/clock", 10);
  auto set_clock = [&](double seconds) {
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(seconds);
    clock_pub.publish(clock);
  };
  ASSERT_TRUE(wait_for([&] { return clock_pub.getNumSubscribers() > 0; }, 10.0));
  set_clock(100.0);
  const std::string path = save_with_spec(models().a, "time_jump.adrmodel");
  Client client;
  const auto loaded = client.load(path);
  ASSERT_TRUE(loaded.success) << loaded.message;
  auto ask_at = [&](double seconds, double offset) {
    const ros::Time stamp(seconds);
    const Eigen::VectorXd state = typical_state(models().a, offset);
    client.send(state, stamp);
    std::vector<double> answer;
    EXPECT_TRUE(wait_for([&] { return client.answer_of(stamp, &answer); }, 5.0))
        << "no answer to the observation stamped " << stamp;
    expect_near(answer, infer(models().a, state));
  };
  for (int k = 0; k < 5; ++k) {
    set_clock(100.0 + 0.02 * k);
    ask_at(100.0 + 0.02 * k, 0.1 * k);
  }
  // the simulator restarts: its clock and its stamps begin again near zero
  set_clock(0.02);
  client.wait_for_diagnostic("time jumps backward", "1");
  for (int k = 0; k < 5; ++k) {
    set_clock(0.04 + 0.02 * k);
    ask_at(0.04 + 0.02 * k, -0.1 * k);
  }
  // forward by far more than the threshold (10 s): seen at the next observation, which is
  // served (the clock's progress between observations is what counts, never a timer's)
  set_clock(1000.0);
  ask_at(1000.0, 0.3);
  client.wait_for_diagnostic("time jumps forward", "1");
  // the stamps go back while the clock does not (a bag replayed again, without --clock)
  ask_at(500.0, 0.2);
  ask_at(500.02, 0.1);
  client.wait_for_diagnostic("observation timeline restarts", "1");
  client.wait_for_diagnostic("safe actions: incomplete_observation", "0");
}

// --- model precedence ---

// launch: no server (the case starts its own)
TEST(ServeField, StartupModelWinsOverAnOlderAnnouncementANewerOneHotLoads) {
  const std::string older = temp_dir() + "/older.adrmodel";
  const std::string startup = temp_dir() + "/startup.adrmodel";
  ASSERT_TRUE(core::save_model(older, models().a).ok);
  ASSERT_TRUE(core::save_model(startup, models().b).ok);
  // the trainer's latched announcement of a model written before the server starts
  ros::NodeHandle node;
  ros::Publisher announce = node.advertise<std_msgs::String>("/adr_trainer/model_updates", 1, true);
  std_msgs::String msg;
  msg.data = older;
  announce.publish(msg);
  std::mutex mutex;
  std::vector<std::string> active;
  ros::Subscriber active_sub = node.subscribe<std_msgs::String>(
      "/precedence_server/active_model", 10, [&](const std_msgs::String::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        active.push_back(m->data);
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ros::WallDuration(1.1).sleep();  // file times have a resolution of a few ms; be clear of it
  ServerProcess server({"__name:=precedence_server", "_model_path:=" + startup,
                        "_diagnostic_period:=0.2", "_observation_input:=observation_message"});
  Client client(false, "", "precedence_server");
  client.wait_for_diagnostic("ignored model announcements (older than ~model_path)", "1");
  ros::WallDuration(0.5).sleep();
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(active.empty());
    EXPECT_EQ(active.back(), startup);
  }
  EXPECT_NE(client.diagnostic("model path").find("startup.adrmodel"), std::string::npos)
      << client.diagnostic("model path");
  // a model trained after the start still hot-loads
  const std::string newer = temp_dir() + "/newer.adrmodel";
  ASSERT_TRUE(core::save_model(newer, models().a).ok);
  msg.data = newer;
  announce.publish(msg);
  EXPECT_TRUE(wait_for(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return !active.empty() && active.back() == newer;
      },
      10.0));
  client.wait_for_diagnostic("loads ok", "2");
  spinner.stop();
}

// --- namespaces ---

// launch: two servers, in ns robot1 and robot2, observation_input data_spec (observation_spec),
// stale_timeout 0, safe_action zero, clamp off
TEST(ServeField, TwoServersInTwoNamespacesServeTheirOwnStreams) {
  const std::string path_a = save_with_spec(models().a, "robot1.adrmodel");
  const std::string path_b = save_with_spec(models().b, "robot2.adrmodel");
  Client robot1(true, "robot1"), robot2(true, "robot2");
  ASSERT_TRUE(robot1.load(path_a).success);
  ASSERT_TRUE(robot2.load(path_b).success);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd state = typical_state(models().a, 0.05 * k - 0.5);
    expect_near(robot1.ask(state), infer(models().a, state));
    expect_near(robot2.ask(state), infer(models().b, state));
  }
  ros::WallDuration(0.2).sleep();
  // each server answered its own stream only
  EXPECT_EQ(robot1.action_count(), 20u);
  EXPECT_EQ(robot2.action_count(), 20u);
  robot1.wait_for_diagnostic("observations", "20");
  robot2.wait_for_diagnostic("observations", "20");
  EXPECT_NE(robot1.diagnostic("observations from").find("/robot1/adr/observation"),
            std::string::npos)
      << robot1.diagnostic("observations from");
}

// --- parameters ---

struct BadStart {
  std::vector<std::string> args;
  std::string message;
};

void expect_refused(const BadStart& bad) {
  ServerProcess server(bad.args);
  const int code = server.wait_exit(30.0);
  EXPECT_EQ(code, 1) << "started with " << bad.args.back() << ":\n" << server.output();
  EXPECT_NE(server.output().find(bad.message), std::string::npos)
      << "expected '" << bad.message << "' in:\n"
      << server.output();
}

// launch: no server
TEST(ServeParams, WrongTypesStopTheNodeNamingTheParameter) {
  expect_refused({{"__name:=type_1", "_stale_timeout:=fast"},
                  "~stale_timeout must be a number, got a string ('fast')"});
  expect_refused({{"__name:=type_2", "_queue_size:=2.5"},
                  "~queue_size must be an integer, got a number (2.5)"});
  expect_refused(
      {{"__name:=type_3", "_clamp:=3"}, "~clamp must be true or false, got an integer (3)"});
  // lists, as a YAML file loaded with <rosparam> gives them (the command line cannot)
  XmlRpc::XmlRpcValue list;
  list[0] = 1.0;
  list[1] = true;
  ros::param::set("/type_4/action_min", list);
  expect_refused({{"__name:=type_4"}, "~action_min[1] must be a number, got a boolean (true)"});
  list[1] = 0.2;
  ros::param::set("/type_5/max_action_change", list);
  expect_refused(
      {{"__name:=type_5"}, "give per-dimension limits as ~max_action_change_per_dimension"});
}

// launch: no server
TEST(ServeParams, OutOfRangeValuesStopTheNodeNamingTheParameter) {
  expect_refused({{"__name:=range_1", "_stale_timeout:=-1"},
                  "~stale_timeout must be >= 0 s (0 = no watchdog), got -1"});
  expect_refused({{"__name:=range_2", "_mode:=fixed_rate", "_rate:=0"},
                  "~rate must be > 0 Hz in fixed_rate mode, got 0"});
  expect_refused({{"__name:=range_3", "_queue_size:=0"}, "~queue_size must be >= 1, got 0"});
  expect_refused({{"__name:=range_4", "_ood_samples:=0"}, "~ood_samples must be >= 1"});
  expect_refused({{"__name:=range_5", "_mode:=sometimes"},
                  "~mode must be 'every_observation' or 'fixed_rate', got 'sometimes'"});
}

// launch: no server
TEST(ServeParams, MisspeltParametersAreReportedByName) {
  ServerProcess server({"__name:=misspelt", "_stale_timout:=0.3", "_diagnostic_period:=0.2",
                        "_max_action_chnage:=0.1"});
  Client client(false, "", "misspelt");
  client.wait_for_diagnostic("unknown parameters", "2");
  EXPECT_EQ(client.diagnostic("unknown parameter 1"),
            "unknown parameter ~max_action_chnage (did you mean ~max_action_change?)");
  EXPECT_EQ(client.diagnostic("unknown parameter 2"),
            "unknown parameter ~stale_timout (did you mean ~stale_timeout?)");
  // the default stands, and the node says so at start-up
  client.wait_for_diagnostic("limits",
                             "max_action_change 0, stale_timeout 0.5 s, clamp on, ood_threshold "
                             "calibrated, ood_safe_action off");
  server.stop();
  EXPECT_NE(server.output().find("unknown parameter ~stale_timout (did you mean ~stale_timeout?)"),
            std::string::npos)
      << server.output();
}

// launch: no server
TEST(ServeParams, AFailedStartExitsWithCodeOne) {
  const std::string truncated = temp_dir() + "/cut.adrmodel";
  {
    const std::string bytes = core::serialize_model(models().a);
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  expect_refused({{"__name:=start_1", "_model_path:=" + temp_dir() + "/missing.adrmodel"},
                  "cannot load ~model_path"});
  expect_refused({{"__name:=start_2", "_model_path:=" + truncated}, "cannot load ~model_path"});
  // roslaunch: serve.launch marks the server required, so roslaunch ends with it, but ROS 1's
  // roslaunch exits 0 all the same; its log names the node's exit code (a script that needs
  // the code runs the node with rosrun, or waits for the latched ~active_model)
  const std::string log = temp_dir() + "/roslaunch.log";
  const int code = run("roslaunch adr_imitation serve.launch model:=" + truncated, log);
  const std::string text = read_text(log);
  EXPECT_NE(text.find("REQUIRED process [policy_server-"), std::string::npos) << text;
  EXPECT_NE(text.find("cannot load ~model_path"), std::string::npos) << text;
  EXPECT_NE(text.find("exit code 1"), std::string::npos) << text;
  EXPECT_EQ(code, 0) << "roslaunch now reports the failure by its exit code: update the manual";
}

// --- live tuning ---

// launch: clamp off, max_action_change 0, stale_timeout 0, safe_action zero
TEST(ServeField, DynamicReconfigureChangesTheLimitsBetweenObservations) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd low = typical_state(models().a, -2.5),
                        high = typical_state(models().a, 2.5);
  ASSERT_GT((infer(models().a, low) - infer(models().a, high)).cwiseAbs().maxCoeff(), 0.05);
  expect_near(client.ask(low), infer(models().a, low));
  expect_near(client.ask(high), infer(models().a, high));  // no rate limit yet
  ASSERT_EQ(run("rosrun dynamic_reconfigure dynparam set /policy_server max_action_change 0.01"),
            0);
  client.wait_for_diagnostic("reconfigurations", "1");
  std::vector<double> previous = client.ask(low);
  for (int k = 0; k < 10; ++k) {
    const std::vector<double> action = client.ask(k % 2 ? low : high);
    for (std::size_t i = 0; i < action.size(); ++i)
      EXPECT_LE(std::abs(action[i] - previous[i]), 0.01 + 1e-12) << "step " << k;
    previous = action;
  }
  client.wait_for_diagnostic("settings updates adopted", "1");
  client.wait_for_diagnostic("policy swaps", "1");  // a reconfiguration is not a model swap
  // the watchdog switched on at run time
  ASSERT_EQ(run("rosrun dynamic_reconfigure dynparam set /policy_server stale_timeout 0.2"), 0);
  client.wait_for_diagnostic("reconfigurations", "2");
  client.ask(low);  // adopts the new settings
  client.clear();
  ros::WallDuration(0.6).sleep();
  const auto stale = client.actions();
  ASSERT_GE(stale.size(), 5u);
  EXPECT_EQ(stale.back().data, std::vector<double>({0.0, 0.0}));
  EXPECT_NE(client.diagnostic("limits").find("stale_timeout 0.2 s"), std::string::npos)
      << client.diagnostic("limits");
}

// the reconfigure server's newest published configuration (latched; what dynparam get shows)
double published_value(const std::string& name) {
  const auto config = ros::topic::waitForMessage<dynamic_reconfigure::Config>(
      "/policy_server/parameter_updates", ros::Duration(10.0));
  EXPECT_TRUE(config != nullptr);
  if (config == nullptr)
    return std::nan("");
  for (const auto& value : config->doubles) {
    if (value.name == name)
      return value.value;
  }
  ADD_FAILURE() << "no double " << name << " in the published configuration";
  return std::nan("");
}

// launch: as above; values the start-up check refuses are refused live too, by the same rule,
// and what the start-up check accepts is taken as given (not clamped to a range)
TEST(ServeField, DynamicReconfigureRefusesWhatStartUpRefuses) {
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  client.wait_for_diagnostic("loads failed", "0");
  const std::string limits = client.diagnostic("limits");
  const std::string reconfigurations = client.diagnostic("reconfigurations");
  ASSERT_FALSE(client.diagnostic("reconfigurations refused").empty());
  int refused = std::stoi(client.diagnostic("reconfigurations refused"));
  const double stale_timeout = published_value("stale_timeout");
  const double max_action_change = published_value("max_action_change");
  struct Bad {
    std::string change, refusal;
  };
  const std::vector<Bad> bad = {
      {"stale_timeout -1", "~stale_timeout must be >= 0 s (0 = no watchdog), got -1"},
      {"stale_timeout inf", "~stale_timeout must be >= 0 s (0 = no watchdog), got inf"},
      {"max_action_change -1", "~max_action_change must be >= 0 (0 = off), got -1"},
      {"max_action_change nan", "~max_action_change must be >= 0 (0 = off), got nan"},
      // a request is refused as a whole: the valid stale_timeout in it does not apply either
      {"'{stale_timeout: 0.3, max_action_change: -0.5}'",
       "~max_action_change must be >= 0 (0 = off), got -0.5"},
      {"'{ood_threshold_calibrated: false, ood_threshold: -.inf}'",
       "~ood_threshold must be finite (or ~ood_threshold_calibrated true), got -inf"},
      {"'{ood_threshold_calibrated: false, ood_threshold: .nan}'",
       "~ood_threshold must be finite (or ~ood_threshold_calibrated true), got nan"},
  };
  for (const Bad& change : bad) {
    SCOPED_TRACE(change.change);
    ASSERT_EQ(run("rosrun dynamic_reconfigure dynparam set /policy_server " + change.change), 0);
    client.wait_for_diagnostic("reconfigurations refused", std::to_string(++refused));
    EXPECT_EQ(client.diagnostic("last refused reconfiguration"), change.refusal);
    // the values in force stay, and the server publishes them back
    EXPECT_EQ(client.diagnostic("limits"), limits);
    EXPECT_EQ(client.diagnostic("reconfigurations"), reconfigurations);
    EXPECT_EQ(published_value("stale_timeout"), stale_timeout);
    EXPECT_EQ(published_value("max_action_change"), max_action_change);
  }
  // values beyond the old .cfg ranges that start-up accepts (1000, 1e6) are not clamped
  ASSERT_EQ(run("rosrun dynamic_reconfigure dynparam set /policy_server max_action_change 5000"),
            0);
  client.wait_for_diagnostic("reconfigurations", std::to_string(std::stoi(reconfigurations) + 1));
  EXPECT_NE(client.diagnostic("limits").find("max_action_change 5000,"), std::string::npos)
      << client.diagnostic("limits");
  EXPECT_EQ(published_value("max_action_change"), 5000.0);
  ASSERT_EQ(run("rosrun dynamic_reconfigure dynparam set /policy_server "
                "'{ood_threshold_calibrated: false, ood_threshold: 1.0e9}'"),
            0);
  client.wait_for_diagnostic("reconfigurations", std::to_string(std::stoi(reconfigurations) + 2));
  EXPECT_NE(client.diagnostic("limits").find("ood_threshold 1000000000.000000,"), std::string::npos)
      << client.diagnostic("limits");
  EXPECT_EQ(published_value("ood_threshold"), 1e9);
  // back to the launch's limits
  char restore[160];
  std::snprintf(restore, sizeof(restore),
                "'{max_action_change: %.17g, ood_threshold_calibrated: true}'", max_action_change);
  ASSERT_EQ(run(std::string("rosrun dynamic_reconfigure dynparam set /policy_server ") + restore),
            0);
  client.wait_for_diagnostic("limits", limits);
  EXPECT_EQ(client.diagnostic("reconfigurations refused"), std::to_string(refused));
}

// --- a dead input ---

// launch: no server (the case starts its own, its input remapped to a topic nobody publishes)
TEST(ServeField, DeadInputWarnsOnceAndSaysWhenObservationsReturn) {
  ServerProcess server({"__name:=dead_input", "adr/observation:=adr/nobody",
                        "_model_path:=" + models().a_path, "_observation_grace_period:=1.0",
                        "_diagnostic_period:=0.2"});
  const ros::WallTime start = ros::WallTime::now();
  Client client(false, "", "dead_input");
  const std::string warning =
      "no observation from adr_imitation/Observation on /adr/nobody in the 1 s since start "
      "(observation_grace_period)";
  // WARN within the grace period (and a diagnostics period or two)
  EXPECT_TRUE(wait_for([&] { return client.diagnostic("message") == warning; }, 4.0))
      << "message '" << client.diagnostic("message") << "' after "
      << (ros::WallTime::now() - start).toSec() << " s";
  EXPECT_EQ(client.diagnostic("level"), "1");
  EXPECT_EQ(client.diagnostic("input"), warning);
  // someone publishes: the warning ends
  ros::NodeHandle node;
  ros::Publisher publisher = node.advertise<adr_imitation::Observation>("adr/nobody", 10);
  ASSERT_TRUE(wait_for([&] { return publisher.getNumSubscribers() > 0; }, 10.0));
  const Eigen::VectorXd state = typical_state(models().a);
  adr_imitation::Observation observation;
  observation.data.assign(state.data(), state.data() + state.size());
  EXPECT_TRUE(wait_for(
      [&] {
        observation.header.stamp = client.next_stamp();
        publisher.publish(observation);
        ros::WallDuration(0.02).sleep();
        return client.diagnostic("message") == "serving";
      },
      5.0))
      << client.diagnostic("message");
  EXPECT_EQ(client.diagnostic("level"), "0");
  server.stop();
  // the log says each change once
  const std::string log = server.output();
  auto count = [&](const std::string& text) {
    std::size_t n = 0;
    for (std::size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count("adr policy server: " + warning), 1u) << log;
  EXPECT_EQ(count("adr policy server: input back: observations arrive"), 1u) << log;
}

// --- the action rate ---

// launch: no server (the case starts its own: 20 actions per second expected, a band of 50 %,
// no watchdog, whose safe actions would count, and no dead-input warning, which would come
// first in the diagnostics)
TEST(ServeField, ActionRateBelowTheBandWarnsOnceAndSaysWhenItIsBack) {
  ServerProcess server({"__name:=action_rate", "_model_path:=" + models().a_path,
                        "_expected_action_rate:=20", "_action_rate_tolerance:=0.5",
                        "_stale_timeout:=0", "_observation_grace_period:=0",
                        "_diagnostic_period:=0.2"});
  Client client(true, "", "action_rate");
  const Eigen::VectorXd state = typical_state(models().a);
  // one observation every `period` s, each answered by one action, until `done`
  auto stream_until = [&](double period, const std::function<bool()>& done, double seconds) {
    return wait_for(
        [&] {
          client.send(state, client.next_stamp());
          ros::WallDuration(period).sleep();
          return done();
        },
        seconds);
  };
  // about 4 actions per second, below the band's 10 Hz
  const std::string below =
      " Hz, below the expected 20 Hz (the band starts at 10 Hz; expected_action_rate, "
      "action_rate_tolerance)";
  auto warned = [&] {
    const std::string message = client.diagnostic("message");
    return message.rfind("published actions at ", 0) == 0 && message.size() > below.size() &&
           message.compare(message.size() - below.size(), below.size(), below) == 0;
  };
  EXPECT_TRUE(stream_until(0.25, warned, 10.0))
      << "message '" << client.diagnostic("message") << "'";
  EXPECT_EQ(client.diagnostic("level"), "1");
  // the whole message: the measured rate as the server formats it
  const std::string message = client.diagnostic("message");
  const double rate = std::atof(message.c_str() + std::strlen("published actions at "));
  EXPECT_GT(rate, 0.0);
  EXPECT_LT(rate, 10.0);
  char expected[256];
  std::snprintf(expected, sizeof(expected), "published actions at %.1f%s", rate, below.c_str());
  EXPECT_EQ(message, expected);
  EXPECT_EQ(client.diagnostic("actions"), message);
  EXPECT_EQ(client.diagnostic("expected action rate (Hz)"), "20");
  // about 25 actions per second: inside the band (and half a tolerance inside it), the warning
  // ends
  EXPECT_TRUE(stream_until(
      0.04, [&] { return client.diagnostic("message") == "serving"; }, 10.0))
      << client.diagnostic("message");
  EXPECT_EQ(client.diagnostic("level"), "0");
  EXPECT_EQ(client.diagnostic("actions").rfind("published actions at ", 0), 0u)
      << client.diagnostic("actions");
  server.stop();
  // the log says each change once
  const std::string log = server.output();
  auto count = [&](const std::string& text) {
    std::size_t n = 0;
    for (std::size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count("adr policy server: published actions at "), 1u) << log;
  EXPECT_EQ(count(below), 1u) << log;
  EXPECT_EQ(count("adr policy server: action rate back in the band: published actions at "), 1u)
      << log;
}

}  // namespace
}  // namespace adr_imitation

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "serve_field_rostest");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
