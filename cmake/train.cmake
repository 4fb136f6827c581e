# ROS adapters, nodes and tools of the offline trainer.

# --- Layer 3: bag ingestion, data spec, observation composer, the training job ---
# (the composer is shared with the policy server: link adr_ingest to reuse it)
add_library(adr_ingest
  src/ingest/data_spec.cpp
  src/ingest/data_spec_parse.cpp
  src/ingest/observation_composer.cpp
  src/ingest/action_extractor.cpp
  src/ingest/transform_lookup.cpp
  src/ingest/bag_check.cpp
  src/ingest/bag_ingest.cpp
  src/ingest/bag_ingest_read.cpp
  src/ingest/bag_ingest_pairing.cpp
  src/ingest/bag_ingest_episodes.cpp
  src/ingest/bag_ingest_report.cpp
  src/ingest/drop_limits.cpp
  src/ingest/training_job.cpp)
target_include_directories(adr_ingest PUBLIC include)
target_link_libraries(adr_ingest PUBLIC adr_core yaml-cpp ${catkin_LIBRARIES} roslz4 bz2)
target_compile_options(adr_ingest PRIVATE -O2)
add_dependencies(adr_ingest ${${PROJECT_NAME}_EXPORTED_TARGETS})

# the training CLI (no roscore): bags -> model file
add_executable(adr_train src/tools/train.cpp)
target_link_libraries(adr_train adr_ingest)
add_dependencies(adr_train ${${PROJECT_NAME}_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  # ingestion: collected bags, hand-written bags, every fault, corrupted bags, the composer
  catkin_add_gtest(ingest_test test/ingest/ingest_test.cpp)
  target_link_libraries(ingest_test adr_ingest GTest::gtest_main)
  target_compile_definitions(ingest_test PRIVATE COLLECT_BIN="$<TARGET_FILE:collect>")
  add_dependencies(ingest_test collect ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # the data spec's parser: its errors, its normal form read back, the template
  catkin_add_gtest(data_spec_test test/ingest/data_spec_test.cpp)
  target_link_libraries(data_spec_test adr_ingest GTest::gtest_main)
  target_compile_definitions(data_spec_test PRIVATE SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(data_spec_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # faults that used to pass as others: a wrong index time, a `dim` that does not fit the bag
  catkin_add_gtest(ingest_index_test test/ingest/ingest_index_test.cpp)
  target_link_libraries(ingest_index_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_index_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # the geometry component table: every field name the data spec accepts, the composer extracts
  catkin_add_gtest(ingest_message_fields_test test/ingest/message_fields_test.cpp)
  target_link_libraries(ingest_message_fields_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_message_fields_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # the robot message types in recorded bags (test/ingest/robot_bags.h), as observation sources:
  # a mobile base by hand, LaserScan by REP 117, changing ray counts, Twist, Wrench, Joy
  catkin_add_gtest(ingest_robot_sources_test test/ingest/robot_sources_test.cpp)
  target_link_libraries(ingest_robot_sources_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_robot_sources_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # tf sources: a slow tf, a gap, a tree that is not connected, a frame that never appears
  catkin_add_gtest(ingest_robot_tf_test test/ingest/robot_tf_test.cpp)
  target_link_libraries(ingest_robot_tf_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_robot_tf_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # every action type: TwistStamped, JointState, JointTrajectory, a Joy label
  catkin_add_gtest(ingest_robot_actions_test test/ingest/robot_actions_test.cpp)
  target_link_libraries(ingest_robot_actions_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_robot_actions_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # the robot types in the data spec: the normal form of every new type, an old spec's, errors
  catkin_add_gtest(ingest_robot_spec_test test/ingest/robot_spec_test.cpp)
  target_link_libraries(ingest_robot_spec_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_robot_spec_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # corrupted robot-type messages in a bag: refused as corrupted, never a crash
  catkin_add_gtest(ingest_robot_corrupted_test test/ingest/robot_corrupted_test.cpp)
  target_link_libraries(ingest_robot_corrupted_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_robot_corrupted_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # episode splitting per role in the data spec: parsing, its errors, ingestion
  catkin_add_gtest(ingest_episode_roles_test test/ingest/episode_roles_test.cpp)
  target_link_libraries(ingest_episode_roles_test adr_ingest GTest::gtest_main)
  add_dependencies(ingest_episode_roles_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # one training job from bags: absolute paths in the answer, the model's CRC-32 in the report
  # and the CSVs, unique metric names, the checks run before ingestion
  catkin_add_gtest(training_job_test test/trainer/training_job_test.cpp)
  target_link_libraries(training_job_test adr_ingest GTest::gtest_main)
  add_dependencies(training_job_test ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

if(CATKIN_ENABLE_TESTING)
  # adr_train end to end: model produced, loads, beats random; failures leave the model intact
  catkin_add_gtest(train_cli_test test/trainer/train_cli_test.cpp)
  target_link_libraries(train_cli_test adr_ingest adr_sim GTest::gtest_main)
  target_compile_definitions(train_cli_test PRIVATE COLLECT_BIN="$<TARGET_FILE:collect>"
                             TRAIN_BIN="$<TARGET_FILE:adr_train>" SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(train_cli_test collect adr_train ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

# --- the trainer node: ~retrain, ~cancel, ~progress, ~model_updates ---
add_library(adr_trainer_ros src/ros/trainer_node.cpp)
target_include_directories(adr_trainer_ros PUBLIC include)
target_link_libraries(adr_trainer_ros adr_ingest ${catkin_LIBRARIES} Threads::Threads)
add_dependencies(adr_trainer_ros ${${PROJECT_NAME}_EXPORTED_TARGETS})

add_executable(trainer_node src/nodes/trainer_node.cpp)
target_link_libraries(trainer_node adr_trainer_ros)
add_dependencies(trainer_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

if(CATKIN_ENABLE_TESTING)
  # the node through ROS: retrain + progress + model_updates, busy, cancel, bad requests
  add_rostest_gtest(trainer_node_rostest test/trainer/trainer_node.test
                    test/trainer/trainer_node_rostest.cpp)
  target_link_libraries(trainer_node_rostest adr_core ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(trainer_node_rostest PRIVATE include)
  target_compile_definitions(trainer_node_rostest PRIVATE COLLECT_BIN="$<TARGET_FILE:collect>")
  add_dependencies(trainer_node_rostest trainer_node collect ${${PROJECT_NAME}_EXPORTED_TARGETS})
  # a bag made by `rosbag record` of the simulator driven by a slow policy node ingests as the
  # simulator's episodes
  add_rostest_gtest(recorded_bag_rostest test/ingest/recorded_bag.test
                    test/ingest/recorded_bag_rostest.cpp)
  target_link_libraries(recorded_bag_rostest adr_ingest ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(recorded_bag_rostest sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()

# benchmark: ingestion throughput on >= 1M messages, peak memory and phase times of training
add_executable(adr_ingest_benchmark bench/ingest_benchmark.cpp)
target_link_libraries(adr_ingest_benchmark adr_ingest)
add_dependencies(adr_ingest_benchmark ${${PROJECT_NAME}_EXPORTED_TARGETS})

# benchmark: the observation composer's cost per observation (JointState, a 360-ray LaserScan,
# a tf lookup, the scan and a tf lookup together)
add_executable(adr_composer_benchmark bench/composer_benchmark.cpp)
target_link_libraries(adr_composer_benchmark adr_ingest)
add_dependencies(adr_composer_benchmark ${${PROJECT_NAME}_EXPORTED_TARGETS})
