# Policy server: the ROS-free serving core, the node, its tests and benchmark.

# --- ROS-free serving logic: guards, OOD monitor, hot-swap slot, statistics ---
add_library(adr_serve
  src/serve/safety.cpp
  src/serve/ood_monitor.cpp
  src/serve/ood_worker.cpp
  src/serve/policy_slot.cpp
  src/serve/statistics.cpp
  src/serve/rate_band.cpp
  src/serve/input_monitor.cpp
  src/serve/serving_core.cpp
  src/serve/realtime.cpp)
target_include_directories(adr_serve PUBLIC include)
target_link_libraries(adr_serve PUBLIC adr_core Threads::Threads)
target_compile_options(adr_serve PRIVATE -O3)

if(CATKIN_ENABLE_TESTING)
  # plain gtests, no roscore
  catkin_add_gtest(serve_core_test test/serve/test_serving_core.cpp)
  target_link_libraries(serve_core_test adr_serve GTest::gtest_main Threads::Threads)
  catkin_add_gtest(serve_allocation_test test/serve/test_serve_allocation.cpp
                   test/common/allocation_counter.cpp)
  target_link_libraries(serve_allocation_test adr_serve GTest::gtest_main)
  catkin_add_gtest(serve_input_monitor_test test/serve/test_input_monitor.cpp)
  target_link_libraries(serve_input_monitor_test adr_serve GTest::gtest_main)
  catkin_add_gtest(serve_rate_band_test test/serve/test_rate_band.cpp)
  target_link_libraries(serve_rate_band_test adr_serve GTest::gtest_main)
  catkin_add_gtest(serve_realtime_test test/serve/test_realtime.cpp)
  target_link_libraries(serve_realtime_test adr_serve GTest::gtest_main Threads::Threads)
endif()

# --- ROS side: the PolicyServerNode adapter and the node (needs the generated messages) ---
add_library(adr_serve_ros src/ros/policy_server.cpp src/ros/policy_server_input.cpp
            src/ros/policy_server_params.cpp src/ros/policy_server_reconfigure.cpp
            src/ros/command_output.cpp)
target_include_directories(adr_serve_ros PUBLIC include)
target_link_libraries(adr_serve_ros adr_serve adr_ingest adr_ros_common ${catkin_LIBRARIES})
add_dependencies(adr_serve_ros ${${PROJECT_NAME}_EXPORTED_TARGETS})

add_executable(policy_server_node src/nodes/policy_server_node.cpp)
target_link_libraries(policy_server_node adr_serve_ros)

