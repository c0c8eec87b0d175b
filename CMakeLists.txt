cmake_minimum_required(VERSION 3.25)
project(polygmap VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the perception targets are only meaningful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(POLYGMAP_BUILD_TESTS "Build unit and end-to-end tests" ON)
option(POLYGMAP_BUILD_BENCH "Build Google Benchmark targets" ON)
option(POLYGMAP_BUILD_SIM "Build the MuJoCo simulator (needs libmujoco-dev, EGL)" ON)
option(POLYGMAP_NATIVE "Tune for this machine's CPU (-march=native)" OFF)

add_compile_options(-Wall -Wextra)
# GCC 12 reports a false -Wrestrict inside libstdc++'s std::string concatenation (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(POLYGMAP_NATIVE)
  add_compile_options(-march=native)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PolygmapDeps)
include(PolygmapRos)  # POLYGMAP_ROS=AUTO|ON|OFF: the ROS 1 node, sim bridge, replay/export

# ---------------------------------------------------------------------------
# Core and stage libraries, one per src/<stage> folder: Eigen, OpenCV core/imgproc and Clipper
# only — no MuJoCo, ROS, file system or command line. A stage links the stages it builds on, so
# the data flow stays one-directional.
function(polygmap_stage name)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_library(polygmap_${name} ${srcs})
  target_include_directories(polygmap_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(polygmap_${name} PUBLIC ${ARGN})
endfunction()

polygmap_stage(core Eigen3::Eigen polygmap::opencv_core polygmap::opencv_imgproc)
# Leg kinematics from a URDF (estimation only): urdfdom parses it, orocos-kdl solves the chains.
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYGMAP_URDF_KDL REQUIRED IMPORTED_TARGET urdfdom orocos-kdl)
polygmap_stage(estimation polygmap_core PkgConfig::POLYGMAP_URDF_KDL)
polygmap_stage(perception polygmap_core)
polygmap_stage(mapping polygmap_core polygmap::polyclipping)
polygmap_stage(foothold polygmap_core polygmap_mapping)
polygmap_stage(planning polygmap_core polygmap_foothold)
polygmap_stage(pipeline polygmap_core polygmap_estimation polygmap_perception polygmap_mapping polygmap_foothold polygmap_planning)
# The stages that exist so far (later folders appear as their issues land).
set(POLYGMAP_STAGE_LIBS)
foreach(stage estimation perception mapping foothold planning pipeline)
  if(TARGET polygmap_${stage})
    list(APPEND POLYGMAP_STAGE_LIBS polygmap_${stage})
  endif()
endforeach()

# I/O at the edge: YAML config, JSON, PNG, datasets.
file(GLOB_RECURSE POLYGMAP_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(polygmap_io ${POLYGMAP_IO_SOURCES})
target_include_directories(polygmap_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(PNG REQUIRED)  # depth PNGs are decoded with libpng directly (io/png16.hpp)
target_link_libraries(polygmap_io PUBLIC polygmap_core polygmap_mapping PNG::PNG polygmap::opencv_imgcodecs yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(polygmap_io PRIVATE POLYGMAP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# Simulator at the edge: MuJoCo scenes, depth camera, robot, sensor models.
if(POLYGMAP_BUILD_SIM)
  file(GLOB_RECURSE POLYGMAP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
  add_library(polygmap_sim ${POLYGMAP_SIM_SOURCES})
  target_include_directories(polygmap_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(polygmap_sim PUBLIC polygmap_core polygmap_io polygmap_pipeline mujoco::mujoco OpenGL::EGL polygmap::polyclipping)
endif()

# The command line.
file(GLOB POLYGMAP_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
add_executable(polygmap ${POLYGMAP_APP_SOURCES})
target_link_libraries(polygmap PRIVATE polygmap_core ${POLYGMAP_STAGE_LIBS} polygmap_io CLI11::CLI11)
if(POLYGMAP_BUILD_SIM)
  target_link_libraries(polygmap PRIVATE polygmap_sim)
  target_compile_definitions(polygmap PRIVATE POLYGMAP_HAVE_SIM=1)
endif()
# Built-in scenarios and the default config are found next to the sources.
target_compile_definitions(polygmap PRIVATE POLYGMAP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# The version the binary reports (`polygmap --version`, run.json, a suite's manifest.json): the
# project's version and the commit it is built from, refreshed at every build.
set(POLYGMAP_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/polygmap_version.hpp)
add_custom_target(polygmap_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${POLYGMAP_VERSION_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/PolygmapVersion.cmake
  BYPRODUCTS ${POLYGMAP_VERSION_HEADER}
  COMMENT "polygmap version"
  VERBATIM)
add_dependencies(polygmap polygmap_version)
target_include_directories(polygmap PRIVATE ${CMAKE_BINARY_DIR}/generated)
set_target_properties(polygmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
polygmap_add_ros_targets()  # ros/: polygmap_ros, polygmap_node, polygmap_sim_bridge
if(POLYGMAP_HAVE_ROS)
  target_link_libraries(polygmap PRIVATE polygmap_ros)
  target_compile_definitions(polygmap PRIVATE POLYGMAP_HAVE_ROS=1)  # apps/cmd_ros.cpp: replay, export
endif()
# The web run report (report/: npm + esbuild bundle; skipped without node/npm).
add_subdirectory(report)

if(POLYGMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POLYGMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
