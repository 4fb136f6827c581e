// TrainerNode: the ROS adapter of the offline trainer. Owns the services, publishers and one
// worker thread; ingestion and training live in ingest::run_training_job().
//
// Parameters (private; see launch/train.launch):
//   ~output_dir          directory of models written without an explicit output_path, and
//                        the base of a relative one (default $ROS_HOME/adr_models, i.e.
//                        ~/.ros/adr_models); answers always give absolute paths
//   ~data_spec           data-spec file (config/data_spec_template.yaml); "" = the simulator's
//                        bags as written by `collect`
//   ~preset              default | reference | quick (default "default")
//   ~config              training-config file (config/training_template.yaml), applied after
//                        the preset; "" = none
//   ~config_overrides    list of "key=value" applied after ~config
//   ~demonstration_bags  default bag lists of a request that gives none
//   ~suboptimal_bags
//   ~progress_rate       Hz of ~progress (default 2.0)
// Bad parameters (a value of the wrong type: "~progress_rate must be a number, got a string
// ('fast')", rate <= 0, an unreadable spec or config, unknown config keys) are named by
// error(); an unknown private parameter is logged (WARN) with the nearest known name
// ("unknown parameter ~progres_rate (did you mean ~progress_rate?)"), as the policy server
// does (ros_params::ParameterReader).
// Services: ~retrain (adr_imitation/Retrain), ~cancel (std_srvs/Trigger).
// Action: ~train (adr_imitation/Train): goal = bags, spec, overrides, output; feedback = the
//         progress fields at ~progress_rate; result = model path, summary and metrics;
//         cancelling the goal cancels the training. One job at a time across both interfaces.
//         A goal that fails the checks made before a job starts (data spec, overrides, bags
//         that do not open as rosbags, an output path that cannot be written: build_job()) is
//         REJECTED with the cause; ABORTED is left for failures during the job.
// Topics: ~progress (adr_imitation/TrainingProgress, steady rate), ~model_updates
//         (std_msgs/String, latched): the path of every model written, for the policy server.
#pragma once

#include <actionlib/server/action_server.h>
#include <adr_imitation/Retrain.h>
#include <adr_imitation/TrainAction.h>
#include <adr_imitation/TrainingProgress.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "adr_imitation/core/trainer_config.h"
#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/training_job.h"

namespace adr_imitation::ros_trainer {

class TrainerNode {
 public:
  /// Reads the parameters and advertises everything. Check ok() / error() before spin().
  TrainerNode(ros::NodeHandle node, ros::NodeHandle private_node);
  /// Cancels a running training and joins the worker.
  ~TrainerNode();

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  /// Serves callbacks with several threads (a blocking ~retrain keeps the others answering)
  /// until shutdown.
  void spin();

 private:
  enum class State { kIdle, kIngesting, kTraining, kSaving, kSucceeded, kFailed, kCancelled };
  static const char* state_name(State state);

  using GoalHandle = actionlib::ServerGoalHandle<adr_imitation::TrainAction>;

  bool on_retrain(adr_imitation::Retrain::Request& request,
                  adr_imitation::Retrain::Response& response);
  bool on_cancel(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  void on_goal(GoalHandle goal);
  void on_goal_cancel(GoalHandle goal);
  void on_progress_timer(const ros::WallTimerEvent& event);
  void work(ingest::TrainingRequest request);
  std::string default_output_path() const;
  /// The job of a request or goal (same fields) from the node's defaults, with its output path
  /// absolute (a relative one from ~output_dir), checked as far as it can be without ingesting
  /// (ingest::check_training_request()); "" or the problem ("bad request: ...").
  template <typename Fields>
  std::string build_job(const Fields& fields, ingest::TrainingRequest* job);
  /// Starts `job` on the worker unless one runs; "" or the "busy: ..." text. Needs mutex_.
  std::string start_job_locked(ingest::TrainingRequest job);
  /// The progress fields of the running job. Needs mutex_.
  adr_imitation::TrainingProgress progress_locked();

  ros::NodeHandle node_, private_node_;
  std::string error_;

  // parameters
  std::string output_dir_;
  ingest::DataSpec spec_;
  core::TrainerConfig config_;
  std::vector<std::string> demonstration_bags_, suboptimal_bags_;
  double progress_rate_ = 2.0;

  // job state, guarded by mutex_
  std::mutex mutex_;
  std::condition_variable done_;
  bool busy_ = false;
  std::uint64_t job_id_ = 0, finished_id_ = 0;
  State state_ = State::kIdle;
  core::Progress progress_;
  double progress_time_ = 0.0;  ///< wall seconds when progress_ arrived
  ros::WallTime started_;
  bool has_weights_ = false;
  core::WeightStatistics weights_;
  bool weights_final_ = false;
  std::string output_path_, message_;
  ingest::TrainingOutcome outcome_;
  std::atomic<bool> cancel_{false};
  std::thread worker_;

  std::optional<GoalHandle> active_goal_;  ///< the goal the running job serves, if any

  ros::ServiceServer retrain_srv_, cancel_srv_;
  std::unique_ptr<actionlib::ActionServer<adr_imitation::TrainAction>> train_server_;
  ros::Publisher progress_pub_, model_pub_;
  ros::WallTimer progress_timer_;
};

}  // namespace adr_imitation::ros_trainer
