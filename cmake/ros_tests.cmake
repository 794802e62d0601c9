# gtests of the ROS layer that need no roscore (parameters, GPS conversion, message converters, the localizer
# core driven with messages): test/ros_unit/test_*.cpp, linked against the ROS layer library.
file(GLOB DKFF_ROS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/../test/ros_unit/test_*.cpp)
foreach(t ${DKFF_ROS_UNIT_TESTS})
  get_filename_component(n ${t} NAME_WE)
  catkin_add_gtest(ros_${n} ${t})
  if(TARGET ros_${n})
    target_link_libraries(ros_${n} ${PROJECT_NAME}_ros)
  endif()
endforeach()
