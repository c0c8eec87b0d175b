# ROS 1 (Debian 12's Noetic-era roscpp 1.15 and message packages): the polygmap node, the sim
# bridge, the `polygmap replay` / `polygmap export` commands and `polygmap plan --format
# kuavo-bag`, and the KUAVO message package ros/kuavo_msgs (cmake/PolygmapRosMsgs.cmake).
#
# POLYGMAP_ROS=AUTO (default) builds them when ROS 1 is found, ON fails the configure when it is
# not, OFF never builds them. Sets POLYGMAP_HAVE_ROS and the target polygmap::ros (include dirs and
# libraries of roscpp, rosbag, tf2_ros and the message headers). The core and stage libraries
# never see these include paths: only ros/ and apps/cmd_ros.cpp do.
set(POLYGMAP_ROS AUTO CACHE STRING "Build the ROS 1 node, sim bridge and bag commands: AUTO, ON or OFF")
set_property(CACHE POLYGMAP_ROS PROPERTY STRINGS AUTO ON OFF)
set(POLYGMAP_HAVE_ROS OFF)
include(${CMAKE_CURRENT_LIST_DIR}/PolygmapRosMsgs.cmake)

if(NOT POLYGMAP_ROS STREQUAL "OFF")
  set(_why "")
  if(NOT POLYGMAP_BUILD_SIM)
    set(_why "the ROS targets need POLYGMAP_BUILD_SIM=ON (the sim bridge and the config's camera mount)")
  else()
    find_package(PkgConfig REQUIRED)
    # roscpp and tf2_ros have usable .pc files; rosbag_storage's requires pluginlib, which has
    # none (DEPENDENCIES.md), so it is found directly. Message packages are header-only.
    pkg_check_modules(POLYGMAP_ROSPKG QUIET IMPORTED_TARGET roscpp tf2_ros)
    find_library(POLYGMAP_ROSBAG_LIB rosbag_storage)
    find_library(POLYGMAP_CONSOLE_BRIDGE_LIB console_bridge)
    # rosbag/bag.h includes <pluginlib/class_loader.hpp>, which includes class_loader, rcpputils,
    # rcutils and ament_index_cpp headers: Debian installs each one level deeper
    # (/usr/include/<pkg>/<pkg>/...), so each directory is found and added.
    set(POLYGMAP_ROSBAG_EXTRA_INCLUDES)
    foreach(pkg pluginlib class_loader rcpputils rcutils ament_index_cpp)
      if(EXISTS /usr/include/${pkg}/${pkg})
        list(APPEND POLYGMAP_ROSBAG_EXTRA_INCLUDES /usr/include/${pkg})
      endif()
    endforeach()
    polygmap_find_message_generators()
    find_path(POLYGMAP_ROS_MSGS_INCLUDE NAMES sensor_msgs/Image.h nav_msgs/Odometry.h visualization_msgs/MarkerArray.h
              diagnostic_msgs/DiagnosticArray.h)
    if(NOT POLYGMAP_ROSPKG_FOUND)
      set(_why "roscpp / tf2_ros not found by pkg-config")
    elseif(NOT POLYGMAP_ROSBAG_LIB OR NOT POLYGMAP_CONSOLE_BRIDGE_LIB)
      set(_why "librosbag_storage / libconsole_bridge not found")
    elseif(NOT EXISTS /usr/include/pluginlib/pluginlib/class_loader.hpp AND NOT EXISTS /usr/include/pluginlib/class_loader.hpp)
      set(_why "pluginlib headers not found (pluginlib-dev)")
    elseif(NOT POLYGMAP_ROS_MSGS_INCLUDE)
      set(_why "message headers (sensor_msgs, nav_msgs, visualization_msgs, diagnostic_msgs) not found")
    elseif(NOT POLYGMAP_ROS_MSGGEN_WHY STREQUAL "")
      set(_why "${POLYGMAP_ROS_MSGGEN_WHY}")
    endif()
  endif()
  if(_why STREQUAL "")
    set(POLYGMAP_HAVE_ROS ON)
    add_library(polygmap_ros_deps INTERFACE)
    add_library(polygmap::ros ALIAS polygmap_ros_deps)
    target_link_libraries(polygmap_ros_deps INTERFACE PkgConfig::POLYGMAP_ROSPKG ${POLYGMAP_ROSBAG_LIB} ${POLYGMAP_CONSOLE_BRIDGE_LIB})
    target_include_directories(polygmap_ros_deps SYSTEM INTERFACE ${POLYGMAP_ROS_MSGS_INCLUDE} ${POLYGMAP_ROSBAG_EXTRA_INCLUDES})
    message(STATUS "polygmap: ROS 1 found (roscpp ${POLYGMAP_ROSPKG_roscpp_VERSION}): building polygmap_node, polygmap_sim_bridge, replay/export")
  elseif(POLYGMAP_ROS STREQUAL "ON")
    message(FATAL_ERROR "POLYGMAP_ROS=ON but ROS 1 is not usable: ${_why} (scripts/install-deps.sh installs it)")
  else()
    message(STATUS "polygmap: ROS 1 targets skipped (${_why}; POLYGMAP_ROS=AUTO)")
  endif()
