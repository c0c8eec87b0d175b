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
#include "sim/humanoid_body.hpp"
#include "sim/mujoco_world.hpp"
#include "sim/sensor_models.hpp"

namespace polygmap::sim {


// --- RobotMotion -------------------------------------------------------------------------------

namespace {
/// Quintic smoothstep s(u) = 10u^3 - 15u^4 + 6u^5: s' = s'' = 0 at both ends (C2 joins).
double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
Pose yawOnly(const Pose& T) { return Pose::fromXYZYaw(T.translation.x(), T.translation.y(), T.translation.z(), T.yaw()); }
}  // namespace

RobotMotion::RobotMotion(const HumanoidDimensions& dims, const Pose& base0, const std::array<Pose, 2>& soles0)
    : kin_(dims), base0_(yawOnly(base0)), soles0_(soles0) {}

void RobotMotion::addBaseMove(Timestamp t0, Timestamp t1, const Pose& to) {
  if (!base_.empty() && t0 < base_.back().t1 - 1e-9) throw InputError("RobotMotion: base moves overlap");
  base_.push_back({t0, std::max(t1, t0 + 1e-6), base(t0), yawOnly(to)});
}

void RobotMotion::addSwing(Side side, Timestamp t0, const planning::SwingRequest& req, const planning::SwingSolution& sol) {
  auto& v = swings_[static_cast<int>(side)];
  const Timestamp t1 = t0 + sol.profile.duration();
  if (!v.empty() && t0 < v.back().t1 - 1e-9) throw InputError("RobotMotion: swings of one foot overlap");
  v.push_back({t0, t1, req, sol});
}

Pose RobotMotion::base(Timestamp t) const {
  // The last move starting at or before t.
  auto it = std::upper_bound(base_.begin(), base_.end(), t, [](Timestamp x, const BaseMove& m) { return x < m.t0; });
  if (it == base_.begin()) return base0_;
  const BaseMove& m = *(it - 1);
  if (t >= m.t1) return m.to;
  const double s = smoothstep((t - m.t0) / (m.t1 - m.t0));
  const Eigen::Vector3d p = m.from.translation + s * (m.to.translation - m.from.translation);
  const double yaw = m.from.yaw() + s * wrapAngle(m.to.yaw() - m.from.yaw());
  return Pose::fromXYZYaw(p.x(), p.y(), p.z(), yaw);
}

Pose RobotMotion::sole(Side side, Timestamp t) const {
  const auto& v = swings_[static_cast<int>(side)];
  auto it = std::upper_bound(v.begin(), v.end(), t, [](Timestamp x, const Swing& s) { return x < s.t0; });
  if (it == v.begin()) return soles0_[static_cast<int>(side)];
  const Swing& s = *(it - 1);
  const double ts = std::min(t - s.t0, s.t1 - s.t0);
  const Eigen::Vector3d p = planning::swingPosition(s.req, s.sol, ts);
  return Pose::fromXYZYaw(p.x(), p.y(), p.z(), planning::swingYaw(s.req, s.sol, ts));
}

bool RobotMotion::swinging(Side side, Timestamp t) const {
  for (const Swing& s : swings_[static_cast<int>(side)]) {
    if (t > s.t0 && t < s.t1) return true;
  }
  return false;
}

bool RobotMotion::legAngles(Timestamp t, LegJointVector& q) const {
  const Pose B = base(t);
  bool ok = true;
  for (Side s : {Side::Left, Side::Right}) {
    LegAngles qs = q.segment<kJointsPerLeg>(kJointsPerLeg * static_cast<int>(s));
    if (!kin_.inverse(s, B.inverse() * sole(s, t), qs)) ok = false;
    q.segment<kJointsPerLeg>(kJointsPerLeg * static_cast<int>(s)) = qs;
  }
  return ok;
}

RobotState RobotMotion::at(Timestamp t, bool* reachable) const {
  constexpr double h = 1e-3;
  RobotState s;
  s.t = t;
  const Pose Bm = base(t - h), B0 = base(t), Bp = base(t + h);
  s.T_world_base = B0;
  s.v_world = (Bp.translation - Bm.translation) / (2 * h);
  s.a_world = (Bp.translation - 2 * B0.translation + Bm.translation) / (h * h);
  const double yr = wrapAngle(Bp.yaw() - Bm.yaw()) / (2 * h);
  const double ya = (wrapAngle(Bp.yaw() - B0.yaw()) - wrapAngle(B0.yaw() - Bm.yaw())) / (h * h);
  s.omega_world = Eigen::Vector3d(0, 0, yr);
  s.omega_body = B0.R().transpose() * s.omega_world;
  s.alpha_world = Eigen::Vector3d(0, 0, ya);
  for (Side side : {Side::Left, Side::Right}) {
    const int i = static_cast<int>(side);
    s.T_world_sole[i] = sole(side, t);
    s.v_sole_world[i] = (sole(side, t + h).translation - sole(side, t - h).translation) / (2 * h);
    s.in_contact[i] = !swinging(side, t);
  }
  LegJointVector qm = LegJointVector::Zero(), qp = LegJointVector::Zero();
  bool ok = legAngles(t, s.q);
  qm = s.q;
  qp = s.q;
  ok = legAngles(t - h, qm) && ok;
  ok = legAngles(t + h, qp) && ok;
  s.dq = (qp - qm) / (2 * h);
  if (reachable) *reachable = ok;
  return s;
}

// --- ground truth queries ----------------------------------------------------------------------

namespace {

/// The scene's solids as point-in-solid tests (how deep a point is inside, and which solid).
class SolidChecker {
 public:
  explicit SolidChecker(const Scene& scene) : scene_(scene) {
    z_top_ = 0.0;
    for (const auto& b : scene.boxes) z_top_ = std::max(z_top_, b.pose.translation.z() + b.half_size.norm());
    for (const auto& p : scene.prisms) z_top_ = std::max(z_top_, p.z_top);
  }
  /// Depth of p inside the deepest solid (<= 0: outside); `name` = that solid.
  double depth(const Eigen::Vector3d& p, const std::string** name) const {
    double best = -1.0;
    for (const auto& b : scene_.boxes) {
      const Eigen::Vector3d l = b.pose.rotation.conjugate() * (p - b.pose.translation);
      const Eigen::Vector3d d = b.half_size - l.cwiseAbs();
      const double dd = d.minCoeff();
      if (dd > best) {
        best = dd;
        if (name) *name = &b.name;
      }
    }
    for (const auto& pr : scene_.prisms) {
      double dd = std::min(p.z() - pr.z_bottom, pr.z_top - p.z());
      const size_t n = pr.footprint.size();
      for (size_t i = 0; i < n && dd > best; ++i) {
        const Eigen::Vector2d a = pr.footprint[i], e = pr.footprint[(i + 1) % n] - a;
        const Eigen::Vector2d w = p.head<2>() - a;
        dd = std::min(dd, (e.x() * w.y() - e.y() * w.x()) / e.norm());  // CCW: inside = left
      }
      if (dd > best) {
        best = dd;
        if (name) *name = &pr.name;
      }
    }
    return best;
  }
  /// Height of the topmost solid surface under (x, y) and its surface id (nullopt: nothing).
  std::optional<std::pair<double, int>> top(const Eigen::Vector2d& xy) const {
    const Eigen::Vector3d o(xy.x(), xy.y(), z_top_ + 1.0);
    const auto hit = raycast(scene_, o, Eigen::Vector3d(0, 0, -1));
    if (!hit) return std::nullopt;
    return std::make_pair(o.z() - hit->distance, hit->surface_id);
  }

