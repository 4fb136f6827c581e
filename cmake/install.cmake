# --- The install space (catkin_make install, catkin build with install: true) ---
# Everything a robot needs without the source tree: libraries, nodes and tools (found by
# rosrun in lib/adr_imitation), headers, launch files, configs, the built-in tasks and the rviz
# config. Messages, services, the action and the dynamic_reconfigure config install themselves.
install(TARGETS adr_core adr_sim adr_ros_common adr_sim_ros adr_ingest adr_trainer_ros adr_serve adr_serve_ros
                adr_eval adr_eval_ros adr_nodelets
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS
          # nodes
          sim_node policy_server_node trainer_node evaluator_node pipeline_node
          # command-line tools
          collect adr_train adr_evaluate adr_benchmark adr_synthetic_table sim_reference_returns
          sim_responder
          # benchmarks
          adr_core_benchmark training_threads_benchmark adr_ingest_benchmark serve_benchmark
          serve_latency_benchmark sim_benchmark nodelet_benchmark adr_composer_benchmark
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config tasks DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
