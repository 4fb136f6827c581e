# Layer 2b and 4: in-process experiments (core + sim, ROS-free), the evaluation tools and
# node, and the end-to-end pipeline test.

add_library(adr_eval src/eval/experiment.cpp src/eval/sweep.cpp)
target_include_directories(adr_eval PUBLIC include)
target_link_libraries(adr_eval adr_core adr_sim)

add_executable(adr_benchmark src/tools/benchmark.cpp)
target_link_libraries(adr_benchmark adr_eval)

# the evaluator node: collects episode results of a closed-loop run and writes the scores (the
# class in a library of its own, shared by the executable and the nodelet)
add_library(adr_eval_ros src/ros/evaluator_node.cpp)
target_include_directories(adr_eval_ros PUBLIC include)
target_link_libraries(adr_eval_ros adr_eval adr_ros_common ${catkin_LIBRARIES})
add_dependencies(adr_eval_ros ${${PROJECT_NAME}_EXPORTED_TARGETS})
add_executable(evaluator_node src/nodes/evaluator_node.cpp)
target_link_libraries(evaluator_node adr_eval_ros)

# closed-loop evaluation of model files in-process
add_executable(adr_evaluate src/tools/evaluate.cpp)
target_link_libraries(adr_evaluate adr_eval)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(eval_experiment_test test/eval/test_experiment.cpp)
  target_link_libraries(eval_experiment_test adr_eval GTest::gtest_main)
  catkin_add_gtest(eval_sweep_test test/eval/test_sweep.cpp)
  target_link_libraries(eval_sweep_test adr_eval GTest::gtest_main)
  # the CI guard of the default algorithm's closed-loop quality (about 2 minutes on 2 cores)
  catkin_add_gtest(default_algorithm_test test/eval/test_default_algorithm.cpp TIMEOUT 900)
  target_link_libraries(default_algorithm_test adr_eval GTest::gtest_main)
endif()

if(CATKIN_ENABLE_TESTING)
  # the whole pipeline (collect -> train -> serve -> evaluate through ROS) on a tiny config
  add_test(NAME pipeline_test COMMAND ${PROJECT_SOURCE_DIR}/test/pipeline/pipeline_test.sh)
  set_tests_properties(pipeline_test PROPERTIES TIMEOUT 600
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # a robot that publishes like a real one: demonstrations by `rosbag record` of its standard
  # topics, trained from them only, evaluated through /cmd_vel
  add_test(NAME robot_topics_test COMMAND ${PROJECT_SOURCE_DIR}/test/pipeline/robot_topics_test.sh)
  set_tests_properties(robot_topics_test PROPERTIES TIMEOUT 600
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # the benchmark command (table, metrics, bar and learning-curve charts) on a tiny config
  add_test(NAME benchmark_test COMMAND ${PROJECT_SOURCE_DIR}/test/pipeline/benchmark_test.sh)
  # the scripts find the binaries of this build's workspace, whatever the caller's ADR_WS
  set_tests_properties(benchmark_test PROPERTIES TIMEOUT 300
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
  # the same sweep as a Slurm job array on a single-node Slurm of the test's own (slurm-wlm and
  # munge from Debian): a killed cell, the resume, and rows equal to the local run's
  add_test(NAME slurm_sweep_test COMMAND ${PROJECT_SOURCE_DIR}/test/pipeline/slurm_sweep_test.sh)
  set_tests_properties(slurm_sweep_test PROPERTIES TIMEOUT 600
                       ENVIRONMENT "ADR_WS=${CATKIN_DEVEL_PREFIX}/..")
endif()

# the pipeline node: drives collect -> train -> serve -> evaluate in one roslaunch
add_executable(pipeline_node src/nodes/pipeline_node.cpp src/ros/pipeline_node.cpp)
target_include_directories(pipeline_node PRIVATE include)
target_link_libraries(pipeline_node adr_sim_ros ${catkin_LIBRARIES})
add_dependencies(pipeline_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  add_rostest_gtest(pipeline_rostest test/pipeline/pipeline.test test/pipeline/pipeline_rostest.cpp)
  target_include_directories(pipeline_rostest PRIVATE include)
  target_link_libraries(pipeline_rostest adr_eval ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(pipeline_rostest ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

# an example policy node in Python (the lockstep contract for any policy), installed for rosrun
catkin_install_python(PROGRAMS examples/python_policy_node.py
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # evaluate.launch with policy_server:=false, driven by the Python example node
  add_rostest_gtest(external_policy_rostest test/eval/external_policy.test
                    test/eval/external_policy_rostest.cpp)
  target_link_libraries(external_policy_rostest ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(external_policy_rostest sim_node evaluator_node
                   ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

# every node reads its private parameters with ros_params::ParameterReader (adr_ros_common); the
# trainer's library is declared in train.cmake
target_link_libraries(adr_trainer_ros adr_ros_common)

if(CATKIN_ENABLE_TESTING)
  # the parameter checks of the simulator, the trainer, the evaluator and the pipeline node (the
  # server's are serve_param_*): one .test per node, each case starting its node itself
  add_rostest_gtest(node_params_rostest test/sim/sim_params.test
                    test/common/node_params_rostest.cpp)
  target_link_libraries(node_params_rostest ${catkin_LIBRARIES} GTest::gtest)
  target_compile_definitions(node_params_rostest PRIVATE
                             SIM_NODE_BIN="$<TARGET_FILE:sim_node>"
                             TRAINER_NODE_BIN="$<TARGET_FILE:trainer_node>"
                             EVALUATOR_NODE_BIN="$<TARGET_FILE:evaluator_node>"
                             PIPELINE_NODE_BIN="$<TARGET_FILE:pipeline_node>")
  add_dependencies(node_params_rostest sim_node trainer_node evaluator_node pipeline_node
                   ${${PROJECT_NAME}_EXPORTED_TARGETS})
  foreach(test test/trainer/trainer_params.test test/eval/evaluator_params.test
          test/pipeline/pipeline_params.test)
    add_rostest(${test} DEPENDENCIES node_params_rostest)
  endforeach()
endif()
