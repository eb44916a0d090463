# libFuzzer targets for the cloud loaders: a separate small clang build (scripts/quadplan fuzz
# configures it in build/fuzz with clang++) of only the map module's cloud I/O and core, so
# the main gcc build is untouched. One target per loader; each writes its input to a file of
# the loader's extension and calls loadCloud(), the path users take.
cmake_minimum_required(VERSION 3.16)
project(quadplan_fuzz CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz build needs clang++ (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

get_filename_component(QP_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCLIO REQUIRED pcl_io pcl_common)

# Address + undefined-behaviour sanitizers on our code; coverage feedback for libFuzzer.
set(QP_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
file(GLOB QP_FUZZ_LIB_SOURCES ${QP_ROOT}/src/map/cloud_io*.cpp ${QP_ROOT}/src/core/*.cpp)
add_library(qp_cloud_io STATIC ${QP_FUZZ_LIB_SOURCES})
target_include_directories(qp_cloud_io PUBLIC ${QP_ROOT}/include ${OCTOMAP_INCLUDE_DIRS}
  PRIVATE ${PCLIO_INCLUDE_DIRS})
target_compile_options(qp_cloud_io PRIVATE ${QP_SAN} -fsanitize=fuzzer-no-link)
target_link_libraries(qp_cloud_io PUBLIC Eigen3::Eigen ${OCTOMAP_LIBRARIES} ${PCLIO_LIBRARIES})
target_link_directories(qp_cloud_io PUBLIC ${PCLIO_LIBRARY_DIRS})

foreach(loader pcd ply bt ot bin xyz)
  add_executable(fuzz_${loader} fuzz_cloud.cpp)
  target_compile_definitions(fuzz_${loader} PRIVATE QP_FUZZ_EXT=".${loader}")
  target_compile_options(fuzz_${loader} PRIVATE ${QP_SAN} -fsanitize=fuzzer)
  target_link_options(fuzz_${loader} PRIVATE ${QP_SAN} -fsanitize=fuzzer)
  target_link_libraries(fuzz_${loader} qp_cloud_io)
endforeach()

# Writes the seed corpus (tiny valid files of every variant) with the library's own writers.
add_executable(make_fuzz_seeds make_seeds.cpp)
target_compile_options(make_fuzz_seeds PRIVATE ${QP_SAN})
target_link_options(make_fuzz_seeds PRIVATE ${QP_SAN})
target_link_libraries(make_fuzz_seeds qp_cloud_io)
