#pragma once
/// @file The paper's 30-state linear Kalman filter over the base and the 8 foot contacts.

#include <array>

#include <Eigen/Core>

#include "polygmap/core/foot.hpp"
#include "polygmap/estimation/estimation_params.hpp"
#include "polygmap/estimation/leg_kinematics.hpp"

namespace polygmap::estimation {

/// Linear Kalman filter of the paper ("Forward Kinematics"):
///
///   x = [ᵂp_base, ᵂv_base, ᵂp_c1 … ᵂp_c8] ∈ R³⁰ (world frame),  x_{k+1} = A x_k + B u_k,
///   A = [I Δt·I 0; 0 I 0; 0 0 I₂₄],  B = [½Δt²·I; Δt·I; 0₂₄],  u = ᵂa_base,
///
/// observed through y = [ᴮp_c; ᴮv_c; h_c] ∈ R⁵⁶ where (with the base orientation R and the
/// angular rate ω known) the rows are, per contact i,
///   ᵂR ᴮp_ci                 = p_ci − p_base            (contact position relative to the base),
///   ᵂR (ᴮv_ci + ω × ᴮp_ci)   = −v_base                  (a stance contact does not move),
///   h_ci                     = p_ci,z                   (the height of the ground under it).
/// A contact in swing gets its process noise and its velocity and height measurement variances
/// multiplied by `swing_inflation`, so its state follows the foot (through the position row)
/// without pulling the base. Process noise is Q = diag(σ²)·Δt.
///
/// The update processes the 56 rows one scalar at a time; with a diagonal R this equals the
/// batch update K = P Hᵀ (H P Hᵀ + R)⁻¹ exactly and exploits H's ±1 sparsity (see the tests).
class LegKalmanFilter {
 public:
  /// Sizes and fixed-size types: the state x (base position and velocity, 8 contact positions;
  /// world frame, m and m/s), its covariance, B (the input u is the base's world acceleration,
  /// m/s^2), the measurement y and H, and per contact (contactIndex order) its stance flag (true =
  /// loaded) and ground height (world z, m).
  static constexpr int kStates = 30;
  static constexpr int kMeasurements = 56;
  using StateVector = Eigen::Matrix<double, kStates, 1>;
  using StateMatrix = Eigen::Matrix<double, kStates, kStates>;
  using InputMatrix = Eigen::Matrix<double, kStates, 3>;
  using MeasurementVector = Eigen::Matrix<double, kMeasurements, 1>;
  using MeasurementMatrix = Eigen::Matrix<double, kMeasurements, kStates>;
  using Stance = std::array<bool, kNumContacts>;
  using Heights = std::array<double, kNumContacts>;

  /// A filter with the noise model `params`; reset() sets its state.
  explicit LegKalmanFilter(const KalmanParams& params = {});

  /// Sets the state and the initial covariance (diagonal, from `initial_*_sigma`).
  void reset(const Eigen::Vector3d& p_base, const Eigen::Vector3d& v_base,
             const std::array<Eigen::Vector3d, kNumContacts>& contacts_world);

  /// x ← A x + B u, P ← A P Aᵀ + Q(Δt, stance).
  void predict(const Eigen::Vector3d& a_world, double dt, const Stance& stance);
  /// The measurement update with y (see `measurement`) and the stance flags.
  void update(const MeasurementVector& y, const Stance& stance);

  /// Builds y from the kinematics, the base orientation ᵂR_base, the bias-corrected angular
  /// rate ω (base frame) and the contact heights.
  static MeasurementVector measurement(const Eigen::Matrix3d& R_world_base, const Eigen::Vector3d& omega_base,
                                       const ContactKinematics& kin, const Heights& heights);

  // The model matrices, for tests and tools (the filter itself never forms them densely).
  static StateMatrix A(double dt);
  static InputMatrix B(double dt);
  static MeasurementMatrix H();
  StateMatrix Q(double dt, const Stance& stance) const;
  MeasurementVector Rdiag(const Stance& stance) const;

  /// The state x and its covariance P; parts of x: ᵂp_base (m), ᵂv_base (m/s), contact i's
  /// ᵂp_ci (m, i = contactIndex).
  const StateVector& state() const { return x_; }
  const StateMatrix& covariance() const { return P_; }
  Eigen::Vector3d basePosition() const { return x_.head<3>(); }
  Eigen::Vector3d baseVelocity() const { return x_.segment<3>(3); }
  Eigen::Vector3d contact(int i) const { return x_.segment<3>(6 + 3 * i); }

  /// Overwrites the state (loosely coupled corrections); the covariance is kept.
  void setState(const StateVector& x) { x_ = x; }

 private:
  KalmanParams params_;
  StateVector x_ = StateVector::Zero();
  StateMatrix P_ = StateMatrix::Identity();
};

}  // namespace polygmap::estimation
