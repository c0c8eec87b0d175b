#include "polygmap/pipeline/pipeline.hpp"

#include <algorithm>
#include <cmath>

#include "polygmap/core/error.hpp"
#include "polygmap/core/polygon.hpp"
#include "polygmap/core/stage_clock.hpp"
#include "polygmap/mapping/polygon_ops.hpp"
#include "polygmap/planning/torso_path.hpp"

namespace polygmap::pipeline {

Pipeline::Pipeline(const PipelineParams& params)
    : params_(params),
      kinematics_(params.robot),
      estimator_(params.estimation, std::make_shared<estimation::AnalyticLegKinematics>(params.robot)),
      extractor_(params.perception, params.intrinsics),
      map_(params.mapping),
      planner_(params.foothold, params.planning, params.robot),
      self_filter_(params.intrinsics, params.min_range, params.max_range) {
  if (!params.T_base_camera.isFinite()) throw InputError("pipeline: camera extrinsic is not finite");
  if (!(params.pose_buffer > 0.0)) throw InputError("pipeline: pose_buffer must be > 0");
  if (params.map_tread_heights) {
    estimator_.setTreadHeightProvider([this](const Eigen::Vector3d& p) { return treadHeight(p); });
  }
}

void Pipeline::setInitialPose(const Pose& T_world_base) { estimator_.setInitialPose(T_world_base); }

std::optional<double> Pipeline::treadHeight(const Eigen::Vector3d& p) const {
  // The highest confirmed map polygon whose outline contains the contact's xy.
  std::optional<double> best;
  const Eigen::Vector2d xy = p.head<2>() - map_.odometryXYOffset();  // in the map's XY
  for (const mapping::MapPolygon* m : map_.query(xy, xy)) {
    if (!m->confirmed || !pointInPolygon(m->outline, xy)) continue;
    const double z = m->polygon.heightAt(xy.x(), xy.y());
    if (std::isfinite(z) && (!best || z > *best)) best = z;
  }
  return best;
}

std::optional<estimation::Odometry> Pipeline::onImu(const ImuSample& s) {
  if (!(s.t > t_imu_)) {
    ++stats_.refused_out_of_order;
    return std::nullopt;
  }
  std::optional<estimation::Odometry> o;
  {
    StageTimer timer(&estimation_ms_);
    const long rejected_before = estimator_.stats().rejected();
    o = estimator_.addImu(s);
    if (estimator_.stats().rejected() > rejected_before) {
      ++stats_.refused_invalid;
      return std::nullopt;
    }
    t_imu_ = s.t;
    ++stats_.imu;
    if (!o) return o;
    odom_ = o;
    poses_.push_back({o->t, o->odom_fused});
    while (poses_.size() > 2 && poses_.back().t - poses_.front().t > params_.pose_buffer) poses_.pop_front();
  }
  processWaitingFrames();
  return o;
}

bool Pipeline::onJoints(const JointSample& s) {
  if (!(s.t > t_joints_)) return ++stats_.refused_out_of_order, false;
  StageTimer timer(&estimation_ms_);
  if (!estimator_.addJoints(s)) return ++stats_.refused_invalid, false;
  t_joints_ = s.t;
  joints_ = s;
  joint_buffer_.push_back(s);
  while (joint_buffer_.size() > 2 && s.t - joint_buffer_.front().t > params_.pose_buffer) joint_buffer_.pop_front();
  ++stats_.joints;
  return true;
}

std::optional<LegJointVector> Pipeline::jointsAt(Timestamp t) const {
  if (joint_buffer_.empty()) return std::nullopt;
  if (t <= joint_buffer_.front().t) return joint_buffer_.front().q;
  if (t >= joint_buffer_.back().t) return joint_buffer_.back().q;
  const auto it = std::lower_bound(joint_buffer_.begin(), joint_buffer_.end(), t,
                                   [](const JointSample& j, Timestamp x) { return j.t < x; });
  const JointSample& b = *it;
  const JointSample& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return ((1.0 - w) * a.q + w * b.q).eval();
}

bool Pipeline::onContacts(const ContactSample& s) {
  if (!(s.t > t_contacts_)) return ++stats_.refused_out_of_order, false;
  StageTimer timer(&estimation_ms_);
  if (!estimator_.addContacts(s)) return ++stats_.refused_invalid, false;
  t_contacts_ = s.t;
  ++stats_.contacts;
  return true;
}

bool Pipeline::onLio(const LioSample& s) {
  if (!(s.t > t_lio_)) return ++stats_.refused_out_of_order, false;
  StageTimer timer(&estimation_ms_);
  if (!estimator_.addLio(s)) return ++stats_.refused_invalid, false;
  t_lio_ = s.t;
  ++stats_.lio;
  return true;
}

std::optional<Pose> Pipeline::fusedPoseAt(Timestamp t) const {
  if (poses_.empty() || !std::isfinite(t) || t < poses_.front().t || t > poses_.back().t) return std::nullopt;
  // Binary search for the first sample at or after t.
  size_t lo = 0, hi = poses_.size() - 1;
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    if (poses_[mid].t < t) lo = mid + 1; else hi = mid;
  }
  if (lo == 0 || poses_[lo].t == t) return poses_[lo].pose;
  const StampedPose& a = poses_[lo - 1];
  const StampedPose& b = poses_[lo];
  return interpolate(a.pose, b.pose, (t - a.t) / (b.t - a.t));
}

