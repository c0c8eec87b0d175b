// `polygmap replay BAG` and `polygmap export --dataset DIR --bag OUT.bag`: the ROS node's
// pipeline offline on a rosbag, and a dataset written as a bag. Compiled only with ROS 1
// (POLYGMAP_HAVE_ROS); everything that includes a ROS header lives in ros/ (ros/offline.hpp is
// its ROS-free interface).
#ifdef POLYGMAP_HAVE_ROS
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "apps/commands.hpp"
#include "polygmap/core/error.hpp"
#include "ros/offline.hpp"

namespace polygmap::apps {
namespace {

struct ReplayCommand {
  std::string bag, out;
  ConfigOptions config;
  ros1::ReplayOptions options;
};

void replay(const ReplayCommand& c) {
  const Config cfg = c.config.load();
  const ros1::ReplayResult r = ros1::replayBag(c.bag, cfg, c.options);
  std::fprintf(stderr, "polygmap replay: %s: %ld frames processed, %ld plans ok, %ld messages refused; camera extrinsic from %s, initial pose %s\n",
               c.bag.c_str(), r.frames, r.plans_ok, r.invalid_messages, r.extrinsic_from_tf ? "/tf_static" : "the config",
               r.initial_pose_from_bag ? "from the bag" : "identity");
  if (!r.last) throw InputError(c.bag + ": no depth frame could be processed");
  std::fprintf(stdout, "last frame %.6f: %zu map polygons, plan %s (%zu steps)\n", r.last->stamp, r.last->polygons.size(),
               r.last->plan.message().c_str(), r.last->plan.steps.size());
  if (!c.out.empty()) {
    std::ofstream f(c.out);
    if (!f) throw InputError("--out: cannot write " + c.out);
    f << ros1::kuavoPlanMessage(*r.last, false, "odom") << "\n";
  }
}

struct ExportCommand {
  std::string dataset, bag;
  bool force = false;
};

void exportBag(const ExportCommand& c) {
  if (std::filesystem::exists(c.bag) && !c.force) throw InputError("--bag: " + c.bag + " exists (use --force to replace it)");
  const size_t n = ros1::exportBag(c.dataset, c.bag);
  std::fprintf(stderr, "polygmap export: %zu depth frames and the sensor streams of %s -> %s\n", n, c.dataset.c_str(), c.bag.c_str());
}

}  // namespace

void addRosCommands(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("replay", "Run the ROS node's pipeline offline on a rosbag of the node's topics");
    auto* c = new ReplayCommand();
    cmd->add_option("bag", c->bag, "bag with the node's input topics (e.g. recorded from polygmap_sim_bridge)")->required();
    c->config.addTo(*cmd);
    cmd->add_option("--gait", c->options.gait, "DS or SS (default DS)");
    cmd->add_option("--steps", c->options.max_steps, "footsteps per plan (default planning.max_steps)");
    cmd->add_option("--lio-latency", c->options.lio_latency,
                    "LIO arrival = stamp + this, s (the node's ~lio_latency; default: the bag's record time)");
    cmd->add_option("--until", c->options.until, "report the last frame at or before this stamp, s");
    cmd->add_option("--out", c->out, "write the last frame's plan as the node's plan/kuavo JSON");
    cmd->callback([c] { replay(*c); });
  }
  {
    auto* cmd = app.add_subcommand("export", "Write a dataset as a rosbag on the ROS node's topics");
    auto* c = new ExportCommand();
    cmd->add_option("--dataset", c->dataset, "dataset folder (e.g. from polygmap sim record)")->required();
    cmd->add_option("--bag", c->bag, "bag file to write")->required();
    cmd->add_flag("--force", c->force, "replace an existing bag");
    cmd->callback([c] { exportBag(*c); });
  }
}

}  // namespace polygmap::apps
#endif  // POLYGMAP_HAVE_ROS
