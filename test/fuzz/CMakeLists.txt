# The libFuzzer target (not part of the catkin build): the core, and when the generated message headers are
# given (DKFF_MSG_INCLUDE_DIR, a catkin devel/include) the ROS layer's message conversion too, all compiled
# with clang's -fsanitize=fuzzer,address,undefined. Used by `make fuzz`:
#   cmake -S test/fuzz -B .build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
#         -DDKFF_MSG_INCLUDE_DIR=.build/ws/devel/include && ninja -C .build/fuzz
cmake_minimum_required(VERSION 3.16)
project(dkff_localization CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
# Debug-level checks on purpose: Eigen's assertions (sizes, indices) stay on, UBSan findings abort.
set(CMAKE_BUILD_TYPE RelWithDebInfo)
# Line tables only: sanitizer and crash stack traces keep file:line, and the build is about 30 % faster than
# with full debug info (one translation unit, src/core/dkff.cpp: 148 s against 212 s on the loaded machine).
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only")
set(DKFF_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
add_compile_options(-Wall -Wextra -Werror -fsanitize=fuzzer-no-link ${DKFF_SANITIZERS})
add_link_options(${DKFF_SANITIZERS})
set(DKFF_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)

find_package(Eigen3 REQUIRED)
include(${DKFF_ROOT}/cmake/core.cmake)

add_executable(fuzz_measurements fuzz_measurements.cpp fuzz_models.cpp)
target_link_libraries(fuzz_measurements ${PROJECT_NAME}_core)
target_link_options(fuzz_measurements PRIVATE -fsanitize=fuzzer)

set(DKFF_MSG_INCLUDE_DIR "" CACHE PATH "generated message headers (catkin devel/include); empty = core only")
if(DKFF_MSG_INCLUDE_DIR)
  # The converters and LocalizerCore take messages and a tf2::BufferCore: no ROS master (roscpp: the input
  # registry's channels can subscribe, which the fuzzer never does).
  file(GLOB DKFF_ROS_SOURCES CONFIGURE_DEPENDS ${DKFF_ROOT}/src/ros/*.cpp)
  list(FILTER DKFF_ROS_SOURCES EXCLUDE REGEX "/(node|localization_nodelet|localizer|diagnostics|master_watchdog)\\.cpp$")
  find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)  # camera_rectification.cpp: undistortPoints
  find_library(GEOGRAPHICLIB NAMES GeographicLib Geographic REQUIRED)
  foreach(lib tf2 rostime roscpp roscpp_serialization rosconsole xmlrpcpp cpp_common image_geometry console_bridge)
    find_library(DKFF_LIB_${lib} NAMES ${lib} REQUIRED)
    list(APPEND DKFF_ROS_LIBS ${DKFF_LIB_${lib}})
  endforeach()
  add_library(dkff_fuzz_ros STATIC ${DKFF_ROS_SOURCES})
  target_include_directories(dkff_fuzz_ros SYSTEM PUBLIC ${DKFF_MSG_INCLUDE_DIR} /usr/include/xmlrpcpp
                             ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(dkff_fuzz_ros PUBLIC ${PROJECT_NAME}_core ${DKFF_ROS_LIBS} ${GEOGRAPHICLIB}
                        ${OpenCV_LIBS})
  target_sources(fuzz_measurements PRIVATE fuzz_conversion.cpp)
  target_compile_definitions(fuzz_measurements PRIVATE DKFF_FUZZ_ROS)
  target_link_libraries(fuzz_measurements dkff_fuzz_ros)
endif()
