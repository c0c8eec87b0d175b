#include "sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "polygmap/core/error.hpp"
#include "sim/depth_noise.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/frame_timing.hpp"
#include "sim/humanoid_body.hpp"
#include "sim/judge.hpp"
#include "sim/kinematic_executor.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/sensor_models.hpp"

namespace polygmap::sim {


InitialStance initialStance(const Scene& scene, const Pose& start, const Config& cfg) {
  const SolidChecker solids(scene);
  const double yaw = start.yaw();
  const auto floor = solids.top(start.translation.head<2>());
  if (!floor) throw InputError("climb: no ground under the start pose");
  const double zf = floor->first;
  InitialStance st;
  st.base = Pose::fromXYZYaw(start.translation.x(), start.translation.y(), zf + cfg.planning.torso_height, yaw);
  for (Side s : {Side::Left, Side::Right}) {
    const Eigen::Vector3d p = planning::footFromTorso({st.base.translation, yaw}, s, cfg.planning.y_b, cfg.planning.torso_height);
    st.soles[static_cast<int>(s)] = Pose::fromXYZYaw(p.x(), p.y(), zf, yaw);
  }
  return st;
}

pipeline::PipelineParams pipelineParams(const Config& cfg) {
  pipeline::PipelineParams p;
  p.estimation = cfg.estimation;
  p.perception = cfg.perception;
  p.mapping = cfg.mapping;
  p.foothold = cfg.foothold;
  p.planning = cfg.planning;
  p.robot = cfg.robot;
  p.intrinsics = cfg.sim.camera.intrinsics;
  p.T_base_camera = cameraMountInBase(cfg.sim.camera);
  p.min_range = static_cast<float>(cfg.sim.camera.min_range);
  p.max_range = static_cast<float>(cfg.sim.camera.max_range);
  return p;
}

// --- the closed loop ---------------------------------------------------------------------------

namespace {

/// Event priorities at equal times (the arrival order replayDataset reproduces).
enum Prio { kLioMeasure = -1, kEncoders = 0, kLioArrival = 1, kImu = 2, kCamera = 3, kRow = 4 };

class ClimbRun {
 public:
  ClimbRun(const Scene& scene, const Pose& start, const Config& cfg, const ClimbOptions& opt)
      : scene_(scene), cfg_(cfg), opt_(opt), lp_(cfg.loop), foot_(cfg.robot.foot), solids_(scene),
        pipe_(pipelineParams(cfg)), lio_(cfg.sim.lio, seed()), noise_(cfg.sim.depth_noise, seed() * 8 + 1),
        T_base_cam_(cameraMountInBase(cfg.sim.camera)), truth_planner_(cfg.foothold, cfg.planning, cfg.robot) {
    if (opt.gait != "DS" && opt.gait != "SS") throw InputError("climb: gait must be DS or SS, not '" + opt.gait + "'");
    if (opt.robot != "kinematic" && opt.robot != "physics") {
      throw InputError("climb: robot must be kinematic or physics, not '" + opt.robot + "'");
    }
    if (scene.route.empty()) throw InputError("climb: the scene has no route");
    goal_ = scene.route.back();
    const InitialStance st = initialStance(scene, start, cfg);
    const Pose& base0 = st.base;
    const std::array<Pose, 2>& soles = st.soles;
    if (opt.robot == "physics") {
      physics_ = new PhysicsExecutor(scene, cfg, base0, soles);
      ex_.reset(physics_);
    } else {
      ex_ = std::make_unique<KinematicExecutor>(scene, cfg, base0, soles);
    }
    pipe_.setInitialPose(base0);
    if (!opt.record_dir.empty()) {
      io::DatasetCamera cam;
      cam.intrinsics = cfg.sim.camera.intrinsics;
      cam.depth_scale = 1000.0;
      cam.min_range = cfg.sim.camera.min_range;
      cam.max_range = cfg.sim.camera.max_range;
      cam.T_base_camera = T_base_cam_;
      cam.T_base_lidar = LioModel::lidarInBase(cfg.sim.lio);
      writer_ = std::make_unique<io::DatasetWriter>(opt.record_dir, cam, true);
      writer_->setSurfaces(scene.surfaces);
    }
    for (const auto& surface : scene.surfaces) true_polygons_.push_back(surface.polygon);
    wall0_ = std::chrono::steady_clock::now();
  }

