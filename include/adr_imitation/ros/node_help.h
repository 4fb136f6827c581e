// --help for the nodes: `rosrun adr_imitation sim_node --help` prints what the node does, its
// topics, services and parameters, and exits 0 without contacting a ROS master.
#pragma once

#include <cstdio>
#include <cstring>

namespace adr_imitation::ros_common {

/// True when argv holds "--help" or "-h"; then `usage` has been printed to stdout.
inline bool print_help_if_asked(int argc, char** argv, const char* usage) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(usage, stdout);
      return true;
    }
  }
  return false;
}

}  // namespace adr_imitation::ros_common
