# MuJoCo simulator core, its tools and tests.

# --- Layer 2: the ROS-free simulator core (MuJoCo + Eigen + yaml-cpp) ---
add_library(adr_sim
  src/sim/mujoco_handles.cpp
  src/sim/task_spec.cpp
  src/sim/environment.cpp
  src/sim/environment_resolve.cpp
  src/sim/behaviour.cpp
  src/sim/experts/expert_helpers.cpp
  src/sim/experts/pendulum_swingup.cpp
  src/sim/experts/cartpole_swingup.cpp
  src/sim/experts/reacher_jacobian_pd.cpp
  src/sim/experts/mobile_base_navigation.cpp
  src/sim/experts/registry.cpp
  src/sim/rollout.cpp
  src/sim/builtin_tasks.cpp)
target_include_directories(adr_sim PUBLIC include)
target_include_directories(adr_sim SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_link_libraries(adr_sim PRIVATE ${CMAKE_DL_LIBS})
# the built-in tasks are found beside the library at run time (sim/builtin_tasks.h): in the
# devel space share/adr_imitation/tasks links to the package's tasks/
file(MAKE_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/tasks
     ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/tasks SYMBOLIC)
target_link_libraries(adr_sim PUBLIC mujoco::mujoco yaml-cpp)

# measures reference returns and behaviour scores of a task (tasks/*/task.yaml)
add_executable(sim_reference_returns src/tools/collect_reference_returns.cpp)
target_link_libraries(sim_reference_returns adr_sim)

if(CATKIN_ENABLE_TESTING)
  # plain gtests of the simulator core (no roscore)
  catkin_add_gtest(sim_environment_test test/sim/sim_environment_test.cpp
                   test/common/allocation_counter.cpp)
  target_link_libraries(sim_environment_test adr_sim GTest::gtest_main)
  target_compile_definitions(sim_environment_test PRIVATE ADR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  catkin_add_gtest(sim_tasks_test test/sim/sim_tasks_test.cpp)
  target_link_libraries(sim_tasks_test adr_sim GTest::gtest_main)
endif()

# --- ROS plumbing shared by the runtime nodes: the inline callback queue, the checked parameter
# reader every node reads its private parameters with, the wall-clock warning throttle ---
add_library(adr_ros_common src/ros/inline_callback_queue.cpp src/ros/parameter_reader.cpp
            src/ros/throttle.cpp)
target_include_directories(adr_ros_common PUBLIC include)
target_link_libraries(adr_ros_common ${catkin_LIBRARIES})

# --- ROS side: message helpers and the SimNode adapter (needs the generated messages) ---
add_library(adr_sim_ros src/ros/sim_ros.cpp src/ros/sim_node.cpp src/ros/sim_bag_writer.cpp
  src/ros/robot_topics.cpp)
target_include_directories(adr_sim_ros PUBLIC include)
target_include_directories(adr_sim_ros SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
# adr_serve: serve/realtime.h, the scheduling and memory locking of ~realtime_priority
target_link_libraries(adr_sim_ros adr_sim adr_serve adr_ros_common ${catkin_LIBRARIES})
add_dependencies(adr_sim_ros ${${PROJECT_NAME}_EXPORTED_TARGETS})

# the simulator node (thin main)
add_executable(sim_node src/nodes/sim_node.cpp)
target_link_libraries(sim_node adr_sim_ros)
add_dependencies(sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

# collect bags from the simulator without a roscore
add_executable(collect src/tools/collect.cpp)
target_link_libraries(collect adr_sim_ros)
add_dependencies(collect ${${PROJECT_NAME}_EXPORTED_TARGETS})

# a constant-action C++ policy for the rostests and the benchmark (installed: it smoke-tests a
# simulator without a trained model)
add_executable(sim_responder test/sim/sim_responder.cpp)
target_include_directories(sim_responder PRIVATE include)
target_link_libraries(sim_responder ${catkin_LIBRARIES})
add_dependencies(sim_responder ${${PROJECT_NAME}_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  # the collect CLI end to end (no roscore): bag contents, stamps, `rosbag info`
  catkin_add_gtest(sim_collect_test test/sim/sim_collect_test.cpp)
  target_link_libraries(sim_collect_test adr_sim ${catkin_LIBRARIES} GTest::gtest_main)
  target_include_directories(sim_collect_test PRIVATE include)
  target_compile_definitions(sim_collect_test PRIVATE COLLECT_BIN="$<TARGET_FILE:collect>")
  add_dependencies(sim_collect_test collect ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

if(CATKIN_ENABLE_TESTING)
  # the node in lockstep against the responder: episodes, NaN counting, tf, clock, services
  add_rostest_gtest(sim_node_rostest test/sim/sim_node.test test/sim/sim_node_rostest.cpp)
  target_link_libraries(sim_node_rostest adr_sim ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(sim_node_rostest PRIVATE include)
  add_dependencies(sim_node_rostest sim_node sim_responder ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

if(CATKIN_ENABLE_TESTING)
  # a listener of the episode results that subscribes late misses none (the first episode
  # waits for it)
  add_rostest_gtest(sim_late_listener_rostest test/sim/sim_late_listener.test
                    test/sim/sim_late_listener_rostest.cpp)
  target_link_libraries(sim_late_listener_rostest ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(sim_late_listener_rostest PRIVATE include)
  add_dependencies(sim_late_listener_rostest sim_node sim_responder
                   ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

if(CATKIN_ENABLE_TESTING)
  # the node in real time: rate, measured real-time factor, bad commands
  add_rostest_gtest(sim_realtime_rostest test/sim/sim_realtime.test test/sim/sim_realtime_rostest.cpp)
  target_link_libraries(sim_realtime_rostest ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(sim_realtime_rostest PRIVATE include)
  add_dependencies(sim_realtime_rostest sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

# benchmark: Environment::step vs bare mj_step, and lockstep steps/s through ROS
add_executable(sim_benchmark bench/sim_benchmark.cpp)
target_link_libraries(sim_benchmark adr_sim_ros)
target_compile_definitions(sim_benchmark PRIVATE RESPONDER_BIN="$<TARGET_FILE:sim_responder>")
add_dependencies(sim_benchmark sim_responder ${${PROJECT_NAME}_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  # the node answered with Float64MultiArray, auto_reset off, reset continuing the seed sequence
  add_rostest_gtest(sim_command_rostest test/sim/sim_command.test test/sim/sim_command_rostest.cpp)
  target_link_libraries(sim_command_rostest ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(sim_command_rostest PRIVATE include)
  add_dependencies(sim_command_rostest sim_node sim_responder ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

if(CATKIN_ENABLE_TESTING)
  # a robot task's standard messages, composed by its shipped data spec, are its in-process
  # observation
  catkin_add_gtest(robot_topics_test test/sim/robot_topics_test.cpp)
  target_link_libraries(robot_topics_test adr_sim_ros adr_ingest GTest::gtest_main)
  add_dependencies(robot_topics_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()