 private:
  const Scene& scene_;
  double z_top_ = 0.0;
};

/// Sole-frame sample points of the sole rectangle (nx along, ny across), its edges included.
std::vector<Eigen::Vector3d> soleGrid(const FootGeometry& f, int nx, int ny, double z) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = -f.ankleToHeel() + f.length * i / (nx - 1);
      const double y = -0.5 * f.width + f.width * j / (ny - 1);
      pts.emplace_back(x, y, z);
    }
  }
  return pts;
}

/// The centres of an nx x ny partition of the sole into equal cells: the fraction of them on a
/// surface is the fraction of the sole's area on it (to one cell).
std::vector<Eigen::Vector3d> soleCells(const FootGeometry& f, int nx, int ny) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      pts.emplace_back(-f.ankleToHeel() + f.length * (i + 0.5) / nx, -0.5 * f.width + f.width * (j + 0.5) / ny, 0.0);
    }
  }
  return pts;
}

Eigen::Vector3d soleCentre(const FootGeometry& f, const Pose& sole) {
  return sole * Eigen::Vector3d(f.ankle_to_toe - 0.5 * f.length, 0, 0);
}

/// xorshift-free Gaussian for the executor: the sensor models' stream type, its own id.
constexpr uint64_t kExecutorStream = 0x4558454355ull;

}  // namespace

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
        pipe_(pipelineParams(cfg)), motion_(cfg.robot, Pose(), {}), body_(cfg.robot),
        imu_(cfg.sim.imu, seed()), enc_(cfg.sim.encoders, seed()), lio_(cfg.sim.lio, seed()),
        noise_(cfg.sim.depth_noise, seed() * 8 + 1), exec_rng_(seed(), kExecutorStream),
        T_base_cam_(cameraMountInBase(cfg.sim.camera)) {
    if (opt.gait != "DS" && opt.gait != "SS") throw InputError("climb: gait must be DS or SS, not '" + opt.gait + "'");
    if (scene.route.empty()) throw InputError("climb: the scene has no route");
    goal_ = scene.route.back();
    // Initial stance: base at the start pose, torso_height above the floor, feet +-y_b beside.
    const double yaw = start.yaw();
    const auto floor = solids_.top(start.translation.head<2>());
    if (!floor) throw InputError("climb: no ground under the start pose");
    const double zf = floor->first;
    const Pose base0 = Pose::fromXYZYaw(start.translation.x(), start.translation.y(), zf + cfg.planning.torso_height, yaw);
    std::array<Pose, 2> soles;
    for (Side s : {Side::Left, Side::Right}) {
      const Eigen::Vector3d p = planning::footFromTorso({base0.translation, yaw}, s, cfg.planning.y_b, cfg.planning.torso_height);
      soles[static_cast<int>(s)] = Pose::fromXYZYaw(p.x(), p.y(), zf, yaw);
    }
    motion_ = RobotMotion(cfg.robot, base0, soles);
    bool ok = true;
    motion_.at(0.0, &ok);
    if (!ok) throw InputError("climb: the legs cannot reach the initial stance (planning.torso_height too high?)");
    pipe_.setInitialPose(base0);

    MjcfOptions mo;
    mo.robot_bodies = body_.mjcf();
    mo.offwidth = std::max(mo.offwidth, cfg.sim.camera.intrinsics.width);
    mo.offheight = std::max(mo.offheight, cfg.sim.camera.intrinsics.height);
    world_ = std::make_unique<MujocoWorld>(MujocoWorld::fromXml(toMjcf(scene, mo)));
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
    wall0_ = std::chrono::steady_clock::now();
  }

  ClimbResult run();

 private:
  uint64_t seed() const { return static_cast<uint64_t>(cfg_.sim.seed); }
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  /// Runs every sensor and the camera over (now, t_end].
  void advance(Timestamp t_end);
  void frame(Timestamp t);
  /// After an input that may have processed frames (depth, IMU): records them.
  void recordFrames();
  bool atGoal(Timestamp t) const;
  /// Executes planned step `ps` of `plan` (times relative to t0); fills rec; false on failure.
  bool executeStep(const planning::PlannedStep& ps, Timestamp t0, const Pose& corr, StepRecord& rec);
  void report(int planned_total);
  void finish(ClimbResult& r);

  const Scene& scene_;
  const Config& cfg_;
  ClimbOptions opt_;
  LoopParams lp_;
  FootGeometry foot_;
  SolidChecker solids_;
  pipeline::Pipeline pipe_;
  RobotMotion motion_;
  HumanoidBody body_;
  ImuModel imu_;
  EncoderModel enc_;
  LioModel lio_;
  DepthNoiseModel noise_;
  GaussianStream exec_rng_;
  Pose T_base_cam_;
  std::unique_ptr<MujocoWorld> world_;
  DepthRenderer renderer_;
  std::unique_ptr<io::DatasetWriter> writer_;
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
  FrameRecord rec;
  rec.stamp = f.stamp;
  rec.timings = pipe_.lastPerception().timings;
  rec.polygons = f.polygons;
  rec.map_ms = f.map_ms;
  frame_records_.push_back(rec);
}

