#include "polygmap/mapping/polygon_map.hpp"

#include <algorithm>
#include <cmath>

#include "polygmap/core/error.hpp"
#include "polygmap/core/stage_clock.hpp"
#include "polygmap/mapping/edge_registration.hpp"
#include "polygon_map_internal.hpp"

namespace polygmap::mapping {

namespace {
constexpr double kDeg = M_PI / 180.0;

double planeHeight(const Eigen::Vector3d& n, double d, const Eigen::Vector2d& xy) {
  return (d - n.x() * xy.x() - n.y() * xy.y()) / n.z();
}

// Gradient of the plane height z(x, y).
Eigen::Vector2d planeSlope(const Eigen::Vector3d& n) { return Eigen::Vector2d(-n.x() / n.z(), -n.y() / n.z()); }

// Gain of a first-order low-pass with time constant tau over dt (tau <= 0: none, take the input).
double lowPassGain(double dt, double tau) { return tau > 0.0 ? 1.0 - std::exp(-dt / tau) : 1.0; }

}  // namespace

struct PolygonMap::Pair {
  int map_id = -1;
  double area = 0.0;   // XY overlap area
  double dz = 0.0;     // mean height difference over the overlap, frame - map
  Eigen::Vector2d at = Eigen::Vector2d::Zero();  // the overlap's centroid (where dz is exact)
};

PolygonMap::PolygonMap(const MapParams& params) : params_(params), index_(params.index_cell) {
  if (!(params_.index_cell > 0.0)) throw InputError("PolygonMap: mapping.index_cell must be > 0");
}

void PolygonMap::clear() {
  polys_.clear();
  index_.clear();
  tentative_.clear();
  redirect_.clear();
  totals_ = {};
  next_id_ = 1;
  last_stamp_ = -1.0;
  first_stamp_ = -1.0;
  odometry_offset_ = 0.0;
  offset_stamp_ = -1.0;
  odometry_xy_offset_ = Eigen::Vector2d::Zero();
  xy_stamp_ = -1.0;
}

void PolygonMap::indexInsert(MapPolygon& m) { index_.insert(m.id, m.bb_min, m.bb_max); }

void PolygonMap::indexErase(const MapPolygon& m) { index_.erase(m.id); }

template <class F>
void PolygonMap::forEachNear(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, F&& f) const {
  index_.forEach(lo, hi, [&](int id) { f(polys_.at(id)); });
}

std::vector<const MapPolygon*> PolygonMap::query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  std::vector<const MapPolygon*> out;
  forEachNear(lo, hi, [&](const MapPolygon& m) { out.push_back(&m); });
  return out;
}

bool PolygonMap::associate(const Obs& o, const MapPolygon& m, double max_dz, Pair& out) const {
  if (!boxesMeet(o.lo, o.hi, m.bb_min, m.bb_max)) return false;
  const Eigen::Vector3d& mn = m.polygon.normal;
  if (o.n.dot(mn) < std::cos(params_.max_normal_angle_deg * kDeg)) return false;
  // Cheap reject before Clipper: the height difference is linear in (x, y); bound it over the
  // intersection of the bounding boxes.
  const Eigen::Vector2d lo = o.lo.cwiseMax(m.bb_min), hi = o.hi.cwiseMin(m.bb_max);
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  const double dz_mid = planeHeight(o.n, o.d, mid) - planeHeight(mn, m.polygon.offset, mid);
  const Eigen::Vector2d g = planeSlope(o.n) - planeSlope(mn);
  const double spread = 0.5 * (std::abs(g.x()) * (hi.x() - lo.x()) + std::abs(g.y()) * (hi.y() - lo.y()));
  if (std::abs(dz_mid) - spread > max_dz) return false;
  const Overlap ov = intersectXY(o.ring, m.outline);
  const double need = std::max(params_.min_overlap_area, params_.min_overlap_ratio * std::min(o.area, m.polygon.area));
  if (ov.area <= 0.0 || ov.area < need) return false;
  // Mean of a linear function over a region = its value at the region's centroid (exact).
  const double dz = planeHeight(o.n, o.d, ov.centroid) - planeHeight(mn, m.polygon.offset, ov.centroid);
  if (std::abs(dz) > max_dz) return false;
  out.map_id = m.id;
  out.area = ov.area;
  out.dz = dz;
  out.at = ov.centroid;
  return true;
}

