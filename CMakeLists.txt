cmake_minimum_required(VERSION 3.16)
project(adr_imitation)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# the networks are unusably slow unoptimised: Release unless a build type is asked for
if(NOT CMAKE_BUILD_TYPE)
  #catkin_lint: ignore_once global_var_collision
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -march=native makes the Eigen networks several times faster (AVX2 / AVX-512) but ties the
# binaries to the build machine's CPU: a binary built on a workstation can die with SIGILL on a
# robot's older CPU. So it is opt-in; the benchmark scripts turn it on in their own workspace.
option(${PROJECT_NAME}_NATIVE_ARCH "Compile for the build machine's CPU (-march=native)" OFF)
if(${PROJECT_NAME}_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)

set(OpenGL_GL_PREFERENCE GLVND)
find_package(catkin REQUIRED COMPONENTS
  actionlib actionlib_msgs diagnostic_msgs diagnostic_updater dynamic_reconfigure geometry_msgs
  message_generation nav_msgs nodelet pluginlib rosbag roscpp rosgraph_msgs sensor_msgs std_msgs std_srvs tf2
  tf2_msgs tf2_ros trajectory_msgs visualization_msgs)
find_package(Eigen3 REQUIRED)
find_package(mujoco 2.2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
# ROS headers as system headers: their warnings are not ours
include_directories(SYSTEM ${catkin_INCLUDE_DIRS})
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()

add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES actionlib_msgs std_msgs)
# the policy server's live-tunable limits (generates adr_imitation/PolicyServerConfig.h)
generate_dynamic_reconfigure_options(cfg/PolicyServer.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES adr_core adr_sim adr_eval adr_serve adr_ingest
  CATKIN_DEPENDS actionlib actionlib_msgs diagnostic_msgs dynamic_reconfigure geometry_msgs
                 message_runtime nav_msgs nodelet rosbag roscpp rosgraph_msgs sensor_msgs std_msgs
                 std_srvs tf2 tf2_msgs tf2_ros trajectory_msgs visualization_msgs
  DEPENDS EIGEN3)

# Layer 1: the ROS-free learning core (Eigen only).
include(cmake/core.cmake)
# Layer 2: the MuJoCo simulator core (ROS-free), its node and the bag collection tool.
include(cmake/sim.cmake)
# Layers 3 and 4: bag ingestion, the training CLI and the trainer node.
include(cmake/train.cmake)
# Layers 3 and 4: the serving core (ROS-free) and the policy server node.
include(cmake/serve.cmake)
# In-process experiments, evaluation tools, the evaluator node and the pipeline test.
include(cmake/eval.cmake)
# The simulator, the policy server and the evaluator as nodelets (one plugin library).
include(cmake/nodelets.cmake)
# What `catkin_make install` puts into the install space.
include(cmake/install.cmake)

if(CATKIN_ENABLE_TESTING)
  # Every launch file parses and names packages and executables that exist (required args such
  # as evaluate.launch's model have no default; their absence is not an error here).
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch IGNORE_UNSET_ARGS)
  # the libFuzzer targets (model loader, data-spec parser, bag pre-check + ingestion), 60 s each
  add_test(NAME fuzz_smoke
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --seconds 60
                   --build ${CMAKE_BINARY_DIR}/fuzz --devel ${CATKIN_DEVEL_PREFIX})
  set_tests_properties(fuzz_smoke PROPERTIES TIMEOUT 900)
  # the install space alone: rosrun of every executable, the installed tools, evaluate.launch
  add_test(NAME install_space_test
           COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/install_space_test.sh)
  set_tests_properties(install_space_test PROPERTIES TIMEOUT 900
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # the same package built by `catkin build` (catkin-tools) in a fresh workspace, run from it
  add_test(NAME catkin_tools_test COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/catkin_tools_test.sh)
  set_tests_properties(catkin_tools_test PROPERTIES TIMEOUT 1200)
  # catkin_lint at -W2, every remaining message an error. Ignored, on purpose: unsorted_list
  # (source and target lists follow the layers and roles, not the alphabet); the two
  # exceptions of single lines are marked where they occur (#catkin_lint: ignore_once).
  add_test(NAME catkin_lint
           COMMAND /usr/bin/python3 /usr/bin/catkin_lint -W2 --strict --ignore unsorted_list
                   ${PROJECT_SOURCE_DIR})
  # every ROS command line of the documents against a running system
  add_test(NAME documented_commands_test
           COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/documented_commands_test.sh)
  set_tests_properties(documented_commands_test PROPERTIES TIMEOUT 600
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # what the launch files set up (clear_params, no bonds, the template, rviz:=true)
  add_test(NAME launch_files_test COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/launch_files_test.sh)
  set_tests_properties(launch_files_test PROPERTIES ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # the multi-machine recipe on two network namespaces (root: ip netns)
  add_test(NAME multi_machine_test COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/multi_machine_test.sh)
  set_tests_properties(multi_machine_test PROPERTIES TIMEOUT 300
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # rosdep/adr_imitation.yaml maps the mujoco key to Debian's libmujoco-dev
  add_test(NAME rosdep_rule_test COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/rosdep_rule_test.sh)
  # scripts/setup.sh keeps the user's ROS_HOSTNAME / ROS_IP / ROS_MASTER_URI
  add_test(NAME setup_environment_test
           COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/setup_environment_test.sh)
  set_tests_properties(setup_environment_test PROPERTIES
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # every node's --help names real parameters: each `_name:=` it shows starts the node, and
  # none is reported unknown
  add_test(NAME node_help_params_test
           COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/node_help_params_test.sh)
  set_tests_properties(node_help_params_test PROPERTIES TIMEOUT 120
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # Formatting is part of the test suite: a file that clang-format would change fails CI.
  add_test(NAME clang_format_check
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
