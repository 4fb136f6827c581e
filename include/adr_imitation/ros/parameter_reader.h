// Typed, checked reading of a node's private parameters, the way a released driver validates
// them: a value of the wrong type is an error that names the parameter and what it got, and
// every private parameter the node never asked for is reported by name (with the nearest
// known name, for a misspelling).
//
//   ParameterReader reader(ros::NodeHandle("~"));
//   reader.get("rate", &rate);                 // absent: rate keeps its default
//   reader.require_at_least("rate", rate, 0.0, false);
//   if (!reader.ok()) fail(reader.error());
//   for (const auto& line : reader.unknown_reports()) warn(line);
// Every node of the package (simulator, policy server, trainer, evaluator, pipeline) reads its
// parameters this way.
#pragma once

#include <ros/node_handle.h>

#include <set>
#include <string>
#include <vector>

namespace adr_imitation::ros_params {

class ParameterReader {
 public:
  explicit ParameterReader(const ros::NodeHandle& private_node);

  /// Each get() marks `name` as known. When the parameter is set, it is read into `value` and
  /// true is returned; a value of another type sets the error (and returns false); an absent
  /// parameter leaves `value` untouched and returns false. Nothing is read after an error.
  bool get(const std::string& name, std::string* value);
  /// A number: an integer or a floating-point value.
  bool get(const std::string& name, double* value);
  /// An integer (a floating-point value is an error).
  bool get(const std::string& name, int* value);
  bool get(const std::string& name, bool* value);
  /// A list of numbers, or one number (read as a list of one).
  bool get_list(const std::string& name, std::vector<double>* values);
  /// A list of strings, or one string (read as a list of one).
  bool get_list(const std::string& name, std::vector<std::string>* values);
  /// Marks names as known without reading them (parameters another component owns).
  void declare(const std::string& name) { known_.insert(name); }

  /// Range checks: set the error "~name must be ..." when `value` is not finite or below the
  /// bound (`strict`: must exceed it). Return ok().
  bool require_at_least(const std::string& name, double value, double bound, bool strict,
                        const std::string& note = "");
  bool require_at_least(const std::string& name, int value, int bound,
                        const std::string& note = "");
  /// (a note given as a literal: not taken for the double overload's `strict`)
  bool require_at_least(const std::string& name, int value, int bound, const char* note) {
    return require_at_least(name, value, bound, std::string(note));
  }
  /// Sets the error (the first one wins).
  void fail(const std::string& message);

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  /// Private parameters (first name component below the private namespace) never passed to
  /// get() or declare(), sorted.
  std::vector<std::string> unknown() const;
  /// "unknown parameter ~stale_timout (did you mean ~stale_timeout?)".
  std::string describe_unknown(const std::string& name) const;
  /// describe_unknown() of every name unknown() lists: the lines a node logs (WARN) at start.
  std::vector<std::string> unknown_reports() const;

 private:
  bool fetch(const std::string& name, void* value);

  ros::NodeHandle node_;
  std::set<std::string> known_;
  std::string error_;
};

/// The rule of ParameterReader::require_at_least() for a value that comes from elsewhere (a
/// dynamic_reconfigure request): "" when `value` is finite and >= `bound` (> with `strict`),
/// else the same message, "~name must be >= bound<note>, got value".
std::string at_least_error(const std::string& name, double value, double bound, bool strict,
                           const std::string& note = "");

/// The candidate `name` is cut short of at a word boundary ("model" -> "model_path"; the
/// shortest when several), else the closest of `candidates` by edit distance, or "" when none
/// is within 3 edits.
std::string nearest_name(const std::string& name, const std::set<std::string>& candidates);

}  // namespace adr_imitation::ros_params
