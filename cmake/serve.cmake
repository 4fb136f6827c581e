# Policy server (issue 5): the ROS-free serving core, the node, its tests and benchmark.

# --- ROS-free serving logic: guards, OOD monitor, hot-swap slot, statistics ---
add_library(adr_serve
  src/serve/safety.cpp
  src/serve/ood_monitor.cpp
  src/serve/policy_slot.cpp
  src/serve/statistics.cpp
  src/serve/serving_core.cpp)
target_include_directories(adr_serve PUBLIC include)
target_link_libraries(adr_serve PUBLIC adr_core)
target_compile_options(adr_serve PRIVATE -O3)

if(CATKIN_ENABLE_TESTING)
  # plain gtests, no roscore
  catkin_add_gtest(serve_core_test test/serve/test_serving_core.cpp)
  target_link_libraries(serve_core_test adr_serve GTest::gtest_main Threads::Threads)
  catkin_add_gtest(serve_allocation_test test/serve/test_serve_allocation.cpp)
  target_link_libraries(serve_allocation_test adr_serve GTest::gtest_main)
endif()
