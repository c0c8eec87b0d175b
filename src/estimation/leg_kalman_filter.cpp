#include "polygmap/estimation/leg_kalman_filter.hpp"

namespace polygmap::estimation {

namespace {
constexpr int kPosRows = 0;    // rows 0..23: p_ci - p_base
constexpr int kVelRows = 24;   // rows 24..47: -v_base
constexpr int kHeightRows = 48;  // rows 48..55: p_ci,z
inline double sq(double v) { return v * v; }
}  // namespace

LegKalmanFilter::LegKalmanFilter(const KalmanParams& params) : params_(params) {}

void LegKalmanFilter::reset(const Eigen::Vector3d& p_base, const Eigen::Vector3d& v_base,
                            const std::array<Eigen::Vector3d, kNumContacts>& contacts_world) {
  x_.head<3>() = p_base;
  x_.segment<3>(3) = v_base;
  for (int i = 0; i < kNumContacts; ++i) x_.segment<3>(6 + 3 * i) = contacts_world[i];
  P_.setZero();
  const double sp = sq(params_.initial_position_sigma), sv = sq(params_.initial_velocity_sigma);
  for (int k = 0; k < kStates; ++k) P_(k, k) = (k >= 3 && k < 6) ? sv : sp;
}

LegKalmanFilter::StateMatrix LegKalmanFilter::A(double dt) {
  StateMatrix A = StateMatrix::Identity();
  A.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  return A;
}

LegKalmanFilter::InputMatrix LegKalmanFilter::B(double dt) {
  InputMatrix B = InputMatrix::Zero();
  B.block<3, 3>(0, 0) = 0.5 * dt * dt * Eigen::Matrix3d::Identity();
  B.block<3, 3>(3, 0) = dt * Eigen::Matrix3d::Identity();
  return B;
}

LegKalmanFilter::MeasurementMatrix LegKalmanFilter::H() {
  MeasurementMatrix H = MeasurementMatrix::Zero();
  for (int i = 0; i < kNumContacts; ++i) {
    for (int a = 0; a < 3; ++a) {
      H(kPosRows + 3 * i + a, a) = -1.0;
      H(kPosRows + 3 * i + a, 6 + 3 * i + a) = 1.0;
      H(kVelRows + 3 * i + a, 3 + a) = -1.0;
    }
    H(kHeightRows + i, 6 + 3 * i + 2) = 1.0;
  }
  return H;
}

LegKalmanFilter::StateMatrix LegKalmanFilter::Q(double dt, const Stance& stance) const {
  StateMatrix Q = StateMatrix::Zero();
  for (int a = 0; a < 3; ++a) {
    Q(a, a) = sq(params_.base_position_noise) * dt;
    Q(3 + a, 3 + a) = sq(params_.base_velocity_noise) * dt;
  }
  for (int i = 0; i < kNumContacts; ++i) {
    const double q = sq(params_.contact_noise) * dt * (stance[i] ? 1.0 : params_.swing_inflation);
    for (int a = 0; a < 3; ++a) Q(6 + 3 * i + a, 6 + 3 * i + a) = q;
  }
  return Q;
}

LegKalmanFilter::MeasurementVector LegKalmanFilter::Rdiag(const Stance& stance) const {
  MeasurementVector r;
  for (int i = 0; i < kNumContacts; ++i) {
    const double inflate = stance[i] ? 1.0 : params_.swing_inflation;
    for (int a = 0; a < 3; ++a) {
      r(kPosRows + 3 * i + a) = sq(params_.contact_position_noise);
      r(kVelRows + 3 * i + a) = sq(params_.contact_velocity_noise) * inflate;
    }
    r(kHeightRows + i) = sq(params_.contact_height_noise) * inflate;
  }
  return r;
}

void LegKalmanFilter::predict(const Eigen::Vector3d& a, double dt, const Stance& stance) {
  // x <- A x + B u
  x_.head<3>() += dt * x_.segment<3>(3) + 0.5 * dt * dt * a;
  x_.segment<3>(3) += dt * a;
  // P <- A P A^T: A only adds dt * (velocity rows/cols) to the position rows/cols.
  P_.topRows<3>() += dt * P_.middleRows<3>(3);
  P_.leftCols<3>() += dt * P_.middleCols<3>(3);
  // + Q (diagonal)
  const double qp = sq(params_.base_position_noise) * dt, qv = sq(params_.base_velocity_noise) * dt;
  for (int a3 = 0; a3 < 3; ++a3) {
    P_(a3, a3) += qp;
    P_(3 + a3, 3 + a3) += qv;
  }
  for (int i = 0; i < kNumContacts; ++i) {
    const double q = sq(params_.contact_noise) * dt * (stance[i] ? 1.0 : params_.swing_inflation);
    for (int a3 = 0; a3 < 3; ++a3) P_(6 + 3 * i + a3, 6 + 3 * i + a3) += q;
  }
}

void LegKalmanFilter::update(const MeasurementVector& y, const Stance& stance) {
  const MeasurementVector r = Rdiag(stance);
  StateVector Ph;
  // One scalar row h (at most two nonzeros, +1 at `plus` and -1 at `minus`; -1 = none).
  auto row = [&](int plus, int minus, double yk, double rk) {
    if (plus >= 0 && minus >= 0) {
      Ph = P_.col(plus) - P_.col(minus);
    } else if (plus >= 0) {
      Ph = P_.col(plus);
    } else {
      Ph = -P_.col(minus);
    }
    const double hPh = (plus >= 0 ? Ph(plus) : 0.0) - (minus >= 0 ? Ph(minus) : 0.0);
    const double hx = (plus >= 0 ? x_(plus) : 0.0) - (minus >= 0 ? x_(minus) : 0.0);
    const double s = hPh + rk;
    x_.noalias() += Ph * ((yk - hx) / s);
    P_.noalias() -= (Ph / s) * Ph.transpose();
  };
  for (int i = 0; i < kNumContacts; ++i) {
    for (int a = 0; a < 3; ++a) {
      const int k = kPosRows + 3 * i + a;
      row(6 + 3 * i + a, a, y(k), r(k));
    }
  }
  for (int i = 0; i < kNumContacts; ++i) {
    for (int a = 0; a < 3; ++a) {
      const int k = kVelRows + 3 * i + a;
      row(-1, 3 + a, y(k), r(k));
    }
  }
  for (int i = 0; i < kNumContacts; ++i) row(6 + 3 * i + 2, -1, y(kHeightRows + i), r(kHeightRows + i));
  // Keep P exactly symmetric against round-off.
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

LegKalmanFilter::MeasurementVector LegKalmanFilter::measurement(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega,
                                                                const ContactKinematics& kin, const Heights& heights) {
  MeasurementVector y;
  for (int i = 0; i < kNumContacts; ++i) {
    y.segment<3>(kPosRows + 3 * i) = R * kin.position[i];
    y.segment<3>(kVelRows + 3 * i) = R * (kin.velocity[i] + omega.cross(kin.position[i]));
    y(kHeightRows + i) = heights[i];
  }
  return y;
}

}  // namespace polygmap::estimation
