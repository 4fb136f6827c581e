#include "adr_imitation/ros/parameter_reader.h"

#include <ros/param.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace adr_imitation::ros_params {

namespace {

const char* type_name(const XmlRpc::XmlRpcValue& value) {
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return "a boolean";
    case XmlRpc::XmlRpcValue::TypeInt:
      return "an integer";
    case XmlRpc::XmlRpcValue::TypeDouble:
      return "a number";
    case XmlRpc::XmlRpcValue::TypeString:
      return "a string";
    case XmlRpc::XmlRpcValue::TypeArray:
      return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct:
      return "a dictionary";
    default:
      return "a value of another type";
  }
}

// the value as YAML would show it (for messages)
std::string shown(XmlRpc::XmlRpcValue& value) {
  std::string text;
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeString:
      return "'" + static_cast<std::string>(value) + "'";
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(value) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(value));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      std::ostringstream out;
      out << static_cast<double>(value);
      return out.str();
    }
    default:
      text = value.toXml();
      return text.size() > 60 ? text.substr(0, 60) + "..." : text;
  }
}

bool is_number(const XmlRpc::XmlRpcValue& value) {
  return value.getType() == XmlRpc::XmlRpcValue::TypeInt ||
         value.getType() == XmlRpc::XmlRpcValue::TypeDouble;
}

double number(XmlRpc::XmlRpcValue& value) {
  return value.getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(value)
                                                         : static_cast<double>(value);
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string nearest_name(const std::string& name, const std::set<std::string>& candidates) {
  std::string best;
  // a name cut short at a word ("model" for "model_path") first, the shortest such
  for (const auto& candidate : candidates) {
    if (candidate.size() > name.size() + 1 && candidate.compare(0, name.size(), name) == 0 &&
        candidate[name.size()] == '_' && (best.empty() || candidate.size() < best.size())) {
      best = candidate;
    }
  }
  if (!best.empty())
    return best;
  std::size_t best_distance = 4;
  for (const auto& candidate : candidates) {
    const std::size_t distance = edit_distance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

ParameterReader::ParameterReader(const ros::NodeHandle& private_node) : node_(private_node) {}

void ParameterReader::fail(const std::string& message) {
  if (error_.empty())
    error_ = message;
}

bool ParameterReader::fetch(const std::string& name, void* out) {
  known_.insert(name);
  if (!error_.empty() || !node_.hasParam(name))
    return false;
  return node_.getParam(name, *static_cast<XmlRpc::XmlRpcValue*>(out));
}

bool ParameterReader::get(const std::string& name, std::string* value) {
  XmlRpc::XmlRpcValue raw;
  if (!fetch(name, &raw))
    return false;
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeString) {
    fail("~" + name + " must be a string, got " + type_name(raw) + " (" + shown(raw) + ")");
    return false;
  }
  *value = static_cast<std::string>(raw);
  return true;
}

bool ParameterReader::get(const std::string& name, double* value) {
  XmlRpc::XmlRpcValue raw;
  if (!fetch(name, &raw))
    return false;
  if (!is_number(raw)) {
    fail("~" + name + " must be a number, got " + type_name(raw) + " (" + shown(raw) + ")");
    return false;
  }
  *value = number(raw);
  return true;
}

bool ParameterReader::get(const std::string& name, int* value) {
  XmlRpc::XmlRpcValue raw;
  if (!fetch(name, &raw))
    return false;
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeInt) {
    fail("~" + name + " must be an integer, got " + type_name(raw) + " (" + shown(raw) + ")");
    return false;
  }
  *value = static_cast<int>(raw);
  return true;
}

bool ParameterReader::get(const std::string& name, bool* value) {
  XmlRpc::XmlRpcValue raw;
  if (!fetch(name, &raw))
    return false;
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeBoolean) {
    fail("~" + name + " must be true or false, got " + type_name(raw) + " (" + shown(raw) + ")");
    return false;
  }
  *value = static_cast<bool>(raw);
  return true;
}