void PolygonMap::setOutline(MapPolygon& m, Ring2 outline) {
  m.outline = std::move(outline);
  m.bb_min = Eigen::Vector2d::Constant(1e300);
  m.bb_max = Eigen::Vector2d::Constant(-1e300);
  m.polygon.vertices.clear();
  for (const auto& v : m.outline) {
    m.bb_min = m.bb_min.cwiseMin(v);
    m.bb_max = m.bb_max.cwiseMax(v);
    m.polygon.vertices.emplace_back(v.x(), v.y(), planeHeight(m.polygon.normal, m.polygon.offset, v));
  }
  m.polygon.area = std::abs(signedArea(m.outline));
}

int PolygonMap::create(const Obs& o, Timestamp stamp) {
  MapPolygon m;
  m.id = next_id_++;
  m.polygon = *o.src;
  m.polygon.normal = o.n;
  m.polygon.offset = o.d;
  m.polygon.id = m.id;
  m.polygon.stamp = stamp;
  m.observations = 1;
  m.first_seen = m.last_seen = stamp;
  m.weight = o.area;
  m.last_frame = frame_;
  m.confirmed = params_.confirm_observations <= 1;
  Ring2 outline;
  bool overflow = false;
  if (params_.merge_shape == "vote") outline = vote(m, o, overflow);
  if (overflow) m.votes = {};  // raster too large: this polygon keeps the union
  if (outline.size() < 3) outline = params_.merge_shape == "convex_hull" ? convexHull(o.ring) : o.ring;
  setOutline(m, std::move(outline));
  auto& ref = polys_.emplace(m.id, std::move(m)).first->second;
  indexInsert(ref);
  if (!ref.confirmed) tentative_.emplace_back(ref.id, stamp);
  return ref.id;
}

void PolygonMap::mergeInto(const Obs& o, std::vector<int> targets, Timestamp stamp) {
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  MapPolygon& t = polys_.at(targets.front());
  // Outline: union (or hull) of the frame polygon and every associated map polygon.
  std::vector<const Ring2*> rings{&o.ring};
  for (int id : targets) rings.push_back(&polys_.at(id).outline);
  Ring2 outline;
  // Voted outline: every target must carry votes (a polygon that fell back to the union keeps it).
  bool voted = params_.merge_shape == "vote";
  for (int id : targets) voted = voted && !polys_.at(id).votes.empty();
  if (voted) {
    for (size_t k = 1; k < targets.size(); ++k) addVotes(t.votes, polys_.at(targets[k]).votes);
    bool overflow = false;
    outline = vote(t, o, overflow);
    if (overflow) voted = false;  // raster too large: the union from now on
    else if (outline.size() < 3) outline = unionXY(rings, params_.simplify_distance);  // no consensus yet
  }
  if (!voted && params_.merge_shape == "convex_hull") {
    std::vector<Eigen::Vector2d> pts;
    for (const Ring2* r : rings) pts.insert(pts.end(), r->begin(), r->end());
    outline = convexHull(std::move(pts));
  } else if (!voted) {
    outline = unionXY(rings, params_.simplify_distance);
  }
  if (outline.size() < 3) return;  // numerically empty union: keep the map as it is
  // Plane: area-weighted mean of normals, and of heights at the merged centroid. A map plane's
  // weight is its accumulated observed area, capped so the map keeps adapting. The frame's
  // height is taken at its own polygon's centroid, where its plane is determined, and carried to
  // the merged centroid along the map's plane: its own plane's tilt error, times the distance
  // between the two centroids (a tread's far strip merged into the whole tread, a patch of floor
  // into the floor metres across), had the map's heights creep up along a flight (6.4 mm at the
  // top of stairs_10 with ground-truth poses; 0.5 mm now).
  const Eigen::Vector2d c = ringCentroid(outline);
  const Eigen::Vector2d c_o = ringCentroid(o.ring);  // (t's plane is still the map's: set below)
  const double h_o = planeHeight(o.n, o.d, c_o) + planeHeight(t.polygon.normal, t.polygon.offset, c) -
                     planeHeight(t.polygon.normal, t.polygon.offset, c_o);
  Eigen::Vector3d n_sum = o.area * o.n;
  double w_sum = o.area, h_sum = o.area * h_o;
  int observations = 0;
  Timestamp first = stamp;
  double weight = o.area;
  bool seen_this_frame = false;
  for (int id : targets) {
    const MapPolygon& m = polys_.at(id);
    const double w = std::min(m.weight, params_.max_weight_frames * m.polygon.area);
    n_sum += w * m.polygon.normal;
    h_sum += w * planeHeight(m.polygon.normal, m.polygon.offset, c);
    w_sum += w;
    observations = std::max(observations, m.observations);
    seen_this_frame = seen_this_frame || m.last_frame == frame_;
    first = std::min(first, m.first_seen);
    weight += m.weight;
  }
  const Eigen::Vector3d n = n_sum.normalized();
  const double h = h_sum / w_sum;
  for (size_t k = 1; k < targets.size(); ++k) {
    redirect_[targets[k]] = t.id;
    erase(targets[k]);
  }
  indexErase(t);
  t.polygon.normal = n;
  t.polygon.offset = n.dot(Eigen::Vector3d(c.x(), c.y(), h));
  t.polygon.stamp = stamp;
  t.polygon.inlier_ratio = o.src->inlier_ratio;
  t.polygon.rms_residual = o.src->rms_residual;
  t.observations = observations + (seen_this_frame ? 0 : 1);  // one observation per frame
  t.first_seen = first;
  t.last_seen = stamp;
  t.weight = weight;
  t.contradictions = 0;
  t.last_frame = frame_;
  t.confirmed = t.confirmed || t.observations >= params_.confirm_observations;
  if (!voted) t.votes = {};
  setOutline(t, std::move(outline));
  indexInsert(t);
}