bool Pipeline::onDepth(const DepthImage& frame) {
  ++stats_.frames_received;
  if (!(frame.stamp > t_frame_)) return ++stats_.refused_out_of_order, false;
  if (!poses_.empty() && frame.stamp < poses_.front().t) return ++stats_.frames_no_pose, false;
  t_frame_ = frame.stamp;
  if (const std::optional<Pose> T = fusedPoseAt(frame.stamp)) {
    processFrame(frame, *T);
  } else {
    DepthImage copy;
    copy.stamp = frame.stamp;
    copy.depth = frame.depth.clone();
    waiting_.push_back(std::move(copy));
  }
  return true;
}

void Pipeline::processWaitingFrames() {
  while (!waiting_.empty()) {
    const DepthImage& f = waiting_.front();
    if (const std::optional<Pose> T = fusedPoseAt(f.stamp)) {
      processFrame(f, *T);
    } else if (!poses_.empty() && poses_.back().t - f.stamp > params_.max_frame_wait) {
      ++stats_.frames_no_pose;
    } else if (!poses_.empty() && f.stamp < poses_.front().t) {
      ++stats_.frames_no_pose;
    } else {
      break;  // still newer than the latest pose
    }
    waiting_.pop_front();
  }
}

void Pipeline::processFrame(const DepthImage& frame, const Pose& T_world_base) {
  FrameReport& r = last_frame_;
  r = FrameReport();
  r.stamp = frame.stamp;
  r.T_world_base = T_world_base;
  r.T_world_cam = T_world_base * params_.T_base_camera;
  r.estimation_ms = estimation_ms_;
  estimation_ms_ = 0.0;
  // The robot's own legs and feet out of the frame first (perception and the map's view alike).
  const DepthImage* seen = &frame;
  const std::optional<LegJointVector> q = jointsAt(frame.stamp);
  if (params_.perception.self_filter.enabled && q && frame.width() == params_.intrinsics.width &&
      frame.height() == params_.intrinsics.height) {
    StageTimer timer(&r.self_filter_ms);
    cut_.stamp = frame.stamp;
    frame.depth.copyTo(cut_.depth);
    r.self_pixels = self_filter_.apply(
        cut_.depth, perception::legShapeInCamera(kinematics_, *q, params_.T_base_camera, params_.perception.self_filter.margin));
    seen = &cut_;
  }
  extractor_.extract(*seen, r.T_world_cam, perception_);
  r.perception_ms = perception_.timings.total;
  stats_.perception_ms_total += perception_.timings.total;
  if (!perception_.reason.empty()) {
    r.reason = perception_.reason;
    ++stats_.frames_failed;
    return;
  }
  ++stats_.frames_processed;
  r.polygons = static_cast<int>(perception_.polygons.size());
  mapping::MapFrame mf;
  mf.stamp = frame.stamp;
  mf.polygons = perception_.polygons;
  mf.T_world_base = T_world_base;
  mf.view = mapping::DepthView{r.T_world_cam, params_.intrinsics, seen, params_.min_range, params_.max_range,
                               params_.perception.ransac.noise_sigma_a, params_.perception.ransac.noise_sigma_b};
  StageTimer timer(&r.map_ms);
  r.map = map_.addFrame(mf);
}

