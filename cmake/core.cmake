# The ROS-free estimation core. Included by CMakeLists.txt before any catkin include path is set, so the
# target sees Eigen and its own headers only; check_core_includes.cmake additionally rejects any include
# outside an allow-list (ROS headers live in /usr/include on Debian, so a path restriction alone is not enough).
file(GLOB DKFF_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_LIST_DIR}/../src/core/*.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/core/measurements/*.cpp)
file(GLOB_RECURSE DKFF_CORE_HEADERS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_LIST_DIR}/../include/${PROJECT_NAME}/core/*.h)

add_custom_target(${PROJECT_NAME}_core_include_check
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_LIST_DIR}/..
          -P ${CMAKE_CURRENT_LIST_DIR}/check_core_includes.cmake
  COMMENT "Checking that the core library includes only Eigen, the standard library and itself")

add_library(${PROJECT_NAME}_core ${DKFF_CORE_SOURCES} ${DKFF_CORE_HEADERS})
add_dependencies(${PROJECT_NAME}_core ${PROJECT_NAME}_core_include_check)
target_include_directories(${PROJECT_NAME}_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/../include>)
target_include_directories(${PROJECT_NAME}_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
set_target_properties(${PROJECT_NAME}_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The core never reads errno: without math-errno, sqrt compiles to the instruction alone (no call on the
# negative-argument path). NaN and infinity semantics are unchanged (this is not -ffast-math). Without
# semantic interposition the library's own calls to its exported functions may be inlined.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(${PROJECT_NAME}_core PRIVATE -fno-math-errno -fno-semantic-interposition)
endif()
