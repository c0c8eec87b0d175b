// polygmap_node: the ROS 1 node (see ros/node_adapter.hpp and README "Running on a robot").
#include <cstdio>
#include <exception>

#include <ros/ros.h>

#include "polygmap/core/error.hpp"
#include "ros/node_adapter.hpp"

int main(int argc, char** argv) {
  ::ros::init(argc, argv, "polygmap");
  try {
    polygmap::ros1::NodeAdapter node(::ros::NodeHandle(), ::ros::NodeHandle("~"));
    ::ros::spin();
  } catch (const polygmap::InputError& e) {
    std::fprintf(stderr, "polygmap_node: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polygmap_node: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
