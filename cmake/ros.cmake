# The ROS layer: the Localizer library (src/ros), the nodelet plugin and the standalone node.
# Included by CMakeLists.txt after include_directories(include ${catkin_INCLUDE_DIRS}).
# GeographicLib (Debian: libgeographiclib-dev) through cmake/FindGeographicLib.cmake (both library names).
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_LIST_DIR})
find_package(GeographicLib REQUIRED)

file(GLOB DKFF_ROS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/../src/ros/*.cpp)
list(FILTER DKFF_ROS_SOURCES EXCLUDE REGEX "/(node|localization_nodelet)\\.cpp$")

add_library(${PROJECT_NAME}_ros ${DKFF_ROS_SOURCES})
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES} GeographicLib::GeographicLib)
add_dependencies(${PROJECT_NAME}_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
set_target_properties(${PROJECT_NAME}_ros PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Library name fixed by nodelet_plugins.xml (lib/libdkff_localization_nodelet).
add_library(${PROJECT_NAME}_nodelet ${CMAKE_CURRENT_LIST_DIR}/../src/ros/localization_nodelet.cpp)
target_link_libraries(${PROJECT_NAME}_nodelet ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_nodelet ${PROJECT_NAME}_generate_messages_cpp)

add_executable(${PROJECT_NAME}_node ${CMAKE_CURRENT_LIST_DIR}/../src/ros/node.cpp)
target_link_libraries(${PROJECT_NAME}_node ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_node ${PROJECT_NAME}_generate_messages_cpp)

install(TARGETS ${PROJECT_NAME}_nodelet ${PROJECT_NAME}_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS ${PROJECT_NAME}_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/benchmark_node DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The parameter schema's documentation and defaults (docs/NODE.md's tables, `make param-docs`).
add_executable(dkff_param_schema ${CMAKE_CURRENT_LIST_DIR}/../src/tools/dkff_param_schema.cpp)
target_link_libraries(dkff_param_schema ${PROJECT_NAME}_ros)
install(TARGETS dkff_param_schema RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
