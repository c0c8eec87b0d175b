#pragma once
/// @file Foot contact from force: what the walking controller and the contact stream both use
/// to decide that a foot carries load.

#include "polygmap/core/time.hpp"
#include "sim/physics/physics_params.hpp"

namespace polygmap::sim {

/// A foot's contact state from its normal force, with hysteresis and a debounce delay (the
/// filtering a real foot force sensor has): the foot becomes loaded once the force has stayed at
/// or above `on_force` for `delay` s, and unloaded once it has stayed at or below `off_force`
/// for `delay` s. Samples must come in time order.
class ContactDetector {
 public:
  explicit ContactDetector(const ContactDetectionParams& params = {}, bool loaded = true);

  /// One force sample (N) at time t (s); returns the state after it.
  bool update(Timestamp t, double force);

  bool loaded() const { return loaded_; }
  /// Time of the last change of state (the moment the detector switched), s.
  Timestamp lastChange() const { return t_change_; }

 private:
  ContactDetectionParams p_;
  bool loaded_;
  bool pending_ = false;        ///< the force is across the threshold towards the other state
  Timestamp t_pending_ = 0.0;   ///< since when
  Timestamp t_change_ = 0.0;
};

}  // namespace polygmap::sim