void PolygonMap::erase(int id) {
  auto it = polys_.find(id);
  if (it == polys_.end()) return;
  indexErase(it->second);
  polys_.erase(it);
}

MapUpdateStats PolygonMap::addFrame(const MapFrame& frame) {
  if (!std::isfinite(frame.stamp)) throw InputError("PolygonMap::addFrame: non-finite frame stamp");
  if (frame.stamp + 1e-9 < last_stamp_) {
    throw InputError("PolygonMap::addFrame: stamp " + std::to_string(frame.stamp) + " is before the previous frame's " +
                     std::to_string(last_stamp_));
  }
  if (frame.T_world_base && !frame.T_world_base->isFinite()) {
    throw InputError("PolygonMap::addFrame: non-finite base pose at stamp " + std::to_string(frame.stamp));
  }
  // The frame's depth view when it has an image (the see-through test and the XY offset use it),
  // refused before anything changes when its size is not the intrinsics'.
  const DepthView* view = frame.view && frame.view->depth && !frame.view->depth->empty() ? &*frame.view : nullptr;
  if (view && (view->depth->width() != view->intrinsics.width || view->depth->height() != view->intrinsics.height)) {
    throw InputError("PolygonMap::addFrame: depth view is " + std::to_string(view->depth->width()) + "x" +
                     std::to_string(view->depth->height()) + " but the intrinsics say " + std::to_string(view->intrinsics.width) +
                     "x" + std::to_string(view->intrinsics.height));
  }
  last_stamp_ = frame.stamp;
  ++frame_;
  redirect_.clear();
  MapUpdateStats s;
  s.input = static_cast<int>(frame.polygons.size());
  // Each part's wall time: from the previous mark to the end of the part.
  MapTimings& tm = s.timings;
  const double t_start = stageClockMs();
  double t_mark = t_start;
  const auto lap = [&t_mark](double& part) {
    const double t = stageClockMs();
    part += t - t_mark;
    t_mark = t;
  };

  // 1. Validate and normalise (unit normal pointing up, CCW outline).
  std::vector<Obs> obs;
  obs.reserve(frame.polygons.size());
  const auto reject = [&s](int index, PolygonDefect why, double area) {
    ++s.rejected;
    ++s.rejected_by[static_cast<int>(why)];
    s.rejections.push_back({index, why, area});
  };
  for (size_t pi = 0; pi < frame.polygons.size(); ++pi) {
    const Polygon3& p = frame.polygons[pi];
    const PolygonDefect defect = checkPolygon(p, params_.max_tilt_deg * kDeg);
    if (defect != PolygonDefect::None) {
      reject(static_cast<int>(pi), defect, p.area);
      continue;
    }
    Obs o;
    o.ring = projectXY(p);
    if (signedArea(o.ring) < 0.0) std::reverse(o.ring.begin(), o.ring.end());
    o.area = signedArea(o.ring);
    if (o.area < params_.min_area) {
      reject(static_cast<int>(pi), PolygonDefect::TooSmall, p.area);
      continue;
    }
    const double nn = p.normal.norm();
    o.n = p.normal / nn;
    o.d = p.offset / nn;
    if (o.n.z() < 0.0) {
      o.n = -o.n;
      o.d = -o.d;
    }
    o.lo = o.hi = o.ring.front();
    for (const auto& v : o.ring) {
      o.lo = o.lo.cwiseMin(v);
      o.hi = o.hi.cwiseMax(v);
    }
    o.src = &p;
    obs.push_back(std::move(o));
  }
  s.accepted = static_cast<int>(obs.size());
  lap(tm.validate);

  // 2. Associate with the map as it was before this frame.
  std::vector<std::vector<Pair>> pairs(obs.size());
  for (size_t i = 0; i < obs.size(); ++i) {
    forEachNear(obs[i].lo, obs[i].hi, [&](const MapPolygon& m) {
      ++s.candidates_examined;
      Pair pr;
      if (associate(obs[i], m, params_.merge_dis_thresh, pr)) pairs[i].push_back(pr);
    });
  }

  lap(tm.associate);

  // 2b. The odometry's XY offset against the map (not applied to the frame; see odometryXYOffset).
  if (params_.estimate_xy_offset && view) estimateXYOffset(obs, pairs, *view, frame.stamp, s);
  lap(tm.xy_offset);

  // 3. Height drift: minimise sum_k A_k (d_k - delta)^2 over all associated pairs, so
  //    delta = sum A_k d_k / sum A_k; one re-estimate without pairs farther than half the
  //    threshold from the first estimate (a neighbour tread at the edge of the gate). While the
  //    map settles it is only reported: its first frames are averaged, not corrected to the first.
  if (first_stamp_ < 0.0 && !obs.empty()) first_stamp_ = offset_stamp_ = frame.stamp;
  const bool settling = frame.stamp < first_stamp_ + params_.drift_settle_time;
  if (params_.correct_drift) {
    // One pass per gate gathers the normal equations of the plane fit about the robot (r; the
    // origin without a base pose): minimise sum A_k (d_k - a - g . (p_k - r))^2, j_k = (1, p_k - r).
    // Their first row is the mean's: delta = sum A_k d_k / sum A_k = b(0) / N(0, 0).
    struct Sums {
      Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      int count = 0;
    };
    const Eigen::Vector2d r = frame.T_world_base ? Eigen::Vector2d(frame.T_world_base->translation.head<2>()) : Eigen::Vector2d::Zero();
    auto sums = [&](double centre, double gate) {
      Sums S;
      for (const auto& v : pairs) {
        for (const auto& pr : v) {
          if (std::abs(pr.dz - centre) > gate) continue;
          const Eigen::Vector3d j(1.0, pr.at.x() - r.x(), pr.at.y() - r.y());
          S.N += pr.area * j * j.transpose();
          S.b += pr.area * pr.dz * j;
          ++S.count;
        }
      }
      return S;
    };
    auto mean = [&](const Sums& S) {
      return S.N(0, 0) >= std::max(params_.drift_min_overlap, 1e-12) ? std::optional<double>(S.b(0) / S.N(0, 0)) : std::nullopt;
    };
    Sums S0 = sums(0.0, params_.merge_dis_thresh);
    if (auto d0 = mean(S0)) {
      Sums S1 = sums(*d0, 0.5 * params_.merge_dis_thresh);
      const auto d1 = mean(S1);
      s.drift_estimate = std::clamp(d1 ? *d1 : *d0, -params_.max_drift, params_.max_drift);
      s.drift_pairs = S1.count;
      s.drift_at_robot = s.drift_estimate;
      if (frame.T_world_base && params_.drift_tilt_scale > 0.0) {
        // The same pairs' plane (+ (sum A_k) scale^2 |g|^2): a is the difference under the robot,
        // where a camera attitude error vanishes.
        Sums& S = d1 ? S1 : S0;
        const double prior = S.N(0, 0) * params_.drift_tilt_scale * params_.drift_tilt_scale;
        S.N(1, 1) += prior;
        S.N(2, 2) += prior;
        const Eigen::Vector3d x = S.N.ldlt().solve(S.b);
        if (x.allFinite()) s.drift_at_robot = std::clamp(x.x(), -params_.max_drift, params_.max_drift);
      }
      // The odometry frame's height above the map where the robot is, low-passed: the frames'
      // estimates carry the camera pose's jitter (~5 mm each), the drift moves by mm per second.
      const double tau = params_.drift_smoothing_time;
      const double a = lowPassGain(frame.stamp - offset_stamp_, tau);
      odometry_offset_ += a * (s.drift_at_robot - odometry_offset_);
      offset_stamp_ = frame.stamp;
      const double delta = settling ? 0.0 : s.drift_estimate;
      s.drift = delta;
      // Shift the frame by -delta in z: n . (p + delta e_z) = d  =>  d' = d - delta n_z.
      for (auto& o : obs) o.d -= delta * o.n.z();
      for (auto& v : pairs) {
        for (auto& pr : v) pr.dz -= delta;
      }
    }
  }

  lap(tm.drift);

  frame_view_ = view;
  frame_drift_ = s.drift;
  frame_stats_ = &s;
  // 4. Merge or create, one frame polygon at a time (a polygon can join several map polygons,
  //    which are then fused; polygons created earlier in this frame are candidates too).
  const int first_new_id = next_id_;
  for (size_t i = 0; i < obs.size(); ++i) {
    std::vector<int> targets;
    for (const auto& pr : pairs[i]) {
      if (std::abs(pr.dz) > params_.merge_dis_thresh) continue;
      int id = pr.map_id;
      while (redirect_.count(id)) id = redirect_.at(id);
      if (polys_.count(id)) targets.push_back(id);
    }
    forEachNear(obs[i].lo, obs[i].hi, [&](const MapPolygon& m) {
      if (m.id < first_new_id) return;
      Pair pr;
      if (associate(obs[i], m, params_.merge_dis_thresh, pr)) targets.push_back(m.id);
    });
    if (targets.empty()) {
      create(obs[i], frame.stamp);
      ++s.created;
    } else {
      mergeInto(obs[i], targets, frame.stamp);
      ++s.merged;
    }
  }

  frame_view_ = nullptr;
  frame_stats_ = nullptr;
  lap(tm.merge);
  tm.merge = std::max(0.0, tm.merge - tm.vote - tm.outline);  // vote() timed its own two parts
  // 5. Pruning: see-through contradictions, unconfirmed timeout, far behind the robot.
  if (view) seeThrough(*view, s);
  while (!tentative_.empty() && tentative_.front().second + params_.confirm_timeout < frame.stamp) {
    auto it = polys_.find(tentative_.front().first);
    if (it != polys_.end() && !it->second.confirmed) {
      erase(it->first);
      ++s.removed_unconfirmed;
    }
    tentative_.pop_front();
  }
  if (frame.T_world_base) sweepFar(*frame.T_world_base, s);
  lap(tm.prune);
  tm.total = t_mark - t_start;

  // Totals.
  totals_.input += s.input;
  totals_.accepted += s.accepted;
  totals_.rejected += s.rejected;
  for (size_t k = 0; k < s.rejected_by.size(); ++k) totals_.rejected_by[k] += s.rejected_by[k];
  totals_.merged += s.merged;
  totals_.created += s.created;
  totals_.drift_pairs += s.drift_pairs;
  totals_.drift = s.drift;  // the latest frame's
  totals_.removed_unconfirmed += s.removed_unconfirmed;
  totals_.removed_seen_through += s.removed_seen_through;
  totals_.removed_far += s.removed_far;
  totals_.candidates_examined += s.candidates_examined;
  totals_.voted_cells += s.voted_cells;
  totals_.outline_cells += s.outline_cells;
  MapTimings& T = totals_.timings;
  for (auto [sum, part] : {std::pair{&T.validate, tm.validate}, {&T.associate, tm.associate}, {&T.xy_offset, tm.xy_offset},
                           {&T.drift, tm.drift}, {&T.merge, tm.merge}, {&T.vote, tm.vote}, {&T.outline, tm.outline},
                           {&T.prune, tm.prune}, {&T.total, tm.total}}) {
    *sum += part;
  }
  return s;
}

