#pragma once
/// @file Parameters of the physical robot (config section "physics"): MuJoCo's settings, the
/// actuators' rotor inertia and friction, the walking controller's gains and timing, the foot
/// force sensors' contact detection and the fall criteria. Header-only plain structs (the config
/// loader includes them). Masses, shapes and joint limits are the robot's (section "robot").

#include <string>

#include <Eigen/Core>

#include "polygmap/core/param_registry.hpp"

namespace polygmap::sim {

/// MuJoCo's contact model for every contact (applied through <option o_solref o_solimp> with the
/// override flag, so the scene's geoms and the robot's meet with the same softness).
struct ContactParams {
  /// solref timeconst: the contact's spring-damper time constant, s (>= 2 timesteps for stability).
  /// 0.005 s with dampratio 1 keeps a standing 45 kg robot's feet within ~1 mm of the tread.
  double timeconst = 0.005;
  double dampratio = 1.0;        ///< solref dampratio (1 = critically damped)
  Eigen::Vector3d solimp{0.95, 0.99, 0.001};  ///< solimp dmin, dmax, width (m)
  double friction = 1.0;         ///< sliding friction of the soles (rubber on a hard tread)
  /// MuJoCo's friction constraints are soft like the normal ones, so a sole under a steady
  /// tangential load creeps; an elliptic cone with a high friction-to-normal impedance ratio
  /// and the no-slip pass stop the creep (a stance foot turned 1.3 deg in one step without).
  double impratio = 10.0;
  int noslip_iterations = 4;     ///< MuJoCo noslip solver iterations (0 = off)
};

/// One joint group's actuator and PD gains (the PD acts on the inverse-kinematics targets on top
/// of the inverse-dynamics feed-forward).
struct JointGroupParams {
  double armature = 0.05;  ///< reflected rotor inertia, kg m^2
  double damping = 0.5;    ///< viscous joint friction, N m s/rad
  double kp = 600.0;       ///< position gain, N m/rad
  double kd = 20.0;        ///< velocity gain, N m s/rad
};

/// Contact detection from a foot's force sensors (the controller's and the contact stream's):
/// the foot is loaded once its normal force exceeds `on_force` for `delay` s, unloaded once it
/// stays below `off_force` for `delay` s.
struct ContactDetectionParams {
  double on_force = 60.0;   ///< N (about 14 % of the robot's weight)
  double off_force = 30.0;  ///< N
  double delay = 0.005;     ///< s: a real sensor's filtering and debounce
};

/// The walking controller (sim/physics/walking_controller.hpp).
struct WalkingControllerParams {
  double rate_hz = 1000.0;          ///< control rate, Hz (a multiple of the physics rate's divisor)
  double preview_time = 1.6;        ///< ZMP preview horizon, s
  double preview_dt = 0.005;        ///< ZMP preview control period, s
  double preview_q = 1.0;           ///< weight of the ZMP tracking error (Kajita's Q_e)
  double preview_r = 1e-6;          ///< weight of the CoM jerk (Kajita's R)
  /// From rest, a plan first holds the ZMP reference where it is for this long (the preview
  /// servo then sees the weight shift coming: a shift appearing within its horizon makes it jerk
  /// the CoM, 17 m/s^2 for one appearing at once), s.
  double start_hold_time = 1.0;
  double weight_shift_time = 0.6;   ///< ... then moves it to the first stance foot over this time, s
  double dcm_gain = 0.0;            ///< stabiliser: CoM reference shift per m of DCM error (0 = off)
  double search_speed = 0.15;       ///< late touchdown: the foot keeps descending at this speed, m/s
  double search_depth = 0.04;       ///< ... at most this far below the planned landing, m
  double early_contact_phase = 0.5; ///< force is taken as the landing only after this fraction of the swing
  /// ... and only with the sole within this height above its planned landing, m: a descending
  /// foot whose heel brushes the nosing it is leaving has not landed (it swings on, off the edge).
  double touchdown_height_gate = 0.03;
  /// Attitude: gyro integration pulled towards the loaded soles' kinematics (a flat sole fixes
  /// the base's roll and pitch exactly) with this gain, 1/s. The accelerometer's tilt is biased
  /// by the walking accelerations (0.3 deg, 6 mm at the foot, in one step).
  double attitude_gain = 2.0;
  bool tilt_from_imu = false;       ///< roll and pitch from the accelerometer (else from the soles' kinematics too)
  double tilt_gain = 0.5;           ///< accelerometer tilt correction gain, 1/s
  double tilt_gate = 1.5;           ///< skip the tilt correction when | |f - a_ref| - g | exceeds this, m/s^2
  /// Pelvis position PD on the desired base acceleration, 1/s^2. A CoM acceleration moves the
  /// ZMP by z_c / g per m/s^2 (7.7 cm at z_c = 0.76 m): gains of the order of the pendulum's
  /// omega^2 (13 1/s^2) keep a centimetre's error within the sole.
  double base_kp = 40.0;
  double base_kd = 10.0;            ///< ... its velocity gain, 1/s
  double attitude_kp = 100.0;       ///< torso attitude PD on the desired angular acceleration, 1/s^2
  double attitude_kd = 20.0;        ///< ... its rate gain, 1/s
  double swing_kp = 900.0;          ///< swing leg joint PD on the desired joint acceleration, 1/s^2
  double swing_kd = 60.0;           ///< ... its rate gain, 1/s
  /// A leg's Jacobian is inverted with damping once its smallest singular value falls below
  /// this (a straight knee: the trailing leg at a long stride's lift-off reaches 0.003, and its
  /// exact inverse asked every joint for its torque limit), the damping growing to this value
  /// at the singularity (Nakamura's damped least squares). Above it the inverse is exact.
  double leg_singular_threshold = 0.03;
  /// A stance sole's horizontal position and yaw held at its anchor by the swing gains (a
  /// landing foot that bounces off the tread does not drift with the body).
  bool stance_hold = true;
  /// The contact wrenches' centre of pressure is kept within this half-length (along the sole)
  /// and half-width (across) of the sole's centre, m. Not the whole sole: a sole may overhang a
  /// nosing by 5.5 cm at the heel or 5 cm at the toe (planning.max_heel_overhang,
  /// max_toe_overhang), and the controller does not know which part rests on the tread.
  double cop_half_length = 0.05;
  double cop_half_width = 0.03;
  /// A stance sole's yaw moment is kept within friction × this × its normal force: a sole's
  /// torsional friction is that of its pressure patch (a uniformly pressed 26 × 9.6 cm sole
  /// holds up to about 0.07 m × μ F_z, halved for a patch that is not uniform). Beyond it the
  /// stance foot spins (0.17 rad at a swing's lift-off on the spiral); within it the base's yaw
  /// acceleration gives way instead, m.
  double yaw_moment_arm = 0.03;
  double min_foot_force = 10.0;     ///< a stance foot's wrench pushes at least this hard (else it carries nothing), N
  JointGroupParams hip{0.05, 0.5, 100.0, 4.0};
  JointGroupParams knee{0.05, 0.5, 100.0, 4.0};
  JointGroupParams ankle{0.03, 0.3, 50.0, 2.0};
};

/// Fall criteria (the run ends as a failure).
struct FallParams {
  double min_base_height = 0.45;  ///< base below this above the lower foot's sole, m
  double max_tilt_deg = 30.0;     ///< torso tilt from upright, deg
};

/// The "physics" config section.
struct PhysicsParams {
  /// The physical robot's joint zero offsets (sigma per joint, rad), after its kinematic
  /// calibration; its encoders otherwise read through sim.encoders (backlash, noise). Both the
  /// walking controller and the pipeline read these encoders. A foot lands where the legs'
  /// kinematics say, so this sets the landing error: e_m grew by ~3.6 mm per 0.001 rad on
  /// stairs_4 DS (0.001: 4.7 mm, 0.003: 11 mm; at sim.encoders.calibration_sigma's 0.005 rad,
  /// the hand-set zeros the kinematic robot's odometry drift assumes, 16-19 mm and an SS fall).
  double encoder_calibration_sigma = 0.001;
  double timestep = 0.001;           ///< MuJoCo timestep, s
  std::string integrator = "implicit";  ///< MuJoCo integrator: implicit (joint damping implicit), Euler or RK4
  ContactParams contact;
  ContactDetectionParams contact_detection;
  WalkingControllerParams controller;
  FallParams fall;
};

inline void registerParams(const ParamRegistry::Scope& s, JointGroupParams& p, const std::string& what) {
  s.add("armature", &p.armature, 0.0, 5.0, what + ": reflected rotor inertia, kg m^2");
  s.add("damping", &p.damping, 0.0, 100.0, what + ": viscous joint friction, N m s/rad");
  s.add("kp", &p.kp, 0.0, 1e5, what + ": PD position gain on the IK target, N m/rad");
  s.add("kd", &p.kd, 0.0, 1e4, what + ": PD velocity gain, N m s/rad");
}

inline void registerParams(const ParamRegistry::Scope& s, PhysicsParams& p) {
  s.add("encoder_calibration_sigma", &p.encoder_calibration_sigma, 0.0, 0.05,
        "physical robot: joint zero offset sigma after kinematic calibration, rad (its encoders otherwise as sim.encoders)");
  s.add("timestep", &p.timestep, 1e-4, 0.002, "MuJoCo timestep, s (1 ms or finer)");
  s.add("integrator", &p.integrator, {"implicit", "Euler", "RK4"}, "MuJoCo integrator");
  const auto c = s.scope("contact");
  c.add("timeconst", &p.contact.timeconst, 1e-4, 0.1, "contact solref time constant, s (>= 2 timesteps)");
  c.add("dampratio", &p.contact.dampratio, 0.1, 10.0, "contact solref damping ratio");
  c.add("solimp", &p.contact.solimp, 0.0, 1.0, "contact solimp [dmin, dmax, width m]");
  c.add("friction", &p.contact.friction, 0.05, 3.0, "sole sliding friction coefficient");
  c.add("impratio", &p.contact.impratio, 1.0, 100.0, "friction-to-normal contact impedance ratio (elliptic cone)");
  c.add("noslip_iterations", &p.contact.noslip_iterations, 0, 100, "MuJoCo noslip solver iterations (0 = off)");
  const auto d = s.scope("contact_detection");
  d.add("on_force", &p.contact_detection.on_force, 1.0, 2000.0, "foot loaded above this normal force (after delay), N");
  d.add("off_force", &p.contact_detection.off_force, 0.0, 2000.0, "foot unloaded below this normal force (after delay), N");
  d.add("delay", &p.contact_detection.delay, 0.0, 0.2, "force sensor filtering and debounce, s");
  const auto w = s.scope("controller");
  auto& k = p.controller;
  w.add("rate_hz", &k.rate_hz, 100.0, 10000.0, "walking controller rate, Hz");
  w.add("preview_time", &k.preview_time, 0.2, 5.0, "ZMP preview horizon, s");
  w.add("preview_dt", &k.preview_dt, 0.001, 0.05, "ZMP preview control period, s");
  w.add("preview_q", &k.preview_q, 1e-6, 1e6, "ZMP preview: weight of the ZMP error");
  w.add("preview_r", &k.preview_r, 1e-12, 1.0, "ZMP preview: weight of the CoM jerk");
  w.add("start_hold_time", &k.start_hold_time, 0.0, 5.0, "from rest: the ZMP reference holds still this long before the weight shift, s");
  w.add("weight_shift_time", &k.weight_shift_time, 0.0, 5.0, "from rest: the weight shift to the first stance foot before a plan's first lift-off, s");
  w.add("dcm_gain", &k.dcm_gain, 0.0, 20.0, "stabiliser: CoM reference shift per m of divergent-component error");
  w.add("search_speed", &k.search_speed, 0.01, 1.0, "late touchdown: descent speed while searching for the tread, m/s");
  w.add("search_depth", &k.search_depth, 0.0, 0.2, "late touchdown: deepest search below the planned landing, m");
  w.add("attitude_gain", &k.attitude_gain, 0.0, 100.0, "attitude: gyro integration pulled towards the stance soles' kinematics, 1/s");
  w.add("tilt_from_imu", &k.tilt_from_imu, "attitude: roll and pitch from the accelerometer (else from the soles' kinematics)");
  w.add("tilt_gain", &k.tilt_gain, 0.0, 100.0, "attitude: accelerometer tilt correction gain, 1/s");
  w.add("tilt_gate", &k.tilt_gate, 0.0, 20.0, "attitude: skip the tilt correction when the compensated specific force is this far from g, m/s^2");
  w.add("early_contact_phase", &k.early_contact_phase, 0.0, 1.0, "foot force counts as the landing after this fraction of the swing");
  w.add("touchdown_height_gate", &k.touchdown_height_gate, 0.0, 0.5, "... and with the sole at most this high above its planned landing, m");
  w.add("base_kp", &k.base_kp, 0.0, 1e5, "pelvis position PD (desired base acceleration), 1/s^2");
  w.add("base_kd", &k.base_kd, 0.0, 1e3, "pelvis velocity gain, 1/s");
  w.add("attitude_kp", &k.attitude_kp, 0.0, 1e5, "torso attitude PD (desired angular acceleration), 1/s^2");
  w.add("attitude_kd", &k.attitude_kd, 0.0, 1e3, "torso angular rate gain, 1/s");
  w.add("swing_kp", &k.swing_kp, 0.0, 1e5, "swing leg joint PD (desired joint acceleration), 1/s^2");
  w.add("swing_kd", &k.swing_kd, 0.0, 1e3, "swing leg joint rate gain, 1/s");
  w.add("stance_hold", &k.stance_hold, "a stance sole's horizontal position and yaw held at its anchor (swing gains)");
  w.add("leg_singular_threshold", &k.leg_singular_threshold, 0.0, 1.0,
        "a leg Jacobian is inverted with damping below this smallest singular value (0 = always exact)");
  w.add("cop_half_length", &k.cop_half_length, 0.0, 0.3, "centre of pressure kept within this of the sole centre along the sole, m");
  w.add("cop_half_width", &k.cop_half_width, 0.0, 0.2, "centre of pressure kept within this of the sole centre across the sole, m");
  w.add("yaw_moment_arm", &k.yaw_moment_arm, 0.0, 0.2, "a stance sole's yaw moment kept within friction x this x its normal force, m");
  w.add("min_foot_force", &k.min_foot_force, 0.0, 500.0, "a stance foot's planned wrench pushes at least this hard, N");
  registerParams(w.scope("hip"), k.hip, "hip joints");
  registerParams(w.scope("knee"), k.knee, "knee joints");
  registerParams(w.scope("ankle"), k.ankle, "ankle joints");
  const auto f = s.scope("fall");
  f.add("min_base_height", &p.fall.min_base_height, 0.0, 2.0, "fall: base below this above the lower sole, m");
  f.add("max_tilt_deg", &p.fall.max_tilt_deg, 1.0, 90.0, "fall: torso tilt beyond this, deg");
  s.check([&p] {
    return p.contact.timeconst >= 2.0 * p.timestep ? std::string()
                                                   : std::string("physics.contact.timeconst must be >= 2 physics.timestep");
  });
  s.check([&p] {
    return p.contact_detection.off_force < p.contact_detection.on_force
               ? std::string()
               : std::string("physics.contact_detection.off_force must be < on_force");
  });
  s.check([&p] {
    return p.contact.solimp.x() <= p.contact.solimp.y() && p.contact.solimp.y() < 1.0 && p.contact.solimp.z() > 0.0
               ? std::string()
               : std::string("physics.contact.solimp must be dmin <= dmax < 1 and width > 0");
  });
}

}  // namespace polygmap::sim
