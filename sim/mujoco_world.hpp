#pragma once
/// @file A loaded MuJoCo model and its state (mjModel + mjData), with MuJoCo's process-wide error
/// and warning handlers replaced so that MuJoCo can never wait for Enter or exit the process.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "polygmap/core/pose.hpp"

// MuJoCo's types, forward declared so that this header does not pull in mujoco.h.
struct mjModel_;
struct mjData_;
typedef struct mjModel_ mjModel;
typedef struct mjData_ mjData;

namespace polygmap::sim {

/// MuJoCo reported an error (mju_error) while running: the message is MuJoCo's, in one line.
/// Errors while loading a model are reported as InputError instead (the model is bad input).
class MujocoError : public std::runtime_error {
 public:
  explicit MujocoError(const std::string& message) : std::runtime_error(message) {}
};

/// Installs, once per process, MuJoCo's user error and warning handlers: an error throws
/// MujocoError (MuJoCo's default prints, waits for Enter and calls exit()); a warning is recorded
/// (see lastMujocoWarning()) and never printed. Called by every MujocoWorld and DepthRenderer
/// constructor; safe to call from any thread, any number of times.
void installMujocoHandlers();

/// The last warning MuJoCo reported in this process (empty if none), in one line.
std::string lastMujocoWarning();

/// A MuJoCo world: owns the compiled model (mjModel) and its state (mjData), freed on
/// destruction; movable, not copyable. Poses are in MuJoCo's world frame, which polygmap uses as
/// its `world` frame (z up, REP-103).
///
/// The robot is kinematic: its links are mocap bodies whose poses the caller sets with
/// setMocapPose() before forward() recomputes the geometry that DepthRenderer draws.
class MujocoWorld {
 public:
  /// Compiles an MJCF document held in memory (through MuJoCo's virtual file system, so no
  /// temporary file is written). Assets must be inline (e.g. <mesh vertex="...">): there is no
  /// directory to resolve relative file names against. Runs forward() once.
  /// @throws InputError "MJCF: <MuJoCo's message>" (one line) when MuJoCo refuses the model.
  static MujocoWorld fromXml(const std::string& xml);

  /// Compiles an MJCF file (relative asset paths resolve against its folder). Runs forward().
  /// @throws InputError "<path>: <MuJoCo's message>" when the file is missing or refused.
  static MujocoWorld fromFile(const std::string& path);

  MujocoWorld(MujocoWorld&&) noexcept;
  MujocoWorld& operator=(MujocoWorld&&) noexcept;
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;
  ~MujocoWorld();

  /// Index of the mocap body named `body` in mjData::mocap_pos.
  /// @throws InputError if there is no such body or it is not a mocap body.
  int mocapId(const std::string& body) const;

  /// Sets the pose of mocap body `body` (T_world_body). Takes effect at the next forward().
  /// @throws InputError for an unknown / non-mocap body or a non-finite pose.
  void setMocapPose(const std::string& body, const Pose& T_world_body);
  /// Same, by mocapId() (no name lookup: for per-frame updates of many links).
  void setMocapPose(int mocap_id, const Pose& T_world_body);

  /// Recomputes positions, orientations and everything else MuJoCo derives from the state
  /// (mj_forward).
  void forward();

  /// World pose of the body named `body` as of the last forward().
  /// @throws InputError if there is no such body.
  Pose bodyPose(const std::string& body) const;

  /// The model (offscreen buffer size in vis.global.offwidth/offheight, geom names, ...).
  const mjModel* model() const { return model_.get(); }
  mjModel* model() { return model_.get(); }
  /// The state.
  const mjData* data() const { return data_.get(); }
  mjData* data() { return data_.get(); }

  /// A number unique to this loaded model in the process (not reused after destruction), so
  /// caches keyed on a model (DepthRenderer's GL context) never confuse two models.
  std::uint64_t uid() const { return uid_; }

 private:
  struct ModelDeleter { void operator()(mjModel* m) const; };
  struct DataDeleter { void operator()(mjData* d) const; };
  MujocoWorld(mjModel* m);

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  std::uint64_t uid_ = 0;
};

}  // namespace polygmap::sim