bool ParameterReader::get_list(const std::string& name, std::vector<double>* values) {
  XmlRpc::XmlRpcValue raw;
  if (!fetch(name, &raw))
    return false;
  if (is_number(raw)) {
    values->assign(1, number(raw));
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray) {
    fail("~" + name + " must be a number or a list of numbers, got " + type_name(raw) + " (" +
         shown(raw) + ")");
    return false;
  }
  std::vector<double> out;
  for (int i = 0; i < raw.size(); ++i) {
    if (!is_number(raw[i])) {
      fail("~" + name + "[" + std::to_string(i) + "] must be a number, got " + type_name(raw[i]) +
           " (" + shown(raw[i]) + ")");
      return false;
    }
    out.push_back(number(raw[i]));
  }
  *values = std::move(out);
  return true;
}

bool ParameterReader::get_list(const std::string& name, std::vector<std::string>* values) {
  XmlRpc::XmlRpcValue raw;
  if (!fetch(name, &raw))
    return false;
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeString) {
    values->assign(1, static_cast<std::string>(raw));
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray) {
    fail("~" + name + " must be a string or a list of strings, got " + type_name(raw) + " (" +
         shown(raw) + ")");
    return false;
  }
  std::vector<std::string> out;
  for (int i = 0; i < raw.size(); ++i) {
    if (raw[i].getType() != XmlRpc::XmlRpcValue::TypeString) {
      fail("~" + name + "[" + std::to_string(i) + "] must be a string, got " + type_name(raw[i]) +
           " (" + shown(raw[i]) + ")");
      return false;
    }
    out.push_back(static_cast<std::string>(raw[i]));
  }
  *values = std::move(out);
  return true;
}

std::string at_least_error(const std::string& name, double value, double bound, bool strict,
                           const std::string& note) {
  if (std::isfinite(value) && (strict ? value > bound : value >= bound))
    return {};
  std::ostringstream out;
  out << "~" << name << " must be " << (strict ? "> " : ">= ") << bound << note << ", got "
      << value;
  return out.str();
}

bool ParameterReader::require_at_least(const std::string& name, double value, double bound,
                                       bool strict, const std::string& note) {
  if (!ok())
    return false;
  if (const std::string error = at_least_error(name, value, bound, strict, note); !error.empty())
    fail(error);
  return ok();
}

bool ParameterReader::require_at_least(const std::string& name, int value, int bound,
                                       const std::string& note) {
  if (!ok())
    return false;
  if (value < bound) {
    fail("~" + name + " must be >= " + std::to_string(bound) + note + ", got " +
         std::to_string(value));
  }
  return ok();
}

std::vector<std::string> ParameterReader::unknown() const {
  std::vector<std::string> names;
  std::vector<std::string> all;
  if (!ros::param::getParamNames(all))
    return names;
  std::string prefix = node_.getNamespace();
  if (prefix.empty() || prefix.back() != '/')
    prefix += '/';
  for (const auto& full : all) {
    if (full.compare(0, prefix.size(), prefix) != 0)
      continue;
    const std::string rest = full.substr(prefix.size());
    const std::string first = rest.substr(0, rest.find('/'));
    if (!first.empty() && known_.count(first) == 0 &&
        std::find(names.begin(), names.end(), first) == names.end()) {
      names.push_back(first);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string ParameterReader::describe_unknown(const std::string& name) const {
  const std::string nearest = nearest_name(name, known_);
  return "unknown parameter ~" + name +
         (nearest.empty() ? std::string(" (ignored)") : " (did you mean ~" + nearest + "?)");
}

std::vector<std::string> ParameterReader::unknown_reports() const {
  std::vector<std::string> lines;
  for (const auto& name : unknown())
    lines.push_back(describe_unknown(name));
  return lines;
}

}  // namespace adr_imitation::ros_params
