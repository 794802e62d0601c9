# Offline replay (src/replay): dkff_replay reads a bag with the rosbag C++ API and runs it through the same
# LocalizerCore as the nodelet. Included by CMakeLists.txt after cmake/ros.cmake. Needs yaml-cpp
# (Debian: libyaml-cpp-dev) to read the node's YAML configs.
if(NOT TARGET ${PROJECT_NAME}_ros)
  return()  # the ROS layer is not in this tree
endif()
find_package(yaml-cpp REQUIRED)

add_executable(dkff_replay
  ${CMAKE_CURRENT_LIST_DIR}/../src/replay/bag_replay.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/replay/estimate_csv.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/replay/replay_main.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/replay/yaml_params.cpp)
target_link_libraries(dkff_replay ${PROJECT_NAME}_ros ${catkin_LIBRARIES} yaml-cpp)
add_dependencies(dkff_replay ${PROJECT_NAME}_generate_messages_cpp)
if(CATKIN_ENABLE_TESTING)
  # Its CSV rows against the fprintf formats they replaced (byte-identical output).
  catkin_add_gtest(test_replay_csv ${CMAKE_CURRENT_LIST_DIR}/../test/replay/test_replay_csv.cpp
    ${CMAKE_CURRENT_LIST_DIR}/../src/replay/estimate_csv.cpp)
  if(TARGET test_replay_csv)
    target_link_libraries(test_replay_csv ${catkin_LIBRARIES} GTest::gtest_main)  # catkin links gtest without main
    add_dependencies(test_replay_csv ${PROJECT_NAME}_generate_messages_cpp)
  endif()
endif()
install(TARGETS dkff_replay RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/evaluate_latency scripts/evaluate_real_roads scripts/reproduce_paper
  scripts/simulate_bag scripts/link_cut_replay
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
