# Coverage-guided fuzz targets (libFuzzer, Debian's clang) for the three parsers that read
# untrusted files: the model loader, the data-spec parser and the bag pre-check (followed by
# ingestion when the check passes). A separate project because it needs clang while the package
# builds with g++; scripts/fuzz.sh configures, builds, seeds and runs it.
#   cmake -S fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DADR_MESSAGE_INCLUDE=<devel>/include
cmake_minimum_required(VERSION 3.16)
project(adr_imitation_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
set(ADR_MESSAGE_INCLUDE "" CACHE PATH "the catkin devel include folder (generated messages)")
if(NOT EXISTS "${ADR_MESSAGE_INCLUDE}/adr_imitation/Observation.h")
  message(FATAL_ERROR "ADR_MESSAGE_INCLUDE must hold adr_imitation's generated messages "
                      "(build the package first): '${ADR_MESSAGE_INCLUDE}'")
endif()
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)

find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# everything the targets reach is instrumented; the targets add libFuzzer's main
set(instrument -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer)
add_compile_options(-O1 -g -Wno-deprecated-declarations)

file(GLOB core_sources ${ROOT}/src/core/*.cpp ${ROOT}/src/core/training/*.cpp)
set(ADR_SOURCE_ROOT ${ROOT})
include(${ROOT}/cmake/isa_sources.cmake)
add_library(fuzz_core STATIC ${core_sources} ${ADR_ISA_SOURCES})
target_include_directories(fuzz_core PUBLIC ${ROOT}/include)
target_link_libraries(fuzz_core PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(fuzz_core PRIVATE ${instrument})

add_library(fuzz_ingest STATIC
  ${ROOT}/src/ingest/data_spec.cpp
  ${ROOT}/src/ingest/data_spec_parse.cpp
  ${ROOT}/src/ingest/observation_composer.cpp
  ${ROOT}/src/ingest/action_extractor.cpp
  ${ROOT}/src/ingest/transform_lookup.cpp
  ${ROOT}/src/ingest/bag_check.cpp
  ${ROOT}/src/ingest/bag_ingest.cpp
  ${ROOT}/src/ingest/bag_ingest_read.cpp
  ${ROOT}/src/ingest/bag_ingest_pairing.cpp
  ${ROOT}/src/ingest/bag_ingest_episodes.cpp
  ${ROOT}/src/ingest/bag_ingest_report.cpp
  ${ROOT}/src/ingest/drop_limits.cpp)
# Debian's ROS headers: rosbag's include pluginlib's and class_loader's from their own folders
target_include_directories(fuzz_ingest PUBLIC ${ROOT}/include ${ADR_MESSAGE_INCLUDE}
                           /usr/include/pluginlib /usr/include/class_loader
                           /usr/include/ament_index_cpp /usr/include/rcpputils
                           /usr/include/rcutils /usr/include/xmlrpcpp)
target_link_libraries(fuzz_ingest PUBLIC fuzz_core yaml-cpp rosbag_storage roscpp_serialization
                      tf2 rostime cpp_common roslz4 bz2 console_bridge boost_system
                      boost_filesystem)
target_compile_options(fuzz_ingest PRIVATE ${instrument})

foreach(target model_file data_spec bag_check)
  add_executable(fuzz_${target} ${target}_fuzzer.cpp)
  target_link_libraries(fuzz_${target} fuzz_ingest)
  target_compile_options(fuzz_${target} PRIVATE ${instrument})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# writes the seed corpora (a small trained model, bags uncompressed / lz4 / bz2, data specs)
add_executable(fuzz_seeds seeds.cpp)
target_link_libraries(fuzz_seeds fuzz_ingest)
target_compile_options(fuzz_seeds PRIVATE -fsanitize=address,undefined)
target_link_options(fuzz_seeds PRIVATE -fsanitize=address,undefined)
