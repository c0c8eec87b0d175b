#pragma once
/// @file The state estimator: IMU + joint encoders + foot contacts through the 30-state linear
/// Kalman filter, fused with late LIO poses on SE(3). Outputs the paper's three odometries.

#include <deque>
#include <functional>
#include <memory>
#include <optional>

#include "polygmap/core/sensor_data.hpp"
#include "polygmap/estimation/estimation_params.hpp"
#include "polygmap/estimation/leg_kalman_filter.hpp"
#include "polygmap/estimation/leg_kinematics.hpp"
#include "polygmap/estimation/orientation_estimator.hpp"

namespace polygmap::estimation {

/// Height (world z, m) of the ground under a contact point at touchdown, e.g. the polygon map's
/// tread height under the foot; nullopt when unknown (the filter then keeps the contact's
/// height at touchdown). Argument: the contact's estimated world position.
using TreadHeightProvider = std::function<std::optional<double>(const Eigen::Vector3d& contact_world)>;

/// One output per IMU sample: the three curves of the paper's Fig. 4, all ᵂT_base.
struct Odometry {
  Timestamp t = 0.0;
  Pose odom_base;   ///< the filter alone (IMU + kinematics), never corrected by LIO
  Eigen::Vector3d v_base = Eigen::Vector3d::Zero();  ///< its base velocity, world, m/s
  Pose odom_fused;  ///< the LIO-corrected filter (loosely coupled)
  Eigen::Vector3d v_fused = Eigen::Vector3d::Zero();
  bool has_lidar = false;  ///< odom_lidar holds a LIO pose
  Timestamp t_lidar = 0.0; ///< measurement time of odom_lidar (the latest LIO sample received)
  Pose odom_lidar;         ///< ᵂT_lidar (ᴮT_lidar)⁻¹ of the latest LIO sample (raw, ungated)
};

/// What the estimator accepted and refused (rejected samples never change the estimate).
struct EstimatorStats {
  long imu = 0, joints = 0, contacts = 0, lio = 0;  ///< samples accepted
  long rejected_non_finite = 0;  ///< NaN/Inf anywhere in a sample (or a non-unit quaternion)
  long rejected_backward = 0;    ///< timestamp not after the previous one of its stream (or t_arrival < t)
  long imu_gaps = 0;             ///< IMU steps longer than max_imu_gap (integrated as max_imu_gap)
  long lio_gated = 0;            ///< LIO samples refused by the innovation gate
  long lio_followed_jump = 0;    ///< LIO samples accepted after a jump persisted gate_hold
  long lio_too_old = 0;          ///< LIO samples older than the buffered filter history
  long lio_limited = 0;          ///< LIO corrections clipped to max_step / max_step_rotation
  long waiting = 0;              ///< IMU samples before the first joint sample (no output)
  /// Samples refused as invalid or out of order.
  long rejected() const { return rejected_non_finite + rejected_backward; }
};

/// The estimator of the paper's "Multi-Sensor Fusion based State Estimation".
///
/// Two filter channels run on every IMU sample, each an `OrientationEstimator` and a
/// `LegKalmanFilter` fed u = ᵂR f − g e_z and the kinematic measurement: `odom_base` (never
/// corrected) and `odom_fused`. A LIO sample (the LiDAR pose at time t, arriving later) is
/// converted to the base, compared against the fused channel's state buffered at t (linear/slerp
/// interpolation), gated, and blended with the complementary filter (α = τ/(τ+Δt), Δt = time
/// since the previous LIO sample clamped to max_dt); the blend defines a world-frame rigid
/// correction C = T_fused(t) T_kf(t)⁻¹ (its step clipped to max_step / max_step_rotation) that is
/// applied to the fused channel's whole state now (base, velocity, contacts, touchdown heights,
/// orientation) and to its buffered history after t — the correction is carried forward and the
/// filter itself is corrected, so kinematic drift stays bounded. Jumps above the gate are refused
/// until they persist for gate_hold, then followed at the clipped rate. Without an initial pose
/// the first LIO sample aligns both channels to it.
///
/// Feed samples in arrival order; LIO samples whose time is ahead of the IMU wait in a queue.
class StateEstimator {
 public:
  /// An estimator over `kinematics` (shared, const). Throws InputError when it is null.
  StateEstimator(const EstimationParams& params, std::shared_ptr<const LegKinematics> kinematics);