void PolygonMap::estimateXYOffset(const std::vector<Obs>& obs, const std::vector<std::vector<Pair>>& pairs,
                                  const DepthView& v, Timestamp stamp, MapUpdateStats& s) {
  std::vector<EdgeSample>& samples = xy_samples_;
  std::vector<OutlineEdge>& edges = xy_edges_;
  std::vector<EdgeConstraint>& constraints = xy_constraints_;
  constraints.clear();
  const double min_cos = std::cos(params_.xy_max_angle_deg * kDeg), reach = params_.xy_max_offset;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (pairs[i].empty()) continue;
    samples.clear();
    dropEdgeSamples(obs[i].ring, obs[i].n, obs[i].d, v, params_, samples);
    // Per frame edge (its samples are consecutive): the facing edges of the map polygons this
    // frame polygon is associated with, near its samples; each sample takes the nearest crossing.
    for (size_t first = 0, last = 0; first < samples.size(); first = last) {
      Eigen::Vector2d lo = samples[first].p, hi = lo;
      for (last = first; last < samples.size() && samples[last].edge == samples[first].edge; ++last) {
        lo = lo.cwiseMin(samples[last].p), hi = hi.cwiseMax(samples[last].p);
      }
      edges.clear();
      for (const Pair& pr : pairs[i]) {
        facingEdges(polys_.at(pr.map_id).outline, samples[first].n, min_cos, lo.array() - reach, hi.array() + reach, edges);
      }
      if (edges.empty()) continue;
      for (size_t k = first; k < last; ++k) {
        double off = 0.0;
        if (offsetAlongNormal(samples[k], edges, reach, off)) constraints.push_back({samples[k].n, -off});
      }
    }
  }
  const XYOffsetEstimate est = solveXYOffset(constraints, params_.xy_min_information, params_.xy_gate);
  s.xy_samples = est.used;
  s.xy_rank = est.rank;
  s.xy_estimate = est.t;
  if (est.rank == 0) return;
  // Low-pass in the observed directions only: offset += a P (t - offset), P their projector.
  const double tau = params_.xy_smoothing_time;
  const Timestamp since = xy_stamp_ >= 0.0 ? xy_stamp_ : first_stamp_;  // from 0 at the map's first frame
  const double a = since >= 0.0 ? lowPassGain(stamp - since, tau) : 1.0;
  const Eigen::Matrix2d V = est.observed.leftCols(est.rank) * est.observed.leftCols(est.rank).transpose();
  odometry_xy_offset_ += a * V * (est.t - odometry_xy_offset_);
  xy_stamp_ = stamp;
}

