# Layer 1: the ROS-free learning core (Eigen + OpenMP only; no ROS include anywhere).
add_library(adr_core
  src/core/adam.cpp
  src/core/mlp.cpp
  src/core/vae.cpp)
target_include_directories(adr_core PUBLIC include)
target_include_directories(adr_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_link_libraries(adr_core PUBLIC OpenMP::OpenMP_CXX)
target_compile_options(adr_core PRIVATE -O3)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(core_gradients_test test/core/test_gradients.cpp)
  target_link_libraries(core_gradients_test adr_core GTest::gtest_main)
endif()
