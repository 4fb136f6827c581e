// collect: runs a task with a behaviour for N seeded episodes and writes a rosbag (no roscore).
//
//   collect --task pendulum --behaviour expert --episodes 10 --seed 0 --output demos.bag
//           [--no-tf] [--max-episode-steps N]
//
// Topics and stamps: include/adr_imitation/ros/sim_bag_writer.h.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include <vector>

#include "adr_imitation/ros/sim_bag_writer.h"
#include "adr_imitation/sim/behaviour.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names)
    out += (out.empty() ? "" : ", ") + name;
  return out;
}

void usage(const char* program) {
  std::fprintf(stderr,
               "usage: %s --task <name|task.yaml> --output <file.bag> [--behaviour <name>]\n"
               "          [--episodes N] [--seed S] [--max-episode-steps N] [--no-tf]\n"
               "  behaviours: %s (default expert)\n"
               "  built-in tasks: %s\n",
               program, joined(adr_imitation::sim::behaviour_names()).c_str(),
               joined(adr_imitation::sim::builtin_task_names()).c_str());
}

bool parse_number(const std::string& text, long long& value) {
  char* end = nullptr;
  value = std::strtoll(text.c_str(), &end, 10);
  return !text.empty() && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  std::string task, output, behaviour_name = "expert";
  long long episodes = 1, seed = 0, max_steps = 0;
  bool write_tf = true;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "collect: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](const char* what, long long& out, long long minimum) {
      const std::string text = value(what);
      if (!parse_number(text, out) || out < minimum) {
        std::fprintf(stderr, "collect: %s must be an integer >= %lld, got '%s'\n", what, minimum,
                     text.c_str());
        std::exit(2);
      }
    };
    if (arg == "--task") {
      task = value("--task");
    } else if (arg == "--output") {
      output = value("--output");
    } else if (arg == "--behaviour" || arg == "--behavior") {
      behaviour_name = value("--behaviour");
    } else if (arg == "--episodes") {
      number("--episodes", episodes, 1);
    } else if (arg == "--seed") {
      number("--seed", seed, 0);
    } else if (arg == "--max-episode-steps") {
      number("--max-episode-steps", max_steps, 1);
    } else if (arg == "--no-tf") {
      write_tf = false;
    } else if (arg == "--help" || arg == "-h") {
      usage(argv[0]);
      return 0;
    } else {
      std::fprintf(stderr, "collect: unknown argument '%s'\n", arg.c_str());
      usage(argv[0]);
      return 2;
    }
  }
  if (task.empty() || output.empty()) {
    usage(argv[0]);
    return 2;
  }

  adr_imitation::ros_sim::CollectRequest request;
  request.task = task;
  request.behaviour = behaviour_name;
  request.episodes = episodes;
  request.seed = static_cast<std::uint64_t>(seed);
  request.max_episode_steps = static_cast<int>(max_steps);
  request.write_tf = write_tf;
  request.output = output;
  const auto result = adr_imitation::ros_sim::collect_bag(request);
  if (!result.ok) {
    std::fprintf(stderr, "collect: %s\n", result.error.c_str());
    return 1;
  }
  std::cout << adr_imitation::sim::format_summary(result.summary, result.task_name, behaviour_name);
  std::cout << "wrote " << output << "\n";
  return 0;
}