  /// Sets ᵂT_base at the first IMU sample (call before feeding samples).
  void setInitialPose(const Pose& T_world_base);
  /// Overrides the LiDAR mount ᴮT_lidar of the config (e.g. a dataset's calibration).
  void setLidarInBase(const Pose& T_base_lidar);
  /// Tread heights for the fused channel's contacts at touchdown (see TreadHeightProvider; a
  /// height farther than `tread_height_gate` from the touchdown height is ignored).
  void setTreadHeightProvider(TreadHeightProvider provider) { tread_height_ = std::move(provider); }

  /// A joint or contact sample (the latest is used at the next IMU step). Returns false when
  /// rejected (non-finite, or stamped before the previous one).
  bool addJoints(const JointSample& s);
  bool addContacts(const ContactSample& s);
  /// A LIO sample at its arrival. Returns false when rejected (invalid, backward).
  bool addLio(const LioSample& s);
  /// One filter step; the odometry at s.t, or nullopt when rejected or not yet initialised.
  std::optional<Odometry> addImu(const ImuSample& s);

  /// What was accepted and refused so far.
  const EstimatorStats& stats() const { return stats_; }
  /// The fused channel's and the filter-only channel's Kalman filters (world frame).
  const LegKalmanFilter& fusedFilter() const { return fused_.kf; }
  const LegKalmanFilter& baseFilter() const { return base_.kf; }
  /// ᴮT_lidar in use (the config's mount, or setLidarInBase).
  Pose lidarInBase() const { return T_base_lidar_; }

 private:
  struct Channel {
    OrientationEstimator orientation;
    LegKalmanFilter kf;
    bool started = false;
    LegKalmanFilter::Stance stance{};
    LegKalmanFilter::Heights heights{};
    std::array<bool, kNumContacts> height_from_map{};
  };
  struct HistoryEntry {
    Timestamp t;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };

  void stepChannel(Channel& c, const ImuSample& s, double dt, const ContactKinematics& kin,
                   const LegKalmanFilter::Stance& stance, bool use_map);
  void processLio(const LioSample& s);
  /// Applies the world-frame rigid correction (R, t) to a channel's state.
  static void applyCorrection(Channel& c, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
  Pose channelPose(const Channel& c) const { return Pose(c.orientation.orientation(), c.kf.basePosition()); }

  EstimationParams params_;
  std::shared_ptr<const LegKinematics> kinematics_;
  TreadHeightProvider tread_height_;
  Pose T_base_lidar_;
  std::optional<Pose> initial_pose_;
  Channel base_, fused_;
  EstimatorStats stats_;

  std::optional<JointSample> joints_;
  ContactSample contacts_;
  bool have_contacts_ = false;
  Timestamp t_imu_ = -1.0;
  ContactKinematics kin_;

  std::deque<HistoryEntry> history_;
  std::deque<LioSample> pending_lio_;
  Timestamp t_lio_received_ = -1.0;  ///< latest LIO measurement time accepted into the queue
  Timestamp t_lio_used_ = -1.0;      ///< latest LIO measurement time blended
  Timestamp gate_since_ = -1.0;      ///< start of the current run of gated samples (-1: none)
  bool aligned_ = false;             ///< an initial pose or a first LIO sample fixed the world frame
  /// LIO samples averaged into the fused pose since a LIO sample aligned it (0: aligned by an
  /// initial pose, or not yet): see processLio.
  int lio_averaged_ = 0;
  int lio_z_averaged_ = 0;  ///< the same for the height, whose weight (tau_z) takes over later
  bool has_lidar_ = false;
  Timestamp t_lidar_ = 0.0;
  Pose odom_lidar_;
};

}  // namespace polygmap::estimation
