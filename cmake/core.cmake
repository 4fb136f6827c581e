# Layer 1: the ROS-free learning core (Eigen and threads only; no ROS include anywhere).
set(ADR_SOURCE_ROOT ${PROJECT_SOURCE_DIR})
include(${PROJECT_SOURCE_DIR}/cmake/isa_sources.cmake)
# the trainer's phases and algorithms: every file of src/core/training/, so that an algorithm is
# one file there plus its line in include/adr_imitation/core/trainer_algorithms.h
file(GLOB ADR_TRAINING_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/training/*.cpp)
add_library(adr_core
  src/core/adam.cpp
  src/core/atomic_file.cpp
  src/core/dataset.cpp
  src/core/mlp.cpp
  src/core/model_file.cpp
  src/core/policy.cpp
  src/core/policy_runtime.cpp
  src/core/progress_reporter.cpp
  src/core/synthetic.cpp
  src/core/thread_pool.cpp
  src/core/threading.cpp
  src/core/trainer.cpp
  src/core/trainer_config.cpp
  src/core/vae.cpp
  src/core/weighting.cpp
  src/core/trust_region.cpp
  src/core/dwbc.cpp
  src/core/demodice.cpp
  src/core/scalar_network.cpp
  ${ADR_TRAINING_SOURCES}
  ${ADR_ISA_SOURCES})
target_include_directories(adr_core PUBLIC include)
target_include_directories(adr_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
target_link_libraries(adr_core PUBLIC Threads::Threads)
target_compile_options(adr_core PRIVATE -O3)

add_executable(adr_synthetic_table src/tools/synthetic_table.cpp)
target_link_libraries(adr_synthetic_table adr_core)

if(CATKIN_ENABLE_TESTING)
  # plain gtests, no roscore; each target is referenced right after creation so that a missing
  # gtest is a configure error instead of a silently skipped test
  set(ADR_TEST_EXTRA_allocation test/common/allocation_counter.cpp)
  foreach(name gradients density training dataset model_file allocation sampling thread_pool
               dwbc demodice gemm trust_region progress trainer_config)
    catkin_add_gtest(core_${name}_test test/core/test_${name}.cpp ${ADR_TEST_EXTRA_${name}})
    target_link_libraries(core_${name}_test adr_core GTest::gtest_main)
  endforeach()
endif()

# Benchmark of the hot loops (prints figures; the phases of the paper's PyTorch implementation).
add_executable(adr_core_benchmark bench/core_benchmark.cpp)
target_link_libraries(adr_core_benchmark adr_core ${CMAKE_DL_LIBS})
target_compile_options(adr_core_benchmark PRIVATE -O3)

# Benchmark: training with 1 and 2 threads, quiet and under stress-ng (prints figures).
add_executable(training_threads_benchmark bench/training_threads_benchmark.cpp)
target_link_libraries(training_threads_benchmark adr_core)
target_compile_options(training_threads_benchmark PRIVATE -O3)