if(CATKIN_ENABLE_TESTING)
  # one rostest per behaviour: each .test launches the node with its parameters and runs one
  # case of serve_rostest (--gtest_filter)
  add_rostest_gtest(serve_rostest test/serve/serve_nan.test test/serve/serve_rostest.cpp)
  target_link_libraries(serve_rostest adr_core ${catkin_LIBRARIES} GTest::gtest Threads::Threads)
  target_include_directories(serve_rostest PRIVATE include)
  add_dependencies(serve_rostest policy_server_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  foreach(name wrong_length stale clamp rate_limit ood reload_good reload_truncated
          reload_dimensions reload_streaming fixed_rate data_spec)
    add_rostest(test/serve/serve_${name}.test DEPENDENCIES serve_rostest)
  endforeach()

  # the conditions of a robot's computer: threads, time jumps, model precedence, namespaces,
  # parameter mistakes, failed starts, dynamic_reconfigure, a dead input, the action rate
  add_rostest_gtest(serve_field_rostest test/serve/serve_threads.test
                    test/serve/serve_field_rostest.cpp)
  target_link_libraries(serve_field_rostest adr_core ${catkin_LIBRARIES} GTest::gtest
                        Threads::Threads)
  target_include_directories(serve_field_rostest PRIVATE include)
  target_compile_definitions(serve_field_rostest
                             PRIVATE POLICY_SERVER_BIN="$<TARGET_FILE:policy_server_node>")
  add_dependencies(serve_field_rostest policy_server_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  foreach(name time_jump model_precedence namespaces param_type param_range param_unknown
          failed_start reconfigure dead_input action_rate)
    add_rostest(test/serve/serve_${name}.test DEPENDENCIES serve_field_rostest)
  endforeach()
  # ~realtime_priority: the act path's threads SCHED_FIFO, the others not, locked memory; a
  # process without the permission stops or runs without it, saying so
  add_rostest_gtest(serve_realtime_rostest test/serve/serve_realtime.test
                    test/serve/serve_realtime_rostest.cpp)
  target_link_libraries(serve_realtime_rostest adr_serve ${catkin_LIBRARIES} GTest::gtest
                        Threads::Threads)
  target_include_directories(serve_realtime_rostest PRIVATE include)
  target_compile_definitions(serve_realtime_rostest
                             PRIVATE POLICY_SERVER_BIN="$<TARGET_FILE:policy_server_node>"
                                     SIM_NODE_BIN="$<TARGET_FILE:sim_node>")
  add_dependencies(serve_realtime_rostest policy_server_node sim_node
                   ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_rostest(test/serve/serve_realtime_refused.test DEPENDENCIES serve_realtime_rostest)
  add_rostest(test/serve/serve_realtime_sim.test DEPENDENCIES serve_realtime_rostest)
  # a robot's message types: Odometry, LaserScan and tf in, the command as the spec's type
  # (Twist, JointTrajectory, ...) out; the cases start their own servers
  add_rostest_gtest(serve_robot_types_rostest test/serve/serve_robot_types.test
                    test/serve/serve_robot_types_rostest.cpp)
  target_link_libraries(serve_robot_types_rostest adr_serve_ros ${catkin_LIBRARIES} GTest::gtest
                        Threads::Threads)
  target_include_directories(serve_robot_types_rostest PRIVATE include)
  target_compile_definitions(serve_robot_types_rostest
                             PRIVATE POLICY_SERVER_BIN="$<TARGET_FILE:policy_server_node>")
  # the Twist case also loads the server as a nodelet into the test process
  add_dependencies(serve_robot_types_rostest policy_server_node adr_nodelets
                   ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # the message pool of the zero-copy publications and the inline callback queue
  catkin_add_gtest(message_pool_test test/serve/test_message_pool.cpp)
  target_include_directories(message_pool_test PRIVATE include)
  target_link_libraries(message_pool_test ${catkin_LIBRARIES} GTest::gtest_main)
  add_dependencies(message_pool_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # the observation source of a data spec: its refusals (no roscore)
  catkin_add_gtest(policy_server_input_test test/serve/test_policy_server_input.cpp)
  target_link_libraries(policy_server_input_test adr_serve_ros GTest::gtest_main)
  add_dependencies(policy_server_input_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  catkin_add_gtest(inline_callback_queue_test test/serve/test_inline_callback_queue.cpp)
  target_link_libraries(inline_callback_queue_test adr_ros_common GTest::gtest_main
                        Threads::Threads)
endif()

if(CATKIN_ENABLE_TESTING)
  # bag replay: collect -> ingest -> train -> rosbag play --clock into the server
  add_rostest_gtest(serve_bag_replay_rostest test/serve/serve_bag_replay.test
                    test/serve/serve_bag_replay_rostest.cpp)
  target_link_libraries(serve_bag_replay_rostest adr_ingest ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(serve_bag_replay_rostest PRIVATE include)
  target_compile_definitions(serve_bag_replay_rostest PRIVATE COLLECT_BIN="$<TARGET_FILE:collect>")
  add_dependencies(serve_bag_replay_rostest policy_server_node collect
                   ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

# benchmark: in-process act() and the server over ROS (prints figures)
add_executable(serve_benchmark bench/serve_benchmark.cpp)
target_include_directories(serve_benchmark PRIVATE include)
target_link_libraries(serve_benchmark adr_serve ${catkin_LIBRARIES})
target_compile_options(serve_benchmark PRIVATE -O3)
target_compile_definitions(serve_benchmark
                           PRIVATE POLICY_SERVER_BIN="$<TARGET_FILE:policy_server_node>")
add_dependencies(serve_benchmark policy_server_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

# benchmark: the server against the C++ echo floor, quiet and under a CPU load on every core
add_executable(serve_latency_benchmark bench/serve_latency_benchmark.cpp)
target_include_directories(serve_latency_benchmark PRIVATE include)
target_link_libraries(serve_latency_benchmark adr_core adr_ros_common ${catkin_LIBRARIES})
target_compile_options(serve_latency_benchmark PRIVATE -O3)
target_compile_definitions(serve_latency_benchmark
                           PRIVATE POLICY_SERVER_BIN="$<TARGET_FILE:policy_server_node>"
                                   RESPONDER_BIN="$<TARGET_FILE:sim_responder>")
add_dependencies(serve_latency_benchmark policy_server_node sim_responder
                 ${${PROJECT_NAME}_EXPORTED_TARGETS})
