cmake_minimum_required(VERSION 3.16)
project(dkff_localization)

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

find_package(catkin REQUIRED COMPONENTS
  cv_bridge diagnostic_msgs diagnostic_updater geometry_msgs image_geometry message_generation nav_msgs nodelet
  pluginlib rosbag roscpp rosgraph_msgs sensor_msgs std_msgs std_srvs tf2 tf2_geometry_msgs tf2_msgs tf2_ros
  visualization_msgs)
find_package(Eigen3 REQUIRED)

catkin_python_setup()
catkin_add_env_hooks(50.${PROJECT_NAME}_pydeps SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)

add_message_files(FILES
  HdMap.msg ImageLine.msg ImageLineArray.msg ImagePoint.msg ImagePointArray.msg LocalFilterStatus.msg
  LocalFilterStatusArray.msg MapLandmark.msg MapPolyline.msg PointDetection.msg PointDetectionArray.msg
  RoadHeight.msg SteeringAngle.msg)
add_service_files(FILES GetMapRegion.srv SetPose.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS
    diagnostic_msgs geometry_msgs message_runtime nav_msgs nodelet roscpp rosgraph_msgs sensor_msgs std_msgs
    std_srvs visualization_msgs
  DEPENDS EIGEN3)

# The core is defined before include_directories(): its target sees Eigen and its own headers only.
include(cmake/core.cmake)

include_directories(include ${catkin_INCLUDE_DIRS})
include(cmake/ros.cmake OPTIONAL)
include(cmake/replay.cmake OPTIONAL)
include(cmake/detector.cmake OPTIONAL)

find_package(benchmark QUIET)
if(benchmark_FOUND AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/benchmark/bench_core.cpp")
  file(GLOB DKFF_BENCHMARKS CONFIGURE_DEPENDS benchmark/bench_*.cpp)
  add_executable(dkff_core_benchmark ${DKFF_BENCHMARKS})
  target_link_libraries(dkff_core_benchmark ${PROJECT_NAME}_core benchmark::benchmark_main)
  install(TARGETS dkff_core_benchmark RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

catkin_install_python(PROGRAMS nodes/map_server scripts/benchmark_map_region scripts/benchmark_epochs
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/evaluate scripts/run_demo nodes/viz_helper
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS nodes/simulator scripts/make_demo_town DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY maps DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  file(GLOB DKFF_CORE_TESTS CONFIGURE_DEPENDS test/core/test_*.cpp)
  foreach(t ${DKFF_CORE_TESTS})
    get_filename_component(n ${t} NAME_WE)
    catkin_add_gtest(${n} ${t})
    target_link_libraries(${n} ${PROJECT_NAME}_core GTest::gtest_main)  # catkin links gtest without main
  endforeach()
  include(cmake/tests.cmake OPTIONAL)
endif()
