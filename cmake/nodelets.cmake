# Layer 4: SimNode, PolicyServerNode and EvaluatorNode as nodelets, in one plugin library
# (nodelet_plugins.xml declares the classes; package.xml exports the file). Debian's pluginlib
# puts its headers under include/pluginlib/.
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_list_macros.hpp PATH_SUFFIXES pluginlib)
add_library(adr_nodelets src/nodelets/nodelets.cpp)
target_include_directories(adr_nodelets PUBLIC include)
target_include_directories(adr_nodelets SYSTEM PRIVATE ${PLUGINLIB_INCLUDE_DIR})
target_link_libraries(adr_nodelets adr_sim_ros adr_serve_ros adr_eval_ros ${catkin_LIBRARIES})
add_dependencies(adr_nodelets ${${PROJECT_NAME}_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  # The simulator's and the server's rostests once more with the node under test as a nodelet
  # in a manager (the same .test files, use_nodelets:=true). The server's field tests stay node
  # only: they check the process itself (its exit code, its threads) or start their own.
  foreach(name nan wrong_length stale clamp rate_limit ood reload_good reload_truncated
          reload_dimensions reload_streaming fixed_rate data_spec)
    add_rostest(test/serve/serve_${name}.test ARGS use_nodelets:=true
                DEPENDENCIES serve_rostest adr_nodelets)
  endforeach()
  # ~realtime_priority in a manager: the manager's threads
  add_rostest(test/serve/serve_realtime.test ARGS use_nodelets:=true
              DEPENDENCIES serve_realtime_rostest adr_nodelets)
  foreach(name node realtime command late_listener)
    add_rostest(test/sim/sim_${name}.test ARGS use_nodelets:=true
                DEPENDENCIES sim_${name}_rostest adr_nodelets)
  endforeach()
  add_rostest(test/pipeline/pipeline.test ARGS use_nodelets:=true
              DEPENDENCIES pipeline_rostest adr_nodelets)
  # declared_nodelets, node and nodelet modes equal to 1e-9, a manager of the user's
  add_test(NAME nodelet_test COMMAND ${PROJECT_SOURCE_DIR}/test/scripts/nodelet_test.sh)
  set_tests_properties(nodelet_test PROPERTIES TIMEOUT 600
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
endif()

# the nodelets against separate processes (prints figures; bench/nodelet_benchmark.cpp)
add_executable(nodelet_benchmark bench/nodelet_benchmark.cpp)
target_include_directories(nodelet_benchmark PRIVATE include)
target_link_libraries(nodelet_benchmark adr_eval adr_core adr_ros_common ${catkin_LIBRARIES})
target_compile_options(nodelet_benchmark PRIVATE -O3)
target_compile_definitions(nodelet_benchmark PRIVATE
                           POLICY_SERVER_BIN="$<TARGET_FILE:policy_server_node>"
                           SIM_NODE_BIN="$<TARGET_FILE:sim_node>"
                           RESPONDER_BIN="$<TARGET_FILE:sim_responder>")
add_dependencies(nodelet_benchmark adr_nodelets policy_server_node sim_node sim_responder
                 ${${PROJECT_NAME}_EXPORTED_TARGETS})
