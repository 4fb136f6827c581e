#include "adr_imitation/ros/trainer_node.h"

#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "adr_imitation/core/progress_reporter.h"
#include "adr_imitation/ros/parameter_reader.h"

namespace adr_imitation::ros_trainer {

namespace {

double now_seconds() {
  return ros::WallTime::now().toSec();
}

// a request's data_spec: the path of an existing file, or YAML text
ingest::DataSpecResult spec_from_text(const std::string& text) {
  std::error_code ec;
  if (text.find('\n') == std::string::npos && std::filesystem::is_regular_file(text, ec))
    return ingest::load_data_spec(text);
  return ingest::parse_data_spec(text);
}

// the fields ~retrain's response and ~train's result share: success, message, model path and
// the model file's summary metrics
template <typename Answer>
void fill_answer(const ingest::TrainingOutcome& outcome, Answer& answer) {
  answer.success = outcome.ok();
  answer.message = outcome.message;
  answer.model_path = outcome.ok() ? outcome.model_path : "";
  for (const auto& [name, value] : outcome.metrics) {
    answer.metric_names.push_back(name);
    answer.metric_values.push_back(value);
  }
}

}  // namespace

const char* TrainerNode::state_name(State state) {
  switch (state) {
    case State::kIdle:
      return "idle";
    case State::kIngesting:
      return "ingesting";
    case State::kTraining:
      return "training";
    case State::kSaving:
      return "saving";
    case State::kSucceeded:
      return "succeeded";
    case State::kFailed:
      return "failed";
    case State::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

TrainerNode::TrainerNode(ros::NodeHandle node, ros::NodeHandle private_node)
    : node_(node), private_node_(private_node) {
  // parameters; each problem names its parameter (the type and range checks with the words of
  // ros_params::ParameterReader), an unknown name is reported with the nearest known one
  std::string default_dir;
  if (const char* ros_home = std::getenv("ROS_HOME"))
    default_dir = std::string(ros_home) + "/adr_models";
  else if (const char* home = std::getenv("HOME"))
    default_dir = std::string(home) + "/.ros/adr_models";
  else
    default_dir = "adr_models";
  output_dir_ = default_dir;
  std::string spec_path, preset = "default", config_path;
  std::vector<std::string> overrides;
  ros_params::ParameterReader p(private_node_);
  p.get("output_dir", &output_dir_);
  p.get("data_spec", &spec_path);
  p.get("preset", &preset);
  p.get("config", &config_path);
  p.get_list("config_overrides", &overrides);
  p.get_list("demonstration_bags", &demonstration_bags_);
  p.get_list("suboptimal_bags", &suboptimal_bags_);
  p.get("progress_rate", &progress_rate_);
  p.require_at_least("progress_rate", progress_rate_, 0.0, true, " Hz");
  // the action server's own parameters (~train/actionlib_server_pub_queue_size, ...)
  p.declare("train");
  if (!p.ok()) {
    error_ = p.error();
    return;
  }
  for (const auto& line : p.unknown_reports())
    ROS_WARN("adr trainer: %s", line.c_str());

  spec_ = ingest::default_data_spec();
  if (!spec_path.empty()) {
    const ingest::DataSpecResult loaded = ingest::load_data_spec(spec_path);
    if (!loaded.ok) {
      error_ = "parameter ~data_spec: " + loaded.error;
      return;
    }
    spec_ = loaded.spec;
  }
  if (!core::TrainerConfig::from_preset(preset, &config_)) {
    error_ = "parameter ~preset: unknown preset '" + preset + "' (default, reference, quick)";
    return;
  }
  if (!config_path.empty()) {
    const std::string problem = ingest::load_training_config(config_path, &config_);
    if (!problem.empty()) {
      error_ = "parameter ~config: " + problem;
      return;
    }
  }
  std::string problem = ingest::apply_overrides(overrides, &config_);
  if (problem.empty())
    problem = config_.validate();
  if (!problem.empty()) {
    error_ = "parameter ~config_overrides: " + problem;
    return;
  }
  demonstration_bags_.insert(demonstration_bags_.end(), spec_.demonstration_bags.begin(),
                             spec_.demonstration_bags.end());
  suboptimal_bags_.insert(suboptimal_bags_.end(), spec_.suboptimal_bags.begin(),
                          spec_.suboptimal_bags.end());

  progress_pub_ = private_node_.advertise<adr_imitation::TrainingProgress>("progress", 10);
  model_pub_ = private_node_.advertise<std_msgs::String>("model_updates", 1, true);
  retrain_srv_ = private_node_.advertiseService("retrain", &TrainerNode::on_retrain, this);
  cancel_srv_ = private_node_.advertiseService("cancel", &TrainerNode::on_cancel, this);
  train_server_ = std::make_unique<actionlib::ActionServer<adr_imitation::TrainAction>>(
      private_node_, "train", [this](GoalHandle goal) { on_goal(goal); },
      [this](GoalHandle goal) { on_goal_cancel(goal); }, false);
  train_server_->start();
  progress_timer_ = node_.createWallTimer(ros::WallDuration(1.0 / progress_rate_),
                                          &TrainerNode::on_progress_timer, this);
  ROS_INFO("adr trainer: ready (preset %s, output_dir %s, progress %.1f Hz)", preset.c_str(),
           output_dir_.c_str(), progress_rate_);
}

TrainerNode::~TrainerNode() {
  cancel_.store(true);
  if (worker_.joinable())
    worker_.join();
  train_server_.reset();
}

void TrainerNode::spin() {
  ros::MultiThreadedSpinner spinner(4);
  spinner.spin();
}

std::string TrainerNode::default_output_path() const {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char name[64];
  std::strftime(name, sizeof(name), "model_%Y%m%d_%H%M%S.adr", &local);
  return output_dir_ + "/" + name;
}

template <typename Fields>
std::string TrainerNode::build_job(const Fields& fields, ingest::TrainingRequest* job) {
  job->spec = spec_;
  if (!fields.data_spec.empty()) {
    const ingest::DataSpecResult parsed = spec_from_text(fields.data_spec);
    if (!parsed.ok)
      return "bad request: " + parsed.error;
    job->spec = parsed.spec;
  }
  // the report compares the configuration with the request's preset when it names one, else
  // with the preset closest to it (ingest::closest_preset())
  job->config = config_;
  std::string problem =
      ingest::apply_overrides(fields.config_overrides, &job->config, &job->preset);
  if (problem.empty())
    problem = job->config.validate();
  if (!problem.empty())
    return "bad request: config_overrides: " + problem;
  job->demonstration_bags =
      fields.demonstration_bags.empty() ? demonstration_bags_ : fields.demonstration_bags;
  job->suboptimal_bags = fields.suboptimal_bags.empty() ? suboptimal_bags_ : fields.suboptimal_bags;
  if (!fields.data_spec.empty()) {
    // the node's own spec already merged its bag lists into the defaults; a request's has not
    job->demonstration_bags.insert(job->demonstration_bags.end(),
                                   job->spec.demonstration_bags.begin(),
                                   job->spec.demonstration_bags.end());
    job->suboptimal_bags.insert(job->suboptimal_bags.end(), job->spec.suboptimal_bags.begin(),
                                job->spec.suboptimal_bags.end());
  }
  if (job->demonstration_bags.empty())
    return "bad request: no demonstration bags (demonstration_bags is empty and so is "
           "~demonstration_bags)";
  // no path: a new file in ~output_dir; a relative path: from ~output_dir (not from the node's
  // working directory, which the caller does not know); the job gets it absolute
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fields.output_path.empty() || fs::path(fields.output_path).is_relative())
    fs::create_directories(output_dir_, ec);
  job->output_path = fields.output_path.empty()
                         ? default_output_path()
                         : (fs::path(output_dir_) / fields.output_path).string();
  job->output_path = fs::absolute(job->output_path, ec).lexically_normal().string();
  // what can be checked before accepting: output path, config, that the bags open
  if (const std::string problem = ingest::check_training_request(*job); !problem.empty())
    return "bad request: " + problem;
  return "";
}

std::string TrainerNode::start_job_locked(ingest::TrainingRequest job) {
  if (busy_)
    return "busy: a training is running (" + std::string(state_name(state_)) + ", output " +
           output_path_ + ", started " +
           std::to_string(static_cast<int>((ros::WallTime::now() - started_).toSec())) +
           " s ago); call ~cancel or wait";
  if (worker_.joinable())
    worker_.join();  // the previous job has finished (busy_ is false)
  busy_ = true;
  cancel_.store(false);
  ++job_id_;
  state_ = State::kIngesting;
  progress_ = core::Progress{};
  has_weights_ = weights_final_ = false;
  started_ = ros::WallTime::now();
  output_path_ = job.output_path;
  message_.clear();
  ROS_INFO("adr trainer: training %s on %zu demonstration and %zu suboptimal bags -> %s",
           core::algorithm_name(job.config.algorithm), job.demonstration_bags.size(),
           job.suboptimal_bags.size(), job.output_path.c_str());
  worker_ = std::thread(&TrainerNode::work, this, std::move(job));
  return "";
}

bool TrainerNode::on_retrain(adr_imitation::Retrain::Request& request,
                             adr_imitation::Retrain::Response& response) {
  response.success = false;
  ingest::TrainingRequest job;
  response.message = build_job(request, &job);
  if (!response.message.empty())
    return true;
  std::unique_lock<std::mutex> lock(mutex_);
  response.message = start_job_locked(std::move(job));
  if (!response.message.empty())
    return true;
  const std::uint64_t id = job_id_;
  response.model_path = output_path_;
  if (request.return_immediately) {
    response.success = true;
    response.message = "started";
    return true;
  }
  done_.wait(lock, [&] { return finished_id_ >= id || !ros::ok(); });
  fill_answer(outcome_, response);
  return true;
}

void TrainerNode::on_goal(GoalHandle goal) {
  adr_imitation::TrainResult result;
  result.status = "rejected";
  ingest::TrainingRequest job;
  result.message = build_job(*goal.getGoal(), &job);
  if (!result.message.empty()) {
    ROS_WARN("adr trainer: goal rejected: %s", result.message.c_str());
    goal.setRejected(result, result.message);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  result.message = start_job_locked(std::move(job));
  if (!result.message.empty()) {
    goal.setRejected(result, result.message);
    return;
  }
  goal.setAccepted("training " + output_path_);
  active_goal_ = goal;
}

void TrainerNode::on_goal_cancel(GoalHandle goal) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (busy_ && active_goal_ && active_goal_->getGoalID().id == goal.getGoalID().id) {
    cancel_.store(true);
    ROS_INFO("adr trainer: goal cancelled; cancelling the training of %s", output_path_.c_str());
  }
}

bool TrainerNode::on_cancel(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!busy_) {
    response.success = false;
    response.message = "nothing to cancel: no training is running";
    return true;
  }
  cancel_.store(true);
  response.success = true;
  response.message = "cancelling the training of " + output_path_ + "; no model will be written";
  return true;
}

void TrainerNode::work(ingest::TrainingRequest request) {
  const auto on_progress = [this](const core::Progress& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = State::kTraining;
    progress_ = p;
    progress_time_ = now_seconds();
    if (p.phase == core::kPhaseWeights) {
      for (const auto& [name, value] : p.losses) {
        if (name == "weight_mean")
          weights_.mean = value;
        else if (name == "separation_auc")
          weights_.separation_auc = value;
      }
      has_weights_ = true;
    }
  };
  const auto on_log = [this](const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (line.rfind("training ", 0) == 0)
      state_ = State::kTraining;
    else if (line.rfind("saving ", 0) == 0)
      state_ = State::kSaving;
    if (line.rfind("warning: ", 0) == 0)
      ROS_WARN("adr trainer: %s", line.substr(9).c_str());
    else if (line.find('\n') == std::string::npos)
      ROS_INFO("adr trainer: %s", line.c_str());
    else
      ROS_DEBUG("adr trainer:\n%s", line.c_str());
  };
  ingest::TrainingOutcome outcome =
      ingest::run_training_job(request, on_progress, &cancel_, on_log);

  if (outcome.ok()) {
    ROS_INFO("adr trainer: %s\n%s", outcome.message.c_str(), outcome.summary.c_str());
    std_msgs::String path;
    path.data = outcome.model_path;
    model_pub_.publish(path);
  } else if (outcome.status == ingest::JobStatus::kCancelled) {
    // asked for by the user: not an error
    ROS_INFO("adr trainer: %s: %s", ingest::job_status_name(outcome.status),
             outcome.message.c_str());
  } else {
    ROS_ERROR("adr trainer: %s: %s", ingest::job_status_name(outcome.status),
              outcome.message.c_str());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = outcome.ok()                                      ? State::kSucceeded
           : outcome.status == ingest::JobStatus::kCancelled ? State::kCancelled
                                                             : State::kFailed;
  message_ = outcome.message;
  if (outcome.training.has_weight_statistics) {
    weights_ = outcome.training.weights;
    has_weights_ = weights_final_ = true;
  }
  if (active_goal_) {
    adr_imitation::TrainResult result;
    fill_answer(outcome, result);
    result.status = state_name(state_);
    result.summary = outcome.summary;
    if (outcome.ok())
      active_goal_->setSucceeded(result, outcome.message);
    else if (outcome.status == ingest::JobStatus::kCancelled)
      active_goal_->setCanceled(result, outcome.message);
    else
      active_goal_->setAborted(result, outcome.message);
    active_goal_.reset();
  }
  outcome_ = std::move(outcome);
  busy_ = false;
  finished_id_ = job_id_;
  done_.notify_all();
}

adr_imitation::TrainingProgress TrainerNode::progress_locked() {
  adr_imitation::TrainingProgress msg;
  msg.state = state_name(state_);
  msg.output_path = output_path_;
  msg.message = message_;
  const double nan = std::nan("");
  msg.eta = nan;
  msg.weight_mean = msg.weight_std = msg.weight_min = msg.weight_max = nan;
  msg.weight_separation_auc = nan;
  if (state_ == State::kTraining || state_ == State::kSaving || !progress_.phase.empty()) {
    msg.phase = progress_.phase;
    msg.step = progress_.step;
    msg.total = progress_.total;
    msg.fraction =
        progress_.total > 0 ? static_cast<double>(progress_.step) / progress_.total : 0.0;
    for (const auto& [name, value] : progress_.losses) {
      msg.loss_names.push_back(name);
      msg.loss_values.push_back(value);
    }
    // the report's ETA from its phase's own rate (phases may report alternately), less the
    // time since the report arrived
    if (busy_ && progress_.step > 0)
      msg.eta =
          std::max(0.0, core::phase_eta_seconds(progress_) - (now_seconds() - progress_time_));
  }
  if (busy_ || state_ != State::kIdle)
    msg.elapsed = (busy_ ? ros::WallTime::now() - started_ : ros::WallDuration(0)).toSec();
  msg.has_weight_statistics = has_weights_;
  if (has_weights_) {
    msg.weight_mean = weights_.mean;
    msg.weight_separation_auc = weights_.separation_auc;
    if (weights_final_) {
      msg.weight_std = weights_.std;
      msg.weight_min = weights_.min;
      msg.weight_max = weights_.max;
    }
  }
  return msg;
}

void TrainerNode::on_progress_timer(const ros::WallTimerEvent&) {
  std::optional<GoalHandle> goal;
  adr_imitation::TrainingProgress msg;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    msg = progress_locked();
    if (busy_)
      goal = active_goal_;
  }
  msg.header.stamp = ros::Time::now();
  progress_pub_.publish(msg);
  if (goal) {
    adr_imitation::TrainFeedback feedback;
    feedback.state = msg.state;
    feedback.phase = msg.phase;
    feedback.step = msg.step;
    feedback.total = msg.total;
    feedback.fraction = msg.fraction;
    feedback.loss_names = msg.loss_names;
    feedback.loss_values = msg.loss_values;
    feedback.elapsed = msg.elapsed;
    feedback.eta = msg.eta;
    goal->publishFeedback(feedback);
  }
}

}  // namespace adr_imitation::ros_trainer
