// `polygmap sim ...`: the simulated world's commands.
//   sim mjcf   --scenario NAME                      prints the scene's MJCF (robot included)
//   sim record --scenario NAME --out DIR [...]      runs the scripted walk, writes a dataset
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <unistd.h>

#include "apps/cli_checks.hpp"
#include "apps/commands.hpp"
#include "polygmap/core/humanoid_kinematics.hpp"
#include "sim/closed_loop.hpp"
#include "sim/physics/robot_model.hpp"
#include "io/dataset.hpp"
#include "polygmap/core/error.hpp"
#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/humanoid_body.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/scenario.hpp"
#include "sim/scene.hpp"
#include "sim/scripted_walk.hpp"
#include "sim/sensor_models.hpp"

namespace polygmap::apps {
namespace {

// --- SIGINT / SIGTERM: stop the recording loop at the next frame --------------------------------

volatile std::sig_atomic_t g_stop = 0;
extern "C" void onStopSignal(int) { g_stop = 1; }

/// Installs the stop handler for its lifetime, then restores the previous ones.
class StopSignals {
 public:
  StopSignals() {
    g_stop = 0;
    old_int_ = std::signal(SIGINT, onStopSignal);
    old_term_ = std::signal(SIGTERM, onStopSignal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
  bool stopRequested() const { return g_stop != 0; }

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
};

// --- the simulated robot's fixed frames --------------------------------------------------------


// --- scenario + config --------------------------------------------------------------------------

struct SimSetup {
  sim::Scenario scenario;
  Config config;
  sim::Scene scene;
};

/// The scenario, the config (compiled defaults, then the scenario's overrides and seed, then each
/// --config file: the command line is the most specific), and the scene.
SimSetup loadSetup(const std::string& scenario_name, const std::vector<std::string>& config_files) {
  SimSetup s;
  s.scenario = sim::loadScenario(scenario_name, scenarioDir());
  s.config = sim::scenarioConfig(s.scenario, loadConfig({defaultConfigPath()}));
  for (const auto& f : config_files) applyConfigFile(s.config, f);
  s.scene = sim::buildScene(s.scenario);
  return s;
}

Pose startPose(const sim::Scenario& sc) { return Pose::fromXYZYaw(sc.start_x, sc.start_y, 0.0, sc.start_yaw); }

/// MJCF options: an offscreen buffer large enough for the camera, the robot's mocap links.
sim::MjcfOptions mjcfOptions(const Config& cfg) {
  sim::MjcfOptions o;
  o.robot_bodies = sim::HumanoidBody(cfg.robot).mjcf();
  o.offwidth = std::max(o.offwidth, cfg.sim.camera.intrinsics.width);
  o.offheight = std::max(o.offheight, cfg.sim.camera.intrinsics.height);
  return o;
}

// --- progress line ------------------------------------------------------------------------------

class Progress {
 public:
  explicit Progress(size_t total) : total_(total), tty_(::isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}
  void update(size_t done, double sim_t, double sim_total, bool final = false) {
    const auto now = Clock::now();
    if (!final && now - last_ < std::chrono::milliseconds(tty_ ? 100 : 1000)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "%sframes %zu/%zu  sim time %.2f/%.2f s  %.1f fps%s", tty_ ? "\r" : "", done, total_, sim_t,
                 sim_total, wall > 0 ? done / wall : 0.0, tty_ && !final ? "   " : "\n");
    std::fflush(stderr);
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  size_t total_;
  bool tty_;
  Clock::time_point start_, last_{};
};

// --- sim record ---------------------------------------------------------------------------------

struct RecordOptions {
  std::string scenario;
  std::string out;
  std::vector<std::string> config_files;
  double duration = 0.0;  ///< 0: the whole scripted walk; at most kMaxRecordDuration
  bool force = false;
};

/// Longest recording, s of simulated time (30 Hz depth: 108 000 frames, about 60 GB of PNGs).
constexpr double kMaxRecordDuration = 3600.0;

/// Samples of a stream at `rate_hz` from t = 0, k-th at k / rate (exact, no accumulated error).
struct Ticker {
  double rate;
  long next = 0;
  Timestamp t() const { return static_cast<double>(next) / rate; }
};

/// Runs the recording; returns the process exit code (0, or 130 when interrupted).
int record(const RecordOptions& o) {
  const SimSetup setup = loadSetup(o.scenario, o.config_files);
  const Config& cfg = setup.config;
  const sim::SimParams& sp = cfg.sim;
  const sim::ScriptedWalk walk(setup.scene.surfaces, setup.scene.route, startPose(setup.scenario), sp.walk, cfg.robot);
  if (!(o.duration >= 0.0 && o.duration <= kMaxRecordDuration)) {
    throw InputError("--duration: " + fmtNumber(o.duration) + " is not in [0, " + fmtNumber(kMaxRecordDuration) +
                     "] s (0: the whole walk)");
  }
  const double duration = o.duration > 0.0 ? o.duration : walk.duration();

  io::DatasetWriter::checkTarget(o.out, o.force);  // refuse a bad --out before the set-up
  const sim::HumanoidBody body(cfg.robot);
  sim::MujocoWorld world = sim::MujocoWorld::fromXml(sim::toMjcf(setup.scene, mjcfOptions(cfg)));
  sim::DepthRenderer renderer;
  // The same models and seeds as sim::simulateSensors (sample for sample), streamed instead of
  // collected; the depth noise has its own stream.
  const auto seed = static_cast<std::uint64_t>(sp.seed);
  sim::ImuModel imu(sp.imu, seed);
  sim::EncoderModel encoders(sp.encoders, seed);
  sim::LioModel lio(sp.lio, seed);
  sim::DepthNoiseModel depth_noise(sp.depth_noise, seed * 8 + 1);

  const CameraIntrinsics& K = sp.camera.intrinsics;
  io::DatasetCamera cam;
  cam.intrinsics = K;
  cam.depth_scale = 1000.0;  // millimetres, like the L515 / RealSense
  cam.min_range = sp.camera.min_range;
  cam.max_range = sp.camera.max_range;
  cam.T_base_camera = sim::cameraMountInBase(sp.camera);
  cam.T_base_lidar = sim::LioModel::lidarInBase(sp.lio);

  StopSignals signals;
  std::unique_ptr<io::DatasetWriter> writer = std::make_unique<io::DatasetWriter>(o.out, cam, o.force);
  writer->setSurfaces(setup.scene.surfaces);
  const size_t n_frames = static_cast<size_t>(std::floor(duration * sp.camera.rate_hz + 1e-9)) + 1;
  std::fprintf(stderr, "polygmap sim record: scenario %s (%s), %.2f s of a %.2f s walk, %zu frames %dx%d at %.0f Hz -> %s (via %s)\n",
               setup.scenario.name.c_str(), setup.scenario.path.c_str(), duration, walk.duration(), n_frames, K.width,
               K.height, sp.camera.rate_hz, o.out.c_str(), writer->partialDir().c_str());


  // The high-rate streams up to t_limit (each stream has its own file: order across them is free).
  Ticker imu_tick{sp.imu.rate_hz}, enc_tick{sp.encoders.rate_hz}, lio_tick{sp.lio.rate_hz};
  // Each loop honours Ctrl-C: at high rates a long span is many samples.
  auto emitUpTo = [&](Timestamp t_limit) {
    for (; imu_tick.t() <= t_limit && !signals.stopRequested(); ++imu_tick.next) writer->addImu(imu.sample(walk.at(imu_tick.t())));
    for (; enc_tick.t() <= t_limit && !signals.stopRequested(); ++enc_tick.next) {
      const sim::RobotState s = walk.at(enc_tick.t());
      writer->addBasePose({s.t, s.T_world_base});
      writer->addJoints(encoders.sample(s));
      writer->addContacts(sim::contactSample(s));
    }
    for (; lio_tick.t() <= t_limit && !signals.stopRequested(); ++lio_tick.next) writer->addLio(lio.sample(walk.at(lio_tick.t())));
  };

  Progress progress(n_frames);
  DepthImage depth;
  cv::Mat1i labels;
  const auto zmin = static_cast<float>(sp.camera.min_range), zmax = static_cast<float>(sp.camera.max_range);
  for (size_t k = 0; k < n_frames && !signals.stopRequested(); ++k) {
    const Timestamp t_frame = static_cast<double>(k) / sp.camera.rate_hz;
    emitUpTo(t_frame);
    const sim::RobotState s = walk.at(t_frame);
    body.apply(world, s.T_world_base, s.q);  // the camera sees the robot's own legs and feet
    world.forward();
    // The pose the frame is really taken from: the mount's, perturbed by body vibration.
    // groundtruth.txt records this one; camera.yaml's extrinsic is the nominal mount.
    const Pose T_world_cam = s.T_world_base * *cam.T_base_camera * depth_noise.jitter();
    renderer.render(world, T_world_cam, K, zmin, zmax, depth, &labels);
    depth_noise.apply(depth, labels, setup.scene.surfaces, zmin, zmax);
    depth.stamp = t_frame;
    writer->addFrame(depth, &labels);
    writer->addCameraPose({t_frame, T_world_cam});
    progress.update(k + 1, t_frame, duration);
  }
  emitUpTo(duration + 1e-9);

  if (signals.stopRequested()) {
    const std::string partial = writer->partialDir();
    const size_t done = writer->frameCount();
    writer.reset();  // closes the files, leaves <dir>.partial
    std::fprintf(stderr, "\npolygmap sim record: interrupted after %zu frames; the unfinished data is in %s; %s was not touched\n",
                 done, partial.c_str(), o.out.c_str());
    return 130;
  }
  progress.update(n_frames, duration, duration, true);
  writer->finish();
  std::fprintf(stderr, "polygmap sim record: wrote %zu frames to %s in %.1f s\n", writer->frameCount(), o.out.c_str(),
               progress.elapsed());
  return 0;
}

}  // namespace

void addSimCommands(CLI::App& app) {
  auto* sim_cmd = app.add_subcommand("sim", "The simulated world: scenes, recordings");
  sim_cmd->require_subcommand(1);

  {
    auto* cmd = sim_cmd->add_subcommand("mjcf", "Print a scenario's scene with the robot as MJCF (MuJoCo XML)");
    auto* scenario = new std::string();
    auto* robot = new std::string("kinematic");
    auto* opts = new ConfigOptions();
    cmd->add_option("--scenario", *scenario, "scenario name (scenarios/<name>.yaml) or path to a .yaml")->required();
    cmd->add_option("--robot", *robot, "kinematic (mocap links) or physics (the dynamic humanoid, standing at the start: keyframe 'stance')")
        ->check(CLI::IsMember({"kinematic", "physics"}));
    opts->addTo(*cmd);
    cmd->callback([scenario, robot, opts] {
      const SimSetup s = loadSetup(*scenario, opts->files);
      sim::MjcfOptions o = mjcfOptions(s.config);
      if (*robot == "physics") {
        const sim::InitialStance st = sim::initialStance(s.scene, startPose(s.scenario), s.config);
        sim::RobotStance stance{st.base, LegJointVector::Zero()};
        const HumanoidKinematics kin(s.config.robot);
        for (Side side : {Side::Left, Side::Right}) {
          LegAngles q;
          if (!kin.inverse(side, st.base.inverse() * st.soles[static_cast<int>(side)], q)) {
            throw InputError("sim mjcf: the legs cannot reach the initial stance (planning.torso_height too high?)");
          }
          stance.q.segment<6>(6 * static_cast<int>(side)) = q;
        }
        o.robot_bodies.clear();
        sim::addPhysicsRobot(o, s.config.robot, s.config.physics,
                             sim::RobotMounts{sim::cameraMountInBase(s.config.sim.camera), sim::LioModel::lidarInBase(s.config.sim.lio)},
                             &stance);
      }
      std::fputs(sim::toMjcf(s.scene, o).c_str(), stdout);
    });
  }
  {
    auto* cmd = sim_cmd->add_subcommand("record", "Run the scripted walk and record a dataset (TUM-style folder)");
    auto* o = new RecordOptions();
    cmd->add_option("--scenario", o->scenario, "scenario name (scenarios/<name>.yaml) or path to a .yaml")->required();
    cmd->add_option("--out", o->out, "dataset folder to create (written to <out>.partial, renamed when complete)")->required();
    cmd->add_option("--config", o->config_files, "YAML file(s) overriding config/default.yaml and the scenario, in order");
    cmd->add_option("--duration", o->duration, "seconds of simulated time to record, in [0, 3600] (default and 0: the whole walk)");
    cmd->add_flag("--force", o->force, "replace an existing dataset folder at --out");
    cmd->callback([o] {
      const int rc = record(*o);
      if (rc != 0) std::exit(rc);  // every local of record() is destroyed by now
    });
  }
}

}  // namespace polygmap::apps