endif()

# The targets, once the libraries they link exist (called from CMakeLists.txt after them).
function(polygmap_add_ros_targets)
  if(NOT POLYGMAP_HAVE_ROS)
    return()
  endif()
  set(dir ${PROJECT_SOURCE_DIR}/ros)
  polygmap_kuavo_messages()
  # The adapter library: message conversions, the input merger, the pipeline driver, bag I/O.
  add_library(polygmap_ros ${dir}/conversions.cpp ${dir}/input_merger.cpp ${dir}/pipeline_driver.cpp ${dir}/bag_io.cpp
              ${dir}/node_adapter.cpp ${dir}/offline.cpp ${dir}/kuavo_msg.cpp)
  target_include_directories(polygmap_ros PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(polygmap_ros PUBLIC polygmap_pipeline polygmap_io polygmap_sim polygmap::ros)
  target_include_directories(polygmap_ros SYSTEM PUBLIC ${CMAKE_BINARY_DIR}/ros_msgs/include)
  add_dependencies(polygmap_ros polygmap_kuavo_msgs)
  add_executable(polygmap_node ${dir}/polygmap_node.cpp)
  target_link_libraries(polygmap_node PRIVATE polygmap_ros)
  add_executable(polygmap_sim_bridge ${dir}/sim_bridge.cpp)
  target_link_libraries(polygmap_sim_bridge PRIVATE polygmap_ros polygmap_sim)
  set_target_properties(polygmap_node polygmap_sim_bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  # Noetic's generated message headers use std::allocator<void>::rebind, removed in C++20: every
  # translation unit that includes a ROS header is compiled as C++17 (polygmap's headers are
  # C++17-clean; the ABI is the same compiler's). apps/cmd_ros.cpp only sees ros/offline.hpp.
  set_target_properties(polygmap_ros polygmap_node polygmap_sim_bridge PROPERTIES CXX_STANDARD 17)
  target_compile_definitions(polygmap_node PRIVATE POLYGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_definitions(polygmap_sim_bridge PRIVATE POLYGMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  polygmap_ros_package()
endfunction()

# ros/kuavo_msgs generated: the current KUAVO messages as C++ package kuavo_msgs (Python module in
# <build>/ros_python) and the previous footPoseTargetTrajectories (without swingHeightTrajectory)
# as C++ package kuavo_msgs_previous (wire type kuavo_msgs/..., ros/kuavo_msg.hpp) with its Python
# module, package kuavo_msgs, in <build>/ros_python_previous. rospack finds kuavo_msgs with
# <build>/ros_msgs/share on ROS_PACKAGE_PATH.
function(polygmap_kuavo_messages)
  set(src ${PROJECT_SOURCE_DIR}/ros/kuavo_msgs)
  set(nested ${src}/msg/footPose.msg ${src}/msg/footPoses.msg)
  set(out)
  polygmap_generate_messages(PACKAGE kuavo_msgs MANIFEST ${src}/package.xml PYTHON_DIR ${CMAKE_BINARY_DIR}/ros_python
                             MSGS ${nested} ${src}/msg/footPoseTargetTrajectories.msg ${src}/msg/footPose6D.msg
                                  ${src}/msg/footPoses6D.msg ${src}/msg/footPose6DTargetTrajectories.msg
                             OUTPUTS out)
  polygmap_generate_messages(PACKAGE kuavo_msgs_previous PYTHON_PACKAGE kuavo_msgs
                             PYTHON_DIR ${CMAKE_BINARY_DIR}/ros_python_previous
                             MSGS ${nested} ${src}/previous/footPoseTargetTrajectories.msg OUTPUTS out)
  add_custom_target(polygmap_kuavo_msgs ALL DEPENDS ${out})
endfunction()

# <build>/ros_package: package.xml, launch/, rviz/ and the two executables, so that with
# ROS_PACKAGE_PATH=<build>/ros_package `roslaunch polygmap sim.launch` finds everything.
function(polygmap_ros_package)
  if(NOT POLYGMAP_HAVE_ROS)
    return()
  endif()
  set(pkg ${CMAKE_BINARY_DIR}/ros_package)
  file(MAKE_DIRECTORY ${pkg})
  foreach(item package.xml launch rviz)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/ros/${item} ${pkg}/${item} SYMBOLIC)
  endforeach()
  foreach(t polygmap_node polygmap_sim_bridge)
    add_custom_command(TARGET ${t} POST_BUILD COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:${t}> ${pkg}/${t})
  endforeach()
endfunction()
