cmake_minimum_required(VERSION 3.16)
project(quadplan CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# ament's FindPython3 (pulled in by pluginlib) must use the same interpreter as catkin: a
# pyenv python3 first on PATH lacks the ROS modules.
if(PYTHON_EXECUTABLE AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE ${PYTHON_EXECUTABLE})
endif()

set(QP_ROS_COMPONENTS
  roscpp std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs visualization_msgs
  tf2_ros nodelet pluginlib pcl_conversions message_generation)
find_package(catkin REQUIRED COMPONENTS ${QP_ROS_COMPONENTS})
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED yaml-cpp)
# PCL through pkg-config: Debian 12's PCLConfig.cmake drags in VTK, whose exported targets
# fail to configure without MPI, and we only need common + io.
pkg_check_modules(PCLIO REQUIRED pcl_io pcl_common)
pkg_check_modules(OMPL REQUIRED ompl)  # RRT*, SST
find_package(Ceres REQUIRED)           # L-BFGS (GradientProblemSolver)
find_package(CLI11 REQUIRED)           # quadplan_cli argument parsing (header-only)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)  # verify: kd-tree on raw points

file(GLOB QP_MSGS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
file(GLOB QP_SRVS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv ${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv)
add_message_files(FILES ${QP_MSGS})
add_service_files(FILES ${QP_SRVS})
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs nav_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quadplan quadplan_ros
  CATKIN_DEPENDS roscpp std_msgs geometry_msgs sensor_msgs nav_msgs message_runtime
  DEPENDS EIGEN3)

# --- ROS-free algorithm library -----------------------------------------------------------
# Every module folder under src/ except ros/, nodes/, nodelets/ and cli/ belongs here, so new
# modules (front-ends, back-ends, ...) need no CMake change.
set(QP_LIB_MODULES core map mapgen ecs frontend corridor backend dynamics sim control verify eval)
set(QP_LIB_SOURCES)
foreach(m ${QP_LIB_MODULES})
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${m}/*.cpp)
  list(APPEND QP_LIB_SOURCES ${_srcs})
endforeach()

add_library(quadplan ${QP_LIB_SOURCES})
target_include_directories(quadplan PUBLIC include ${OCTOMAP_INCLUDE_DIRS}
  ${YAMLCPP_INCLUDE_DIRS})
# PCL and OMPL headers are slow to compile: only .cpp files include them (PRIVATE).
target_include_directories(quadplan PRIVATE ${PCLIO_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS}
  ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(quadplan PUBLIC Eigen3::Eigen ${OCTOMAP_LIBRARIES} ${YAMLCPP_LIBRARIES}
  PRIVATE ${PCLIO_LIBRARIES} ${OMPL_LIBRARIES} Ceres::ceres)

# --- ROS layer: conversions, parameter loading, nodelets ----------------------------------
file(GLOB_RECURSE QP_ROS_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/nodelets/*.cpp)
add_library(quadplan_ros ${QP_ROS_SOURCES})
target_include_directories(quadplan_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(quadplan_ros PUBLIC quadplan ${catkin_LIBRARIES})
add_dependencies(quadplan_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

# --- nodes: src/nodes/<name>.cpp -> executable <name> ---------------------------------------
file(GLOB QP_NODE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes/*.cpp)
set(QP_NODES)
foreach(src ${QP_NODE_SOURCES})
  get_filename_component(node ${src} NAME_WE)
  add_executable(${node} ${src})
  target_link_libraries(${node} quadplan_ros)
  list(APPEND QP_NODES ${node})
endforeach()

# --- CLI (ROS-free): scripts/quadplan calls it for generate/ecs/plan/bench -------------------
file(GLOB QP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(quadplan_cli ${QP_CLI_SOURCES})
target_link_libraries(quadplan_cli quadplan CLI11::CLI11)
# Last-resort location of config/pipeline.yaml (see src/cli/config_files.h).
target_compile_definitions(quadplan_cli PRIVATE
  QP_SOURCE_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")

# --- benchmarks: bench/<name>.cpp -> executable bench_<name> ---------------------------------
file(GLOB QP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
foreach(src ${QP_BENCH_SOURCES})
  get_filename_component(b ${src} NAME_WE)
  add_executable(bench_${b} ${src})
  target_link_libraries(bench_${b} quadplan)
endforeach()

install(TARGETS quadplan quadplan_ros quadplan_cli ${QP_NODES}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY launch config maps DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/benchmark_orchestrator.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY scripts/quadplan_py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# --- tests --------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  # All library unit tests in one gtest binary (test/unit/*.cpp): no roscore needed.
  file(GLOB QP_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/unit/*.cpp)
  catkin_add_gtest(quadplan_unit_tests ${QP_UNIT_TESTS})
  target_link_libraries(quadplan_unit_tests quadplan)
  target_compile_definitions(quadplan_unit_tests PRIVATE
    QP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  # rostests: test/rostest/<name>.test, with optional gtest node test/rostest/<name>.cpp.
  find_package(rostest REQUIRED)
  file(GLOB QP_ROSTESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${QP_ROSTESTS})
    get_filename_component(name ${t} NAME_WE)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/${name}.cpp)
      add_rostest_gtest(rostest_${name} test/rostest/${name}.test test/rostest/${name}.cpp)
      target_link_libraries(rostest_${name} quadplan_ros)
    else()
      add_rostest(test/rostest/${name}.test)
    endif()
  endforeach()
endif()