std::optional<std::array<Pose, 2>> Pipeline::solePoses() const {
  if (!odom_ || !joints_) return std::nullopt;
  std::array<Pose, 2> soles;
  for (Side s : {Side::Left, Side::Right}) {
    const LegAngles q = joints_->q.segment<kJointsPerLeg>(kJointsPerLeg * static_cast<int>(s));
    soles[static_cast<int>(s)] = odom_->odom_fused * kinematics_.soleInBase(s, q);
  }
  return soles;
}

foothold::FootholdResult Pipeline::footholds() const { return footholdsOn(mapInOdometry()); }

foothold::FootholdResult Pipeline::footholdsOn(const std::vector<Polygon3>& polygons) const {
  const auto soles = solePoses();
  if (!soles) {
    foothold::FootholdResult r;
    r.reason = "no odometry or joint sample yet";
    return r;
  }
  return planner_.footholds(polygons, odom_->odom_fused, (*soles)[0], (*soles)[1]);
}

std::vector<Polygon3> Pipeline::mapInOdometry() const {
  std::vector<Polygon3> polygons = map_.polygons();
  const Eigen::Vector3d t = map_.odometryOffset();
  for (Polygon3& p : polygons) {
    for (Eigen::Vector3d& v : p.vertices) v += t;
    p.offset += p.normal.dot(t);  // n . (x - t) = d  =>  n . x = d + n . t
  }
  return polygons;
}

std::optional<Polygon3> Pipeline::stanceSupport() const {
  std::vector<Polygon3> v = stanceSupports();
  if (v.empty()) return std::nullopt;
  return v.front();
}

