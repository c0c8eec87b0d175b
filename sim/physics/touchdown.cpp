#include "sim/physics/touchdown.hpp"

namespace polygmap::sim {

ContactDetector::ContactDetector(const ContactDetectionParams& params, bool loaded) : p_(params), loaded_(loaded) {}

bool ContactDetector::update(Timestamp t, double force) {
  const bool towards_other = loaded_ ? !(force > p_.off_force) : force >= p_.on_force;
  if (!towards_other) {
    pending_ = false;
    return loaded_;
  }
  if (!pending_) {
    pending_ = true;
    t_pending_ = t;
  }
  if (t - t_pending_ >= p_.delay - 1e-12) {
    loaded_ = !loaded_;
    pending_ = false;
    t_change_ = t;
  }
  return loaded_;
}

}  // namespace polygmap::sim