void ClimbRun::frame(Timestamp t) {
  bool ok = true;
  const RobotState s = motion_.at(t, &ok);
  body_.apply(*world_, s.T_world_base, s.q);  // the camera sees the robot's own legs and feet
  world_->forward();
  const Pose T_world_cam = s.T_world_base * T_base_cam_ * noise_.jitter();
  const auto& c = cfg_.sim.camera;
  const auto zmin = static_cast<float>(c.min_range), zmax = static_cast<float>(c.max_range);
  renderer_.render(*world_, T_world_cam, c.intrinsics, zmin, zmax, depth_, &labels_);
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
    now_ = std::max(now_, t);
    switch (best.prio) {
      case kImu: {
        const ImuSample s = imu_.sample(motion_.at(t));
        if (writer_) writer_->addImu(s);
        pipe_.onImu(s);
        recordFrames();
        ++n_imu_;
        break;
      }
      case kEncoders: {
        const RobotState st = motion_.at(t);
        const JointSample j = enc_.sample(st);
        const ContactSample c = contactSample(st);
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
        lio_pending_.push_back(lio_.sample(motion_.at(t)));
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
        r.true_base = motion_.base(t);
        r.true_sole = {motion_.sole(Side::Left, t), motion_.sole(Side::Right, t)};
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
  now_ = t_end;
}

bool ClimbRun::atGoal(Timestamp t) const {
  for (Side s : {Side::Left, Side::Right}) {
    const auto top = solids_.top(soleCentre(foot_, motion_.sole(s, t)).head<2>());
    if (!top || top->second != goal_) return false;
  }
  return true;
}

bool ClimbRun::executeStep(const planning::PlannedStep& ps, Timestamp t0, const Pose& corr, StepRecord& rec) {
  const Side side = ps.footstep.side;
  const Timestamp t_lift = t0 + ps.footstep.t_liftoff;
  const double T = ps.swing.profile.duration();
  const Timestamp t_touch = t_lift + T;
  const Timestamp t_end = t0 + ps.footstep.t_touchdown + ps.t_transfer;
  rec.side = side;
  rec.t_liftoff = t_lift;
  rec.t_touchdown = t_touch;
  rec.planned = ps.footstep.position;
  rec.planned_yaw = ps.footstep.yaw;

  // The controller tracks the plan in its odometry frame: the true target is corr * planned,
  // plus the landing error (bias along / across the heading, white Gaussian per step).
  const double corr_yaw = corr.yaw();
  const double yaw_true = wrapAngle(ps.footstep.yaw + corr_yaw + lp_.landing_yaw_sigma_deg * M_PI / 180.0 * exec_rng_());
  Eigen::Vector3d target = corr * ps.footstep.position;
  const Eigen::Vector2d e_local(lp_.landing_bias_x + lp_.landing_sigma * exec_rng_(), lp_.landing_bias_y + lp_.landing_sigma * exec_rng_());
  target.head<2>() += Eigen::Rotation2Dd(yaw_true) * e_local;
  // The foot comes down until it touches: the highest true surface under the sole.
  const Pose sole_xy = Pose::fromXYZYaw(target.x(), target.y(), 0.0, yaw_true);
  double z_land = -std::numeric_limits<double>::infinity();
  const auto grid = soleGrid(foot_, 9, 5, 0.0);
  for (const auto& g : grid) {
    if (const auto top = solids_.top((sole_xy * g).head<2>())) z_land = std::max(z_land, top->first);
  }
  if (!std::isfinite(z_land)) {
    rec.failure = "no ground under the landing foot";
    return false;
  }
  target.z() = z_land;
  // Support: the sole's area on a surface within support_tolerance of the landing height, on
  // 1 x 1.2 cm cells (26 x 8 for the 26 x 9.6 cm foot).
  const auto cells = soleCells(foot_, std::max(2, static_cast<int>(std::lround(foot_.length / 0.01))),
                               std::max(2, static_cast<int>(std::lround(foot_.width / 0.012))));
  int supported = 0;
  for (const auto& c : cells) {
    const auto t = solids_.top((sole_xy * c).head<2>());
    supported += (t && t->first >= z_land - lp_.support_tolerance) ? 1 : 0;
  }
  rec.support = static_cast<double>(supported) / static_cast<double>(cells.size());
  const auto centre_top = solids_.top(soleCentre(foot_, Pose::fromXYZYaw(target.x(), target.y(), z_land, yaw_true)).head<2>());
  rec.surface_id = centre_top ? centre_top->second : 0;
  rec.executed = target;
  rec.executed_yaw = yaw_true;
  rec.executed_odom = corr.inverse() * target;
  rec.error = (rec.executed_odom - rec.planned).head<2>().norm();
  rec.planned_height = (corr * ps.footstep.position).z();
  rec.true_height = z_land;

  // The executed swing: the plan's profile and lift delay between the true ends.
  const Pose start = motion_.sole(side, t_lift);
  planning::SwingRequest req = ps.request;
  req.start = start.translation;
  req.yaw_start = start.yaw();
  req.end = target;
  req.yaw_end = yaw_true;
  planning::SwingSolution sol = ps.swing;
  sol.profile.z_start = req.start.z();
  sol.profile.z_land = z_land;
  sol.profile.z_apex = std::max(ps.swing.profile.z_apex + (corr * ps.start).z() - ps.start.z(),
                                std::max(req.start.z(), z_land) + 1e-3);
  rec.apex = sol.profile.z_apex;
  motion_.addSwing(side, t_lift, req, sol);
  const Eigen::Vector3d& tp = ps.torso.position;
  motion_.addBaseMove(t_lift, t_end, corr * Pose::fromXYZYaw(tp.x(), tp.y(), tp.z(), ps.torso.yaw));

  // Judge the swing: the swept sole box against the true solids (toe/heel vs riser/nosing).
  const double box_h = cfg_.planning.box_height;
  std::vector<Eigen::Vector3d> box = soleGrid(foot_, 7, 3, 0.0);
  for (const auto& p : soleGrid(foot_, 7, 3, 0.5 * box_h)) box.push_back(p);
  for (const auto& p : soleGrid(foot_, 7, 3, box_h)) box.push_back(p);
  std::string fail;
  for (double ts = 0.0; ts <= T + 1e-9 && fail.empty(); ts += 0.005) {
    const Pose S = motion_.sole(side, t_lift + ts);
    for (const auto& p : box) {
      const std::string* name = nullptr;
      const double d = solids_.depth(S * p, &name);
      rec.max_penetration = std::max(rec.max_penetration, d);
      if (d > lp_.collision_tolerance) {
        char b[256];
        std::snprintf(b, sizeof b, "%s of the %s foot hit '%s' during the swing (%.1f mm deep, %.2f s after lift-off)",
                      p.x() > 0 ? "toe" : "heel", toString(side), name ? name->c_str() : "?", d * 1e3, ts);
        fail = b;
        break;
      }
    }
  }
  rec.max_penetration = std::max(rec.max_penetration, 0.0);
  // Reach: IK of both legs along the whole step.
  for (double t = t_lift; t <= t_end + 1e-9 && fail.empty(); t += 0.02) {
    bool ok = true;
    motion_.at(t, &ok);
    if (!ok) {
      char b[160];
      std::snprintf(b, sizeof b, "legs cannot reach the executed poses (IK) at t = %.2f s", t);
      fail = b;
    }
  }
  if (fail.empty() && rec.support < lp_.min_support) {
    char b[200];
    std::snprintf(b, sizeof b, "%s foot landed with %.0f%% of the sole on surface %d (< %.0f%%)", toString(side),
                  rec.support * 100, rec.surface_id, lp_.min_support * 100);
    fail = b;
  }
  if (fail.empty() && std::abs(rec.planned_height - rec.true_height) > lp_.tread_height_tolerance) {
    char b[200];
    std::snprintf(b, sizeof b, "planned tread height %.3f m vs true %.3f m (error %.0f mm)", rec.planned_height,
                  rec.true_height, (rec.planned_height - rec.true_height) * 1e3);
    fail = b;
  }
  advance(fail.empty() ? t_end : t_touch);
  rec.failure = fail;
  return fail.empty();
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
    // DS: the next pair only (lead + trail, ending in the stable stance); the map ahead keeps
    // improving, so the far treads are planned when the robot is closer. SS: the longest plan
    // the current map allows (its far end may lie on treads still seen poorly), up to 8 steps.
    if (opt_.gait == "DS") {
      plans.push_back(std::make_unique<planning::Plan>(pipe_.plan("DS", 2)));
    } else {
      // SS plans online: at every touchdown, from the current (staggered) feet, the longest plan
      // the map allows; only its first step is executed before the next replan.
      for (int n : {8, 4, 2, 1}) {
        plans.push_back(std::make_unique<planning::Plan>(pipe_.plan("SS", n)));
        if (plans.back()->ok) break;
      }
    }
    const planning::Plan& plan = *plans.back();
    ++plans_;
    if (plans_ == 1) {
      r.first_plan = plan;
      r.first_plan_stamp = pipe_.planStamp();
      if (writer_) {
        writer_->finish();
        writer_.reset();
      }
    }
    if (!plan.ok || plan.steps.empty()) {
      advance(now_ + 0.5);  // the robot stands still
      // ... and plans again from the map its camera keeps improving, for up to replan_wait.
      if (!waiting_since) waiting_since = now_ - 0.5;
      if (now_ - *waiting_since < lp_.replan_wait - 1e-9) continue;
      end(false, true, plan.ok ? "safe stop: the plan has no footsteps" : "safe stop: " + plan.message());
      break;
    }
    waiting_since.reset();
    // The plan's odometry frame -> the true world, at the plan's stamp.
    const Timestamp t0 = now_;
    const auto o = pipe_.odometry();
    const Pose corr = motion_.base(o->t) * o->odom_fused.inverse();
    plan_ = &plan;
    plan_t0_ = t0;
    // DS: the first pair (lead + trail, ending in the stable stance), then replan.
    // SS: the first step, then replan at its touchdown (after the weight transfer) from the
    // estimated soles (Pipeline::plan), walking without stops.
    size_t n = opt_.gait == "DS" ? std::min<size_t>(2, plan.steps.size()) : 1;
    bool failed = false;
    for (size_t i = 0; i < n; ++i) {
      StepRecord rec;
      rec.index = static_cast<int>(records_.size());
      rec.plan = plans_ - 1;
      const bool ok = executeStep(plan.steps[i], t0, corr, rec);
      records_.push_back(rec);
      report(static_cast<int>(records_.size() + (plan.steps.size() - i - 1)));
      if (!ok) {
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

void replayDataset(const io::Dataset& d, pipeline::Pipeline& p, Timestamp t_until) {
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
  }
}

}  // namespace polygmap::sim