std::vector<Polygon3> Pipeline::stanceSupports() const {
  std::vector<Polygon3> out;
  const auto soles = solePoses();
  if (!soles) return out;
  const FootGeometry& foot = params_.robot.foot;
  const double level = params_.planning.level_tolerance;
  // The soles the map does not cover (the camera cannot see under the robot, e.g. at the start,
  // or the floor under the trailing foot of a staggered SS stance).
  std::vector<int> uncovered;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d c = (*soles)[i] * Eigen::Vector3d(foot.ankle_to_toe - 0.5 * foot.length, 0, 0);
    if (!treadHeight(c)) uncovered.push_back(i);
  }
  if (uncovered.empty()) return out;
  // One group per stance height: two uncovered soles at one level share a rectangle; soles at
  // different heights (one a tread above the other) get one each, at their own height.
  std::vector<std::vector<int>> groups;
  if (uncovered.size() == 2 && std::abs((*soles)[0].translation.z() - (*soles)[1].translation.z()) <= level) {
    groups.push_back(uncovered);
  } else {
    for (int i : uncovered) groups.push_back({i});
  }
  // The ground a foot stands on is walkable where the camera cannot see it (under and just ahead
  // of the robot): a level rectangle at the soles' height, in the heading frame, from behind the
  // heels to ahead of the toes until the first map surface (at most stance_reach), as wide as the
  // feet plus stance_side_margin on each side and always covering the torso's centre line (the planner's path).
  const double yaw = odom_->odom_fused.yaw();
  const Eigen::Vector3d o = odom_->odom_fused.translation;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  for (const auto& g : groups) {
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9, z = 0.0;
    for (int i : g) {
      const Pose& S = (*soles)[i];
      for (const Eigen::Vector3d& c : foot.corners()) {
        const Eigen::Vector2d b = R.transpose() * ((S * c) - o).head<2>();
        x0 = std::min(x0, b.x()), x1 = std::max(x1, b.x()), y0 = std::min(y0, b.y()), y1 = std::max(y1, b.y());
      }
      z += S.translation.z() / static_cast<double>(g.size());
    }
    const double y_probe = 0.5 * (y0 + y1);  // ahead of the group's soles
    y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
    double reach = 0.0;
    for (; reach < params_.stance_reach; reach += 0.01) {
      const Eigen::Vector2d xy = o.head<2>() + R * Eigen::Vector2d(x1 + reach, y_probe);
      if (const std::optional<double> zm = treadHeight(Eigen::Vector3d(xy.x(), xy.y(), 0.0))) {
        // The map surface the stance continues onto at the same level is the same ground: take
        // its height, so the two do not form a spurious millimetre step (the sole's estimated
        // height and the map's differ by the estimation error).
        const double zo = *zm + map_.odometryHeightOffset();  // in the odometry frame
        if (std::abs(zo - z) <= level) z = zo;
        reach += 0.02;  // overlap the map surface so the two join
        break;
      }
    }
    x0 -= 0.03, x1 += reach, y0 -= params_.stance_side_margin, y1 += params_.stance_side_margin;
    Polygon3 poly;
    for (const Eigen::Vector2d& b : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)}) {
      const Eigen::Vector2d w = o.head<2>() + R * b;
      poly.vertices.emplace_back(w.x(), w.y(), z);
    }
    poly.normal = Eigen::Vector3d::UnitZ();
    poly.offset = z;
    poly.area = (x1 - x0) * (y1 - y0);
    poly.inlier_ratio = 1.0;
    poly.stamp = odom_->t;
    poly.id = 0;  // not a map polygon
    out.push_back(poly);
  }
  return out;
}

void joinStanceSupports(std::vector<Polygon3>& polygons, const std::vector<Polygon3>& supports, double level_tolerance) {
  for (const Polygon3& support : supports) {
    const mapping::Ring2 rs = mapping::projectXY(support);
    bool joined = false;
    for (Polygon3& m : polygons) {
      const mapping::Ring2 rm = mapping::projectXY(m);
      const mapping::Overlap ov = mapping::intersectXY(rs, rm);
      if (!(ov.area > 0.0) || std::abs(m.heightAt(ov.centroid.x(), ov.centroid.y()) - support.heightAt(ov.centroid.x(), ov.centroid.y())) > level_tolerance) {
        continue;
      }
      const mapping::Ring2 u = mapping::unionXY({&rm, &rs}, 0.0);
      if (u.size() < 3) continue;
      m.vertices.clear();
      for (const Eigen::Vector2d& v : u) m.vertices.emplace_back(v.x(), v.y(), m.heightAt(v.x(), v.y()));
      m.area = std::abs(signedArea(u));
      joined = true;
      break;
    }
    if (!joined) polygons.push_back(support);
  }
}

planning::Plan Pipeline::plan(const std::string& gait, int max_steps) {
  planning::Plan p;
  plan_timings_ = {};
  ++stats_.plans;
  if (gait != "DS" && gait != "SS") throw InputError("pipeline: gait must be DS or SS, not '" + gait + "'");
  if (!odom_) {
    ++stats_.plans_failed;
    p.reason = "no odometry yet";
    return p;
  }
  plan_stamp_ = odom_->t;
  const double t0 = stageClockMs();
  std::vector<Polygon3> polygons = mapInOdometry();
  std::vector<Polygon3> supports = stanceSupports();
  const double prepare_ms = stageClockMs() - t0;
  p = planner_.plan(std::move(polygons), supports, odom_->odom_fused, solePoses(), gait, max_steps, &plan_timings_);
  plan_timings_.planning += prepare_ms;
  if (!p.ok) ++stats_.plans_failed;
  return p;
}

}  // namespace polygmap::pipeline
