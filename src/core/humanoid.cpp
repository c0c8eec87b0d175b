#include "polygmap/core/humanoid.hpp"

namespace polygmap {

void registerParams(const ParamRegistry::Scope& s, HumanoidDimensions& p) {
  s.add("hip_spacing", &p.hip_spacing, 0.05, 0.5, "distance between the hip joints, m (KUAVO: 0.174)");
  s.add("hip_below_base", &p.hip_below_base, 0.0, 0.3, "hip joints below the base origin, m");
  s.add("thigh", &p.thigh, 0.1, 0.8, "thigh length, hip to knee, m (KUAVO: 0.284)");
  s.add("shank", &p.shank, 0.1, 0.8, "shank length, knee to ankle, m (KUAVO: 0.346)");
  const auto f = s.scope("foot");
  f.add("length", &p.foot.length, 0.05, 0.5, "sole length, m (KUAVO: 0.26)");
  f.add("width", &p.foot.width, 0.03, 0.3, "sole width, m (KUAVO: 0.096)");
  f.add("ankle_to_toe", &p.foot.ankle_to_toe, 0.0, 0.5, "toe edge ahead of the point under the ankle, m");
  f.add("sole_height", &p.foot.sole_height, 0.0, 0.2, "ankle joint height above the sole, m (KUAVO: 0.06)");
  const auto b = s.scope("body");
  b.add("thigh_radius", &p.body.thigh_radius, 0.0, 0.3, "thigh capsule radius (self-filter, simulator), m");
  b.add("shank_radius", &p.body.shank_radius, 0.0, 0.3, "shank capsule radius (self-filter, simulator), m");
  b.add("foot_top", &p.body.foot_top, 0.0, 0.3, "the foot's top above the sole (self-filter, simulator), m");
  s.check([&p] {
    return p.foot.ankle_to_toe <= p.foot.length ? std::string()
                                                 : std::string("robot.foot.ankle_to_toe must be <= robot.foot.length");
  });
}

}  // namespace polygmap
