# Layer 4: SimNode, PolicyServerNode and EvaluatorNode as nodelets, in one plugin library
# (nodelet_plugins.xml declares the classes; package.xml exports the file). Debian's pluginlib
# puts its headers under include/pluginlib/.
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_list_macros.hpp PATH_SUFFIXES pluginlib)
add_library(adr_nodelets src/nodelets/nodelets.cpp)
target_include_directories(adr_nodelets PUBLIC include)
target_include_directories(adr_nodelets SYSTEM PRIVATE ${PLUGINLIB_INCLUDE_DIR})
target_link_libraries(adr_nodelets adr_sim_ros adr_serve_ros adr_eval_ros ${catkin_LIBRARIES})
add_dependencies(adr_nodelets ${${PROJECT_NAME}_EXPORTED_TARGETS})
