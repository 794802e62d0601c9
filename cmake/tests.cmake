# Integration tests with a real roscore: every test/ros/*.test is a rostest (run by `catkin_make run_tests`).
find_package(rostest REQUIRED)
file(GLOB DKFF_ROSTESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/*.test)
foreach(t ${DKFF_ROSTESTS})
  add_rostest(${t})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/ros_tests.cmake OPTIONAL)
