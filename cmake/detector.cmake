# The lane-marking detector: a ROS-free OpenCV library (src/detector/{lane_marking_detector,line_fit,paint_width}.cpp,
# plain gtests on cv::Mat), the nodelet dkff_localization/LaneMarkingDetectorNodelet and its standalone node.
# Included by CMakeLists.txt after include_directories(include ${catkin_INCLUDE_DIRS}).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
include_directories(SYSTEM ${OpenCV_INCLUDE_DIRS})

add_library(${PROJECT_NAME}_detector_core
  ${CMAKE_CURRENT_LIST_DIR}/../src/detector/lane_marking_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/detector/line_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/detector/paint_width.cpp)
target_link_libraries(${PROJECT_NAME}_detector_core ${OpenCV_LIBRARIES})
set_target_properties(${PROJECT_NAME}_detector_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Library name fixed by nodelet_plugins.xml (lib/libdkff_localization_detector_nodelet).
add_library(${PROJECT_NAME}_detector_nodelet
  ${CMAKE_CURRENT_LIST_DIR}/../src/detector/lane_marking_detector_ros.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/detector/lane_marking_detector_nodelet.cpp)
target_link_libraries(${PROJECT_NAME}_detector_nodelet ${PROJECT_NAME}_detector_core ${PROJECT_NAME}_ros
  ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_detector_nodelet ${PROJECT_NAME}_generate_messages_cpp)

add_executable(lane_marking_detector_node ${CMAKE_CURRENT_LIST_DIR}/../src/detector/detector_node.cpp)
target_link_libraries(lane_marking_detector_node ${PROJECT_NAME}_detector_nodelet ${catkin_LIBRARIES})

# Frame-rate benchmark (scripts/benchmark_detector runs it): CPU time per frame on rendered images.
add_executable(detector_benchmark ${CMAKE_CURRENT_LIST_DIR}/../src/detector/detector_benchmark.cpp)
target_link_libraries(detector_benchmark ${PROJECT_NAME}_detector_core)

install(TARGETS ${PROJECT_NAME}_detector_core ${PROJECT_NAME}_detector_nodelet
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS lane_marking_detector_node detector_benchmark RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  file(GLOB DKFF_DETECTOR_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/../test/detector/test_*.cpp)
  foreach(t ${DKFF_DETECTOR_TESTS})
    get_filename_component(n ${t} NAME_WE)
    catkin_add_gtest(detector_${n} ${t})
    if(TARGET detector_${n})
      target_link_libraries(detector_${n} ${PROJECT_NAME}_detector_core GTest::gtest_main)
    endif()
  endforeach()
endif()
catkin_install_python(PROGRAMS nodes/camera_renderer scripts/benchmark_detector
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# The localizer's rectification of raw detections (src/ros/camera_rectification.cpp) calls OpenCV directly.
target_link_libraries(${PROJECT_NAME}_ros ${OpenCV_LIBRARIES})
