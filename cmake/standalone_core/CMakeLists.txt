# Builds the ROS-free core, its gtests and its benchmark with plain CMake, no catkin and no ROS at all:
#   cmake -S cmake/standalone_core -B /tmp/core && cmake --build /tmp/core && ctest --test-dir /tmp/core
cmake_minimum_required(VERSION 3.16)
project(dkff_localization CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)
# GCC 12 reports maybe-uninitialized false positives inside Eigen's dynamic storage at -O2 (RelWithDebInfo
# builds of the tests): those stay warnings; every other warning stays an error.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-error=maybe-uninitialized)
endif()
set(DKFF_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
# A shared core, as in the catkin and colcon builds (the benchmark then measures what the package installs).
set(BUILD_SHARED_LIBS ON)

find_package(Eigen3 REQUIRED)
include(${DKFF_ROOT}/cmake/core.cmake)

enable_testing()
find_package(GTest REQUIRED)
file(GLOB DKFF_CORE_TESTS CONFIGURE_DEPENDS ${DKFF_ROOT}/test/core/test_*.cpp)
foreach(t ${DKFF_CORE_TESTS})
  get_filename_component(n ${t} NAME_WE)
  add_executable(${n} ${t})
  target_link_libraries(${n} ${PROJECT_NAME}_core GTest::gtest_main)
  add_test(NAME ${n} COMMAND ${n})
endforeach()

find_package(benchmark QUIET)
if(benchmark_FOUND AND EXISTS "${DKFF_ROOT}/benchmark/bench_core.cpp")
  file(GLOB DKFF_BENCHMARKS CONFIGURE_DEPENDS ${DKFF_ROOT}/benchmark/bench_*.cpp)
  add_executable(dkff_core_benchmark ${DKFF_BENCHMARKS})
  target_link_libraries(dkff_core_benchmark ${PROJECT_NAME}_core benchmark::benchmark_main)
endif()
