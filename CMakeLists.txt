cmake_minimum_required(VERSION 3.16)
project(adr_imitation)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The package is built from source on the machine that runs it; AVX-512/AVX2 make the Eigen
# networks several times faster. Turn off to build binaries that move between machines.
option(ADR_NATIVE_ARCH "Compile for the build machine's CPU (-march=native)" ON)
if(ADR_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)

set(OpenGL_GL_PREFERENCE GLVND)
find_package(catkin REQUIRED COMPONENTS
  roscpp rosbag std_msgs std_srvs sensor_msgs geometry_msgs visualization_msgs rosgraph_msgs
  diagnostic_msgs diagnostic_updater dynamic_reconfigure tf2 tf2_ros tf2_msgs actionlib
  actionlib_msgs message_generation)
find_package(Eigen3 REQUIRED)
find_package(mujoco 2.2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs actionlib_msgs)
# the policy server's live-tunable limits (generates adr_imitation/PolicyServerConfig.h)
generate_dynamic_reconfigure_options(cfg/PolicyServer.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES adr_core adr_sim adr_eval adr_serve adr_ingest
  CATKIN_DEPENDS roscpp rosbag std_msgs sensor_msgs geometry_msgs dynamic_reconfigure actionlib_msgs
                 message_runtime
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
  # scripts/setup.sh keeps the user's ROS_HOSTNAME / ROS_IP / ROS_MASTER_URI
  add_test(NAME setup_environment_test
           COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/setup_environment_test.sh)
  set_tests_properties(setup_environment_test PROPERTIES
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # Formatting is part of the test suite: a file that clang-format would change fails CI.
  add_test(NAME clang_format_check
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
