#include "polygmap/estimation/leg_kinematics.hpp"

namespace polygmap::estimation {

void AnalyticLegKinematics::contacts(const LegJointVector& q, const LegJointVector& dq, ContactKinematics& out) const {
  for (Side side : {Side::Left, Side::Right}) {
    const int o = kJointsPerLeg * static_cast<int>(side);
    const LegAngles ql = q.segment<kJointsPerLeg>(o), dql = dq.segment<kJointsPerLeg>(o);
    const std::array<Eigen::Vector3d, 4> p = fk_.contactsInBase(side, ql);
    for (int c = 0; c < 4; ++c) {
      const int i = contactIndex(side, static_cast<Corner>(c));
      out.position[i] = p[c];
      out.velocity[i] = fk_.contactJacobian(side, static_cast<Corner>(c), ql) * dql;
    }
  }
}

}  // namespace polygmap::estimation