  ClimbResult run();

 private:
  uint64_t seed() const { return static_cast<uint64_t>(cfg_.sim.seed); }
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  /// Runs every sensor and the camera over (now, t_end], the robot moving on with them.
  void advance(Timestamp t_end);
  void frame(Timestamp t);
  /// After an input that may have processed frames (depth, IMU): records them.
  void recordFrames();
  bool atGoal(Timestamp t);
  /// A plan from the pipeline (its map and odometry) or, with map_from_truth, on the true treads
  /// from the true pose; DS: the next pair, SS: the longest of 8, 4, 2, 1 steps.
  planning::Plan makePlan();
  void report(int planned_total);

  const Scene& scene_;
  const Config& cfg_;
  ClimbOptions opt_;
  LoopParams lp_;
  FootGeometry foot_;
  SolidChecker solids_;
  pipeline::Pipeline pipe_;
  std::unique_ptr<RobotExecutor> ex_;
  PhysicsExecutor* physics_ = nullptr;  ///< ex_ when it is the physical robot
  LioModel lio_;
  DepthNoiseModel noise_;
  Pose T_base_cam_;
  DepthRenderer renderer_;
  std::unique_ptr<io::DatasetWriter> writer_;
  pipeline::MapPlanner truth_planner_;
  std::vector<Polygon3> true_polygons_;
  int goal_ = 0;