void PolygonMap::seeThrough(const DepthView& v, MapUpdateStats& s) {
  const DepthImage& img = *v.depth;  // its size checked against the intrinsics by addFrame
  const Pose T_cam_world = v.T_world_cam.inverse();
  const Eigen::Vector2d cam(v.T_world_cam.translation.x(), v.T_world_cam.translation.y());
  const Eigen::Vector2d r = Eigen::Vector2d::Constant(v.max_range);
  std::vector<int> remove;
  forEachNear(cam - r, cam + r, [&](const MapPolygon& cm) {
    if (cm.last_frame == frame_) return;  // observed in this frame
    MapPolygon& m = const_cast<MapPolygon&>(cm);
    // Samples: the centroid and points 60% of the way to the vertices (clear of the edges,
    // where a ray grazing the tread's nose legitimately sees the floor beyond). Contradicted
    // when seen through at see_through_fraction of all of them, not of those the camera sees:
    // a real tread stood on is hidden by the robot's own legs, and the few samples left in view
    // can fall in a strip of its outline past the true edge (suite seed 2 case 1: the top tread
    // removed on 3 of its 13 samples, all past its front edge, none seen on it).
    const Eigen::Vector2d c = ringCentroid(m.outline);
    int through = 0, support = 0, samples = 0;
    const size_t n = m.outline.size();
    const size_t stride = std::max<size_t>(1, n / 12);
    auto test = [&](const Eigen::Vector2d& xy) {
      ++samples;
      const Eigen::Vector3d pw(xy.x(), xy.y(), planeHeight(m.polygon.normal, m.polygon.offset, xy));
      const Eigen::Vector3d pc = T_cam_world * pw;
      if (pc.z() < v.min_range || pc.z() > v.max_range) return;
      const Eigen::Vector2d px = v.intrinsics.project(pc);
      const int u = static_cast<int>(std::lround(px.x())), w = static_cast<int>(std::lround(px.y()));
      if (u < 0 || w < 0 || u >= img.width() || w >= img.height()) return;
      const float z = img.depth(w, u);
      if (!DepthImage::isValid(z, v.min_range, v.max_range)) return;
      if (z > pc.z() + params_.see_through_margin) ++through;
      else if (z >= pc.z() - params_.see_through_margin) ++support;
      // else: something nearer occludes the polygon, no evidence either way
    };
    test(c);
    for (size_t k = 0; k < n; k += stride) test(c + 0.6 * (m.outline[k] - c));
    if (through + support < 3) return;
    if (through >= params_.see_through_fraction * samples) {
      if (++m.contradictions >= params_.see_through_frames) remove.push_back(m.id);
    } else {
      m.contradictions = 0;
    }
  });
  for (int id : remove) {
    erase(id);
    ++s.removed_seen_through;
  }
}