  Timestamp now_ = 0.0;
  long n_imu_ = 0, n_enc_ = 0, n_lio_ = 0, n_cam_ = 0, n_row_ = 0;
  std::deque<LioSample> lio_pending_;
  std::chrono::steady_clock::time_point wall0_;
  std::vector<StepRecord> records_;
  std::vector<TrajectoryRow> rows_;
  // The plan being executed (for the trajectories' planned columns).
  const planning::Plan* plan_ = nullptr;
  Timestamp plan_t0_ = 0.0;
  Timestamp plan_stamp_ = 0.0;  ///< the odometry time the last plan started from
  int plans_ = 0;
  DepthImage depth_;
  cv::Mat1i labels_;
  std::vector<FrameRecord> frame_records_;
  long frames_seen_ = 0;  // frames_processed + frames_failed at the last recordFrames()
  long frame_records_missed_ = 0;
};

void ClimbRun::recordFrames() {
  const auto& st = pipe_.stats();
  const long seen = st.frames_processed + st.frames_failed;
  if (seen == frames_seen_) return;
  // lastFrame() describes only the newest of the frames processed since the last call.
  const long n = seen - frames_seen_;
  frames_seen_ = seen;
  const pipeline::FrameReport& f = pipe_.lastFrame();
  frame_records_missed_ += n - 1;
  if (!f.reason.empty()) return;  // perception refused it: not a processed frame
  frame_records_.push_back(frameRecord(pipe_));
}

void ClimbRun::frame(Timestamp t) {
  Pose T_world_cam = ex_->prepareFrame(t);
  if (ex_->jitterCamera()) T_world_cam = T_world_cam * noise_.jitter();
  const auto& c = cfg_.sim.camera;
  const auto zmin = static_cast<float>(c.min_range), zmax = static_cast<float>(c.max_range);
  renderer_.render(ex_->world(), T_world_cam, c.intrinsics, zmin, zmax, depth_, &labels_);
  noise_.apply(depth_, labels_, scene_.surfaces, zmin, zmax);
  depth_.stamp = t;
  // The sensor delivers millimetres (as the dataset stores them): live and replay see the same.
  DepthImage mm = DepthImage::fromRaw16(depth_.toRaw16(1e-3), 1e-3, t);
  if (writer_) {
    writer_->addFrame(mm, &labels_);
    writer_->addCameraPose({t, T_world_cam});
  }
  pipe_.onDepth(mm);
  recordFrames();
}

void ClimbRun::advance(Timestamp t_end) {
  const auto& sp = cfg_.sim;
  for (;;) {
    struct Ev { Timestamp t; int prio; };
    Ev best{std::numeric_limits<double>::infinity(), 99};
    auto consider = [&](Timestamp t, int prio) {
      if (t < best.t - 1e-12 || (std::abs(t - best.t) <= 1e-12 && prio < best.prio)) best = {t, prio};
    };
    consider(n_imu_ / sp.imu.rate_hz, kImu);
    consider(n_enc_ / sp.encoders.rate_hz, kEncoders);
    consider(n_lio_ / sp.lio.rate_hz, kLioMeasure);
    if (!lio_pending_.empty()) consider(lio_pending_.front().t_arrival, kLioArrival);
    consider(n_cam_ / sp.camera.rate_hz, kCamera);
    consider(n_row_ / lp_.trajectory_rate, kRow);
    if (best.t > t_end + 1e-12) break;
    const Timestamp t = best.t;
    ex_->advanceTo(t);
    now_ = std::max(now_, t);
    switch (best.prio) {
      case kImu: {
        const ImuSample s = ex_->imu(t);
        if (writer_) writer_->addImu(s);
        pipe_.onImu(s);
        recordFrames();
        ++n_imu_;
        break;
      }
      case kEncoders: {
        const JointSample j = ex_->joints(t);
        const ContactSample c = ex_->contacts(t);
        const RobotState st = ex_->state(t);
        if (writer_) {
          writer_->addBasePose({t, st.T_world_base});
          writer_->addJoints(j);
          writer_->addContacts(c);
        }
        pipe_.onJoints(j);
        pipe_.onContacts(c);
        ++n_enc_;
        break;
      }
      case kLioMeasure: {
        lio_pending_.push_back(lio_.sample(ex_->state(t)));
        ++n_lio_;
        break;
      }
      case kLioArrival: {
        const LioSample s = lio_pending_.front();
        lio_pending_.pop_front();
        if (writer_) writer_->addLio(s);
        pipe_.onLio(s);
        break;
      }
      case kCamera:
        frame(t);
        ++n_cam_;
        break;
      case kRow: {
        TrajectoryRow r;
        r.t = t;
        const RobotState st = ex_->state(t);
        r.true_base = st.T_world_base;
        r.true_sole = st.T_world_sole;
        if (plan_ && !plan_->trajectory.empty()) {
          const long i = std::clamp<long>(std::lround((t - plan_t0_) / plan_->dt), 0, static_cast<long>(plan_->trajectory.size()) - 1);
          const planning::TrajectorySample& ts = plan_->trajectory[static_cast<size_t>(i)];
          const Eigen::Vector3d& tp = ts.torso.position;
          r.planned_base = Pose::fromXYZYaw(tp.x(), tp.y(), tp.z(), ts.torso.yaw);
          r.planned_sole = {Pose::fromXYZYaw(ts.left.x(), ts.left.y(), ts.left.z(), ts.left_yaw),
                            Pose::fromXYZYaw(ts.right.x(), ts.right.y(), ts.right.z(), ts.right_yaw)};
        } else {
          r.planned_base = r.true_base;
          r.planned_sole = r.true_sole;
        }
        if (const auto& o = pipe_.odometry()) {
          r.odom_base = o->odom_base;
          r.odom_fused = o->odom_fused;
          r.odom_lidar = o->odom_lidar;
          r.has_lidar = o->has_lidar;
        }
        rows_.push_back(r);
        ++n_row_;
        break;
      }
      default: break;
    }
  }
  ex_->advanceTo(t_end);
  now_ = t_end;
}

bool ClimbRun::atGoal(Timestamp t) {
  const RobotState st = ex_->state(t);
  for (Side s : {Side::Left, Side::Right}) {
    const auto top = solids_.top(soleCentre(foot_, st.T_world_sole[static_cast<int>(s)]).head<2>());
    if (!top || top->second != goal_) return false;
  }
  return true;
}

planning::Plan ClimbRun::makePlan() {
  // DS: the next pair only (lead + trail, ending in the stable stance); the map ahead keeps
  // improving, so the far treads are planned when the robot is closer. SS: the longest plan
  // the current map allows (its far end may lie on treads still seen poorly), up to 8 steps.
  const std::vector<int> lengths = opt_.gait == "DS" ? std::vector<int>{2} : std::vector<int>{8, 4, 2, 1};
  planning::Plan p;
  for (int n : lengths) {
    if (opt_.map_from_truth) {
      const RobotState st = ex_->state(now_);
      plan_stamp_ = now_;
      p = truth_planner_.plan(true_polygons_, {}, st.T_world_base, st.T_world_sole, opt_.gait, n);
    } else {
      p = pipe_.plan(opt_.gait, n);
      plan_stamp_ = pipe_.planStamp();
      if (!frame_records_.empty()) {  // the cycle of the frame the plan follows
        FrameRecord& f = frame_records_.back();
        f.plan.footholds += pipe_.lastPlanTimings().footholds;
        f.plan.planning += pipe_.lastPlanTimings().planning;
        ++f.plans;
      }
    }
    if (p.ok) break;
  }
  return p;
}

void ClimbRun::report(int planned_total) {
  if (!opt_.progress) return;
  ClimbProgress p;
  p.step = static_cast<int>(records_.size());
  p.steps_planned = planned_total;
  p.t = now_;
  p.perception_hz = now_ > 0 ? pipe_.stats().frames_processed / now_ : 0.0;
  p.wall = wall();
  opt_.progress(p);
}

ClimbResult ClimbRun::run() {
  ClimbResult r;
  r.gait = opt_.gait;
  r.goal_surface = goal_;
  advance(lp_.stand_time);
  std::vector<std::unique_ptr<planning::Plan>> plans;
  std::optional<double> waiting_since;  // first failed plan of the current wait, s
  auto end = [&](bool success, bool safe, std::string why) {
    r.success = success;
    r.safe_stop = safe;
    r.reason = std::move(why);
  };
  for (;;) {
    if (atGoal(now_)) {
      end(true, false, "reached the goal surface " + std::to_string(goal_) + " with both feet");
      break;
    }
    if (static_cast<int>(records_.size()) >= lp_.max_steps) {
      end(false, false, "no progress: " + std::to_string(records_.size()) + " steps without reaching the goal");
      break;
    }
    if (now_ > lp_.max_time) {
      end(false, false, "time limit reached");
      break;
    }
    if (const std::string why = ex_->failure(now_); !why.empty()) {
      r.fall = why.rfind("fall", 0) == 0;
      end(false, false, why);
      break;
    }
    plans.push_back(std::make_unique<planning::Plan>(makePlan()));
    const planning::Plan& plan = *plans.back();
    ++plans_;
    if (plans_ == 1) {
      r.first_plan = plan;
      r.first_plan_stamp = plan_stamp_;
      if (writer_) {
        writer_->finish();
        writer_.reset();
      }
    }
    if (!plan.ok || plan.steps.empty()) {
      ex_->stop(now_);
      advance(now_ + 0.5);  // the robot stands still
      // ... and plans again from the map its camera keeps improving, for up to replan_wait.
      if (!waiting_since) waiting_since = now_ - 0.5;
      if (now_ - *waiting_since < lp_.replan_wait - 1e-9) continue;
      end(false, true, plan.ok ? "safe stop: the plan has no footsteps" : "safe stop: " + plan.message());
      break;
    }
    waiting_since.reset();
    // The plan's frame -> the true world, at the plan's stamp (identity for plans on the true treads).
    const Timestamp t0 = now_;
    Pose corr, T_plan_base;
    if (opt_.map_from_truth) {
      T_plan_base = ex_->state(now_).T_world_base;
    } else {
      const auto o = pipe_.odometry();
      corr = ex_->state(o->t).T_world_base * o->odom_fused.inverse();
      T_plan_base = o->odom_fused;
    }
    plan_ = &plan;
    plan_t0_ = t0;
    ex_->startPlan(plan, corr, T_plan_base, t0);
    // DS: the first pair (lead + trail, ending in the stable stance), then replan.
    // SS: the first step, then replan at its touchdown (after the weight transfer) from the
    // estimated soles (Pipeline::plan), walking without stops.
    size_t n = opt_.gait == "DS" ? std::min<size_t>(2, plan.steps.size()) : 1;
    bool failed = false;
    for (size_t i = 0; i < n; ++i) {
      StepRecord rec;
      rec.index = static_cast<int>(records_.size());
      rec.plan = plans_ - 1;
      Timestamp t_next = ex_->startStep(i, rec);
      for (;;) {
        if (t_next > now_) advance(t_next);
        if (ex_->stepDone(i, now_, rec, t_next)) break;
      }
      const bool ok = rec.failure.empty();
      records_.push_back(rec);
      report(static_cast<int>(records_.size() + (plan.steps.size() - i - 1)));
      if (!ok) {
        r.fall = rec.failure.rfind("fall", 0) == 0;
        end(false, false, "step " + std::to_string(rec.index + 1) + " failed: " + rec.failure);
        failed = true;
        break;
      }
      if (atGoal(now_)) break;
    }
    if (failed) break;
  }
  r.plans = plans_;
  r.step_records = records_;
  r.trajectory = std::move(rows_);
  r.steps = static_cast<int>(records_.size());
  r.sim_time = now_;
  r.wall_time = wall();
  const auto& st = pipe_.stats();
  r.pipeline_stats = st;
  r.frame_records = std::move(frame_records_);
  r.frame_records_missed = frame_records_missed_;
  r.frames = st.frames_received;
  r.frames_processed = st.frames_processed;
  r.perception_hz = now_ > 0 ? st.frames_processed / now_ : 0.0;
  r.perception_fps = st.perception_ms_total > 0 ? 1000.0 * (st.frames_processed + st.frames_failed) / st.perception_ms_total : 0.0;
  for (const auto& s : records_) {
    r.e_m = std::max(r.e_m, s.error);
    r.max_height_error = std::max(r.max_height_error, std::abs(s.planned_height - s.true_height));
    r.min_support = std::min(r.min_support, s.support);
    r.max_penetration = std::max(r.max_penetration, s.max_penetration);
  }
  r.final_map = pipe_.map().polygons();
  r.robot = opt_.robot;
  r.map_from_truth = opt_.map_from_truth;
  for (const auto& s : records_) r.edge_contact_steps += s.edge_contacts > 0 ? 1 : 0;
  if (physics_) {
    r.physics = physics_->stats();
    r.physics_samples = physics_->samples();
  }
  plan_ = nullptr;
  if (writer_) {
    writer_->finish();
    writer_.reset();
  }
  return r;
}

}  // namespace

ClimbResult runClimb(const Scene& scene, const Pose& start, const Config& cfg, const ClimbOptions& options) {
  ClimbRun run(scene, start, cfg, options);
  return run.run();
}

void replayDataset(const io::Dataset& d, pipeline::Pipeline& p, Timestamp t_until,
                   const std::function<void(pipeline::Pipeline&)>& on_frame) {
  const auto framesSeen = [&p] { return p.stats().frames_processed + p.stats().frames_failed; };
  long seen = framesSeen();
  size_t i_imu = 0, i_enc = 0, i_con = 0, i_lio = 0, i_cam = 0;
  std::vector<size_t> lio_order(d.lio.size());
  for (size_t i = 0; i < lio_order.size(); ++i) lio_order[i] = i;
  std::stable_sort(lio_order.begin(), lio_order.end(), [&](size_t a, size_t b) { return d.lio[a].t_arrival < d.lio[b].t_arrival; });
  for (;;) {
    Timestamp bt = std::numeric_limits<double>::infinity();
    int bp = 99;
    auto consider = [&](bool has, Timestamp t, int prio) {
      if (!has) return;
      if (t < bt - 1e-12 || (std::abs(t - bt) <= 1e-12 && prio < bp)) bt = t, bp = prio;
    };
    consider(i_enc < d.joints.size(), i_enc < d.joints.size() ? d.joints[i_enc].t : 0, 0);
    consider(i_con < d.contacts.size(), i_con < d.contacts.size() ? d.contacts[i_con].t : 0, 0);
    consider(i_lio < lio_order.size(), i_lio < lio_order.size() ? d.lio[lio_order[i_lio]].t_arrival : 0, kLioArrival);
    consider(i_imu < d.imu.size(), i_imu < d.imu.size() ? d.imu[i_imu].t : 0, kImu);
    consider(i_cam < d.frames.size(), i_cam < d.frames.size() ? d.frames[i_cam].t : 0, kCamera);
    if (bp == 99 || bt > t_until + 1e-12) break;
    switch (bp) {
      case 0:
        // joints before contacts at the same stamp (as the live loop feeds them)
        if (i_enc < d.joints.size() && std::abs(d.joints[i_enc].t - bt) <= 1e-12) {
          p.onJoints(d.joints[i_enc++]);
        } else {
          p.onContacts(d.contacts[i_con++]);
        }
        break;
      case kLioArrival: p.onLio(d.lio[lio_order[i_lio++]]); break;
      case kImu: p.onImu(d.imu[i_imu++]); break;
      case kCamera: p.onDepth(d.depth(i_cam++)); break;
      default: break;
    }
    if (on_frame && framesSeen() != seen) on_frame(p);
    seen = framesSeen();
  }
}

}  // namespace polygmap::sim