void PolygonMap::sweepFar(const Pose& T_world_base, MapUpdateStats& s) {
  if (polys_.empty()) return;
  const Eigen::Vector2d b(T_world_base.translation.x(), T_world_base.translation.y());
  const double yaw = T_world_base.yaw();
  const Eigen::Vector2d heading(std::cos(yaw), std::sin(yaw));
  auto it = polys_.lower_bound(sweep_cursor_);
  for (int k = 0; k < params_.sweep_per_frame && !polys_.empty(); ++k) {
    if (it == polys_.end()) it = polys_.begin();
    const MapPolygon& m = it->second;
    // Distance from the base to the polygon's bounding box, and whether it lies behind.
    const Eigen::Vector2d nearest = b.cwiseMax(m.bb_min).cwiseMin(m.bb_max);
    const bool behind = (0.5 * (m.bb_min + m.bb_max) - b).dot(heading) < 0.0;
    if (behind && (nearest - b).norm() > params_.drop_radius) {
      const int id = it->first;
      ++it;
      erase(id);
      ++s.removed_far;
    } else {
      ++it;
    }
    if (static_cast<size_t>(k + 1) >= polys_.size() + s.removed_far) break;
  }
  sweep_cursor_ = it == polys_.end() ? 0 : it->first;
}

std::vector<Polygon3> PolygonMap::polygons(bool all) const {
  std::vector<Polygon3> out;
  out.reserve(polys_.size());
  for (const auto& [id, m] : polys_) {
    if (!all && !m.confirmed) continue;
    if (params_.publish_shrink <= 0.0) {
      out.push_back(m.polygon);
      continue;
    }
    const Ring2 r = offsetXY(m.outline, -params_.publish_shrink);
    if (r.size() < 3) continue;  // narrower than twice the shrink: not a usable surface
    Polygon3 p = m.polygon;
    p.vertices.clear();
    for (const auto& v : r) p.vertices.emplace_back(v.x(), v.y(), p.heightAt(v.x(), v.y()));
    p.area = std::abs(signedArea(r));
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace polygmap::mapping
