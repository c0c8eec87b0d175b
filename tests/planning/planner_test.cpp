// Footstep planner on hand-built stair maps: timing of DS and SS, up / landing / down with every
// foot on a tread, continuity and velocity bounds, reach limits and bad input.
#include <cmath>

#include <gtest/gtest.h>

#include "polygmap/foothold/foothold_generator.hpp"
#include "polygmap/planning/footstep_planner.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {

TorsoPose startAt(double x, double y = 0.0, double yaw = 0.0) {
  TorsoPose t;
  t.position = {x, y, 0.72};
  t.yaw = yaw;
  return t;
}

/// The floor, a 1 m landing at 0.612 m (x 1.38-2.38, surface 6) and three descending treads
/// (9, 10, 11) with the cracks between them a camera leaves.
std::vector<Polygon3> landingAndDescent() {
  using test::rect;
  return {rect(-0.44, 6.0, -2.6, 2.6, 0.0, 1), rect(1.38, 2.38, -0.75, 0.75, 0.612, 6), rect(2.43, 2.73, -0.75, 0.75, 0.491, 9),
          rect(2.79, 3.08, -0.75, 0.75, 0.369, 10), rect(3.16, 3.42, -0.75, 0.75, 0.246, 11)};
}

}  // namespace


namespace {

bool insideRing(const Polygon3& p, const Eigen::Vector2d& q, double tol) {
  // Axis-aligned test polygons: inside the bounding box shrunk by -tol.
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& v : p.vertices) {
    x0 = std::min(x0, v.x());
    x1 = std::max(x1, v.x());
    y0 = std::min(y0, v.y());
    y1 = std::max(y1, v.y());
  }
  return q.x() >= x0 - tol && q.x() <= x1 + tol && q.y() >= y0 - tol && q.y() <= y1 + tol;
}

const Polygon3* byId(const std::vector<Polygon3>& polys, int id) {
  for (const auto& p : polys) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

/// Every sole corner of every footstep on its tread polygon, at its height; on the way up the
/// heel may overhang the tread's near edge by the step's reported heel_overhang (riser_toe_margin
/// moves the sole back), at most `max_heel`; on the way down the toe the front edge by the
/// reported toe_overhang (riser_heel_margin moves the sole forward), at most half of
/// max_toe_overhang on a tread the sole fits.
void expectFeetOnTreads(const Plan& plan, const std::vector<Polygon3>& polys, double max_heel = PlanningParams().max_heel_overhang) {
  const FootGeometry foot;
  for (const auto& s : plan.steps) {
    const Polygon3* p = byId(polys, s.footstep.tread_id);
    ASSERT_NE(p, nullptr) << s.index;
    EXPECT_NEAR(s.footstep.position.z(), p->vertices[0].z(), 1e-9) << s.index;
    EXPECT_LE(s.heel_overhang, max_heel + 1e-9) << s.index;
    EXPECT_LE(s.toe_overhang, PlanningParams().max_toe_overhang + 1e-9) << s.index;
    const auto corners = footprint(foot, s.footstep.position.head<2>(), s.footstep.yaw).corners();
    for (size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector2d d = corners[i] - s.footstep.position.head<2>();
      const bool heel = d.dot(Eigen::Vector2d(std::cos(s.footstep.yaw), std::sin(s.footstep.yaw))) < 0;
      const double tol = heel ? s.heel_overhang + 1e-9 : s.toe_overhang + 1e-9;
      EXPECT_TRUE(insideRing(*p, corners[i], tol)) << "step " << s.index << " corner " << corners[i].transpose() << " off tread " << p->id;
    }
  }
}

/// Positions continuous: between consecutive samples no point moves more than v_max dt, with
/// v_max the largest per-step bound hypot(1.5 L / t_step, pi/2 max(dz / t_lift, dz / t_land)).
void expectContinuousAndBounded(const Plan& plan) {
  double vmax = 0.0;
  for (const auto& s : plan.steps) vmax = std::max(vmax, s.max_speed_bound);
  ASSERT_FALSE(plan.trajectory.empty());
  const double dt = plan.dt;
  double worst = 0.0;
  for (size_t i = 1; i < plan.trajectory.size(); ++i) {
    const auto& a = plan.trajectory[i - 1];
    const auto& b = plan.trajectory[i];
    EXPECT_NEAR(b.t - a.t, dt, 1e-9);
    worst = std::max({worst, (b.left - a.left).norm() / dt, (b.right - a.right).norm() / dt});
  }
  EXPECT_LE(worst, vmax * 1.0001 + 1e-9);
  EXPECT_LT(vmax, 4.0);  // the stated bound for the default parameters: < 4 m/s
  // Starts at the start feet, ends on the last footsteps.
  EXPECT_LT((plan.trajectory.front().left - plan.start_left).norm(), 1e-12);
  Eigen::Vector3d last[2] = {plan.start_left, plan.start_right};
  for (const auto& s : plan.steps) last[static_cast<int>(s.footstep.side)] = s.footstep.position;
  EXPECT_LT((plan.trajectory.back().left - last[0]).norm(), 1e-9);
  EXPECT_LT((plan.trajectory.back().right - last[1]).norm(), 1e-9);
}

}  // namespace

TEST(Planner, DsAndSsTimingOnFourSteps) {
  test::Stairs s;  // 4 x 0.13 x 0.28, no landing: the map ends after the top tread
  const auto polys = test::stairPolygons(s);
  PlanningParams pp;  // t_lift 0.3, t_land 0.3, transfer 0.2, DS stance 0.4
  pp.gait = "DS";
  const Plan ds = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17));
  ASSERT_TRUE(ds.ok) << ds.message();
  ASSERT_EQ(ds.steps.size(), 8u);  // both feet on each of the 4 treads
  for (size_t i = 0; i < ds.steps.size(); ++i) {
    const auto& st = ds.steps[i];
    EXPECT_EQ(st.footstep.tread_id, 2 + static_cast<int>(i) / 2);
    EXPECT_EQ(st.footstep.side, i % 2 == 0 ? Side::Right : Side::Left);  // straight: the rule picks right to lead
    const double t0 = (i / 2) * (2 * 0.8 + 0.4) + (i % 2) * 0.8;
    EXPECT_NEAR(st.footstep.t_liftoff, t0, 1e-9) << i;
    EXPECT_NEAR(st.footstep.t_touchdown, t0 + 0.6, 1e-9) << i;
  }
  EXPECT_NEAR(ds.duration, 4 * 2.0, 1e-9);
  EXPECT_EQ(ds.trajectory.size(), 801u);  // t_i = i dt, i = 0..800

  pp.gait = "SS";
  const Plan ss = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17));
  ASSERT_TRUE(ss.ok) << ss.message();
  ASSERT_EQ(ss.steps.size(), 5u);  // one foot per tread, then the feet squared on the top tread
  for (size_t i = 0; i < ss.steps.size(); ++i) {
    EXPECT_EQ(ss.steps[i].footstep.tread_id, std::min(5, 2 + static_cast<int>(i)));
    EXPECT_EQ(ss.steps[i].footstep.side, i % 2 == 0 ? Side::Right : Side::Left);
    EXPECT_NEAR(ss.steps[i].footstep.t_liftoff, 0.8 * i, 1e-9);
  }
  EXPECT_NEAR(ss.duration, 5 * 0.8, 1e-9);
  // Every event is on the grid t_i = i dt.
  for (const Plan* p : {&ds, &ss}) {
    for (const auto& st : p->steps) {
      EXPECT_NEAR(std::remainder(st.footstep.t_liftoff, 0.01), 0.0, 1e-9);
      EXPECT_NEAR(std::remainder(st.footstep.t_touchdown, 0.01), 0.0, 1e-9);
    }
    // Phases: 0/1 while that foot swings, 2 in double support.
    int swings = p->trajectory[0].phase != 2;  // the first swing lifts off at t_0 = 0
    for (size_t i = 1; i < p->trajectory.size(); ++i) swings += p->trajectory[i].phase != 2 && p->trajectory[i - 1].phase == 2;
    EXPECT_EQ(swings, static_cast<int>(p->steps.size()));
    expectContinuousAndBounded(*p);
    expectFeetOnTreads(*p, polys);
  }
}

TEST(Planner, UpAcrossTheLandingAndDownWithEveryFootOnATread) {
  // The up_and_down scenario's geometry (4 x 0.13 x 0.28 up, 1.0 m landing, 4 down), and the
  // same with a 0.03 m nosing.
  for (double nosing : {0.0, 0.03})
  for (const char* gait : {"DS", "SS"}) {
    test::Stairs s;
    s.steps = 4;
    s.nosing = nosing;
    s.landing_depth = 1.0;
    s.down_steps = 4;
    const auto polys = test::stairPolygons(s);  // floor 1, treads 2-4, landing 5, down 6-8, floor_end 9
    PlanningParams pp;
    pp.gait = gait;
    pp.path_length = 4.0;
    const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.8), {}, 200);
    ASSERT_TRUE(p.ok) << gait << ": " << p.message();
    expectFeetOnTreads(p, polys);
    expectContinuousAndBounded(p);
    // The route: every surface in order, none skipped, ending on floor_end.
    std::vector<int> seen;
    for (const auto& st : p.steps) {
      if (seen.empty() || seen.back() != st.footstep.tread_id) seen.push_back(st.footstep.tread_id);
    }
    EXPECT_EQ(seen, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9})) << gait;
    for (const auto& st : p.steps) {
      EXPECT_GE(st.swing.min_clearance, pp.swing_clearance - 1e-9) << gait << " step " << st.index;
      if (st.descending) {
        EXPECT_NEAR(st.request.t_land, 0.45, 1e-9);  // slower landing going down
        EXPECT_LT(st.footstep.position.z(), st.start.z() - 0.1);
      }
      // Down the 0.28 m treads the heel keeps riser_heel_margin (2.5 cm) to the riser behind:
      // the toe 0.025 + 0.26 - 0.28 = 5 mm over the front edge (a centred sole would keep 1 cm).
      if (st.footstep.tread_id >= 6 && st.footstep.tread_id <= 8) {
        EXPECT_NEAR(st.toe_overhang, 0.005, 0.003) << gait << " step " << st.index;
      }
    }
  }
}

TEST(Planner, TheFirstStepOffTheLastTreadKeepsTheHeelOffItsNose) {
  // After a descent, every sole on floor_end keeps its heel walkway_nose_margin (4 cm) ahead of
  // the last tread's edge along both sole edges: with the floor mapped from that edge (the walkway
  // entry alone would put the heel approach_margin = 2 cm from it) and with the floor mapped
  // under the last tread (the camera saw that floor before the tread hid it: the floor's own
  // edge lies 0.3 m behind the nose, so only the higher surface says where the floor is free).
  for (const bool under : {false, true})
  for (const char* gait : {"DS", "SS"}) {
    test::Stairs s;
    s.steps = 3;
    s.landing_depth = 0.8;
    s.down_steps = 3;
    std::vector<Polygon3> polys = test::stairPolygons(s);  // floor 1, treads 2-3, landing 4, down 5-6, floor_end 7
    Polygon3& end = polys.back();
    const Polygon3& last = polys[polys.size() - 2];
    const double nose = last.vertices[1].x();  // the last tread's front edge (x1)
    for (auto& v : end.vertices) {
      if (under && v.x() < nose + 0.01) v.x() = nose - 0.3;
    }
    PlanningParams pp;
    pp.gait = gait;
    pp.path_length = 4.0;
    const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17), {}, 200);
    ASSERT_TRUE(p.ok) << gait << ": " << p.message();
    int on_end = 0;
    for (const auto& st : p.steps) {
      if (st.footstep.tread_id != end.id) continue;
      ++on_end;
      const FootGeometry foot;
      const Eigen::Vector2d heading(std::cos(st.footstep.yaw), std::sin(st.footstep.yaw));
      const double heel_x = st.footstep.position.x() - foot.ankleToHeel() * heading.x();
      EXPECT_GE(heel_x - nose, pp.walkway_nose_margin - 0.006) << gait << " under " << under << " step " << st.index;
    }
    EXPECT_GE(on_end, 1) << gait << " under " << under;
  }
}

TEST(Planner, AStepUpTooLongWithTheSoleCentredPullsTheSoleBackAlongItsTread) {
  // Two 0.45 m treads (the top keeps its back edge), DS, steps at most 0.40 m: centred on the
  // top (ankle 0.655) the sole is 0.45 m ahead of the stance sole centred on tread 1 (ankle
  // 0.205). Pulled back 5 cm it is within reach, its heel still on the top with tread_margin.
  test::Stairs s;
  s.steps = 2;
  s.run = 0.45;
  s.rise = 0.15;
  const std::vector<Polygon3> polys = test::stairPolygons(s);  // floor 1, tread 2, top 3
  PlanningParams pp;
  pp.gait = "DS";
  pp.max_step_length = 0.40;
  const FootGeometry foot;
  const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17), {}, 200);
  ASSERT_TRUE(p.ok) << p.message();
  int on_top = 0;
  for (const auto& st : p.steps) {
    EXPECT_LE(st.step_length, pp.max_step_length + 1e-9) << st.index;
    if (st.footstep.tread_id != 3) continue;
    ++on_top;
    const double heel = st.footstep.position.x() - foot.ankleToHeel();
    EXPECT_GE(heel, s.run + pp.tread_margin - 1e-6) << st.index;
    EXPECT_NEAR(st.footstep.position.x(), 0.655 - 0.05, 0.0101) << st.index;  // pulled ~5 cm (1 cm steps)
  }
  EXPECT_EQ(on_top, 2);
  // Without the pull: no plan, and the reason says why.
  pp.max_tread_pull = 0.0;
  const Plan q = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17), {}, 200);
  EXPECT_FALSE(q.ok);
  EXPECT_NE(q.reason.find("step too long (0.45 m > 0.40 m)"), std::string::npos) << q.reason;
}

TEST(Planner, DescendingShortTreadsOverhangTheToe) {
  // Down treads of 0.24 m (< 0.26 m sole + margins): the heel goes against the riser (1 cm: the
  // riser_heel_margin would put the toe beyond half of max_toe_overhang), the toe overhangs the
  // tread's front edge by 0.27 - 0.24 = 0.03 m (<= max_toe_overhang 0.05).
  test::Stairs s;
  s.steps = 3;
  s.landing_depth = 0.8;
  s.down_steps = 3;
  s.down_run = 0.24;
  const auto polys = test::stairPolygons(s);  // floor 1, treads 2-3, landing 4, down 5-6, floor_end 7
  PlanningParams pp;
  pp.path_length = 2.6;
  const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17), {}, 200);
  ASSERT_TRUE(p.ok) << p.message();
  int overhanging = 0;
  for (const auto& st : p.steps) {
    if (st.footstep.tread_id == 5 || st.footstep.tread_id == 6) {
      EXPECT_NEAR(st.toe_overhang, 0.03, 0.006) << st.index;
      EXPECT_EQ(st.heel_overhang, 0.0);
      EXPECT_TRUE(st.descending || st.footstep.position.z() == st.start.z());
      ++overhanging;
    } else {
      EXPECT_EQ(st.toe_overhang, 0.0) << st.index;
    }
    EXPECT_GE(st.swing.min_clearance, pp.swing_clearance - 1e-9) << st.index;
  }
  EXPECT_EQ(overhanging, 4);  // DS: both feet on each of the two short treads
  expectContinuousAndBounded(p);
  // With a 2 cm limit the same treads are refused, with the reason.
  pp.max_toe_overhang = 0.02;
  const Plan q = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17), {}, 200);
  EXPECT_EQ(q.message().rfind("no plan: tread too short: toe overhang 0.03", 0), 0u) << q.message();
}

TEST(Planner, AscendingKeepsTheToeOffTheNextRiser) {
  // Treads of 0.36, 0.28 and 0.24 m under a 0.26 m sole (ankle 0.15 m behind the toe): a long
  // tread centres the sole (5 cm each side); a 0.28 m tread moves it back so the toe keeps
  // riser_toe_margin = 2.5 cm to the next riser, the heel 5 mm over the nose below; a 0.24 m
  // tread keeps the toe 2.5 cm too, the heel 4.5 cm over (<= max_heel_overhang = 5.5 cm); a
  // 0.225 m tread overhangs the heel by max_heel_overhang and leaves the toe 2 cm.
  struct Case {
    double run, toe_room, heel_overhang;
  };
  for (const Case c : {Case{0.36, 0.05, 0.0}, Case{0.28, 0.025, 0.005}, Case{0.24, 0.025, 0.045}, Case{0.225, 0.02, 0.055}}) {
    for (const char* gait : {"DS", "SS"}) {
      test::Stairs s;
      s.run = c.run;
      const auto polys = test::stairPolygons(s);
      PlanningParams pp;
      pp.gait = gait;
      const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17));
      ASSERT_TRUE(p.ok) << c.run << " " << gait << ": " << p.message();
      int up = 0;
      for (const auto& st : p.steps) {
        const int k = st.footstep.tread_id - 1;  // tread k spans x in [(k-1) run, k run]
        if (k < 1 || k >= s.steps || st.footstep.position.z() <= st.start.z() + 0.05) continue;
        ++up;
        EXPECT_NEAR(k * c.run - (st.footstep.position.x() + 0.15), c.toe_room, 1e-6) << c.run << " " << gait << " step " << st.index;
        EXPECT_NEAR(st.heel_overhang, c.heel_overhang, 1e-6) << c.run << " " << gait << " step " << st.index;
      }
      EXPECT_GE(up, 3) << c.run << " " << gait;
      expectFeetOnTreads(p, polys);
    }
  }
}

TEST(Planner, StepTooHigh) {
  test::Stairs s;
  s.rise = 0.25;
  const Plan p = FootstepPlanner(PlanningParams(), HumanoidDimensions()).plan(test::stairPolygons(s), startAt(-0.17));
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.message().rfind("no plan: step too high (0.25 m > 0.20 m)", 0), 0u) << p.message();
  EXPECT_TRUE(p.steps.empty());
  EXPECT_TRUE(p.trajectory.empty());
  // Configurable: 0.26 m allowed -> a plan.
  PlanningParams pp;
  pp.max_step_up = 0.26;
  pp.torso_height = 0.68;
  const Plan q = FootstepPlanner(pp, HumanoidDimensions()).plan(test::stairPolygons(s), startAt(-0.17), {}, 2);
  EXPECT_TRUE(q.ok) << q.message();
}

TEST(Planner, BadInputGivesAnExplicitNoPlan) {
  const auto polys = test::stairPolygons(test::Stairs());
  const FootstepPlanner planner{PlanningParams(), HumanoidDimensions()};
  EXPECT_EQ(planner.plan({}, startAt(-0.17)).message(), "no plan: empty map (no polygons)");
  TorsoPose nan = startAt(-0.17);
  nan.position.x() = std::nan("");
  EXPECT_EQ(planner.plan(polys, nan).message(), "no plan: start torso pose is not finite");
  nan = startAt(-0.17);
  nan.yaw = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(planner.plan(polys, nan).ok);
  EXPECT_EQ(planner.plan(polys, startAt(-0.17), {startAt(std::nan(""))}).message(), "no plan: torso path has a non-finite pose");
  // Off the map.
  EXPECT_EQ(planner.plan(polys, startAt(-0.2, 5.0)).message(), "no plan: no map surface under the start left foot");
  // Only unusable polygons.
  std::vector<Polygon3> bad = polys;
  for (auto& p : bad) p.vertices.resize(2);
  EXPECT_EQ(planner.plan(bad, startAt(-0.17)).message(), "no plan: no valid walkable polygon in the map");
  // Missing footholds: the generator found none.
  foothold::FootholdResult none;
  none.reason = "no surface higher than z_foot + delta_foot";
  EXPECT_EQ(planner.plan(polys, startAt(-0.17), {}, -1, &none).message(), "no plan: no foothold: no surface higher than z_foot + delta_foot");
  // Unreachable: the next tread is farther than the longest step.
  PlanningParams pp;
  pp.max_step_length = 0.2;
  const Plan far = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17));
  EXPECT_EQ(far.message().rfind("no plan: step too long (0.28 m > 0.20 m)", 0), 0u) << far.message();
  // A tread shorter than the sole on the way up, beyond the heel overhang allowed.
  test::Stairs shortrun;
  shortrun.run = 0.20;
  const Plan sh = planner.plan(test::stairPolygons(shortrun), startAt(-0.17));
  EXPECT_EQ(sh.message().rfind("no plan: tread too short: heel overhang 0.070 m > 0.055 m", 0), 0u) << sh.message();
  // Never through a collision: with the lift capped below what the edges need, no plan.
  pp = PlanningParams();
  pp.min_lift = 0.0;
  pp.max_lift = 0.02;
  const Plan low = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17));
  EXPECT_EQ(low.message().rfind("no plan: no swing clears the stair edges by 0.03 m with a lift <= 0.02 m", 0), 0u) << low.message();
}

TEST(Planner, FeetOnTheFootholdCandidates) {
  test::Stairs s;
  const auto polys = test::stairPolygons(s);
  const FootGeometry foot;
  const foothold::FootholdGenerator gen(foothold::FootholdParams(), foot);
  const TorsoPose start = startAt(-0.17);
  const auto fh = gen.generate(polys, Pose::fromXYZYaw(start.position.x(), 0, start.position.z(), 0), 0.0);
  ASSERT_TRUE(fh.found()) << fh.reason;
  // p** is above z_foot + g_z (0.26 > 0.2 m) here: only p* exists, and takes the first tread.
  const Plan p = FootstepPlanner(PlanningParams(), HumanoidDimensions()).plan(polys, start, {}, 2, &fh);
  ASSERT_TRUE(p.ok) << p.message();
  ASSERT_EQ(p.steps.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const auto& c = *fh.primary;
    const auto r = footprint(foot, p.steps[i].footstep.position.head<2>(), p.steps[i].footstep.yaw);
    // Along the heading: the candidate's centred position, moved back until the toe keeps
    // riser_toe_margin to the next riser (x = 0.28).
    const double toe_limited = 0.28 - PlanningParams().riser_toe_margin - 0.5 * foot.length;
    EXPECT_NEAR(r.centre.x(), std::min(c.position.x(), toe_limited), 0.006) << i;
    EXPECT_NEAR(p.steps[i].footstep.position.z(), c.position.z(), 1e-6);
    EXPECT_NEAR(p.steps[i].footstep.yaw, fh.theta_rel, 1e-12);  // oriented along theta_rel
  }
}

TEST(Planner, AFootholdCandidateFarAsideIsNotUsed) {
  // theta_rel beyond max_candidate_turn_deg (10): p* lies far off the walking line (a spiral
  // wedge's deep outer end); the path's own tread stations place the feet, square to the path,
  // exactly as without candidates; so with p* on no surface along the path (a turning stair).
  // Within the limit the feet turn to theta_rel.
  test::Stairs s;
  const auto polys = test::stairPolygons(s);
  const FootGeometry foot;
  const foothold::FootholdGenerator gen(foothold::FootholdParams(), foot);
  const TorsoPose start = startAt(-0.17);
  auto fh = gen.generate(polys, Pose::fromXYZYaw(start.position.x(), 0, start.position.z(), 0), 0.0);
  ASSERT_TRUE(fh.found()) << fh.reason;
  const FootstepPlanner planner{PlanningParams(), HumanoidDimensions()};
  const Plan plain = planner.plan(polys, start, {}, 2);
  ASSERT_TRUE(plain.ok) << plain.message();
  fh.theta_rel = 50.0 * M_PI / 180.0;
  fh.primary->position.y() += 0.35;
  // The plan with the candidate `f` is the plan without candidates, step for step.
  auto expectThePathsStations = [&](const foothold::FootholdResult& f, const char* what) {
    const Plan p = planner.plan(polys, start, {}, 2, &f);
    ASSERT_TRUE(p.ok) << what << ": " << p.message();
    ASSERT_EQ(p.steps.size(), plain.steps.size()) << what;
    for (size_t i = 0; i < p.steps.size(); ++i) {
      EXPECT_LT((p.steps[i].footstep.position - plain.steps[i].footstep.position).norm(), 1e-12) << what << " " << i;
      EXPECT_NEAR(p.steps[i].footstep.yaw, 0.0, 1e-12) << what << " " << i;
    }
  };
  expectThePathsStations(fh, "50 deg aside");
  // A candidate on no surface along the path (within the turn limit): unused as well.
  auto off_path = fh;
  off_path.theta_rel = 0.0;
  off_path.primary->position.y() = 5.0;
  expectThePathsStations(off_path, "on no surface along the path");
  fh.theta_rel = 10.0 * M_PI / 180.0;
  fh.primary->position.y() -= 0.35;
  const Plan turned = planner.plan(polys, start, {}, 2, &fh);
  ASSERT_TRUE(turned.ok) << turned.message();
  EXPECT_NEAR(turned.steps[0].footstep.yaw, fh.theta_rel, 1e-12);
  // 20 deg, p* where it was (a candidate close beside the base bears that much off a straight
  // flight): beyond the limit, the path's stations, square to the path.
  fh.theta_rel = 20.0 * M_PI / 180.0;
  expectThePathsStations(fh, "20 deg");
}

TEST(Planner, OverlappingFeetAdjustTheTorsoPath) {
  const auto polys = test::stairPolygons(test::Stairs());
  PlanningParams pp;
  pp.y_b = 0.045;  // b_f puts the soles 0.09 m apart: the 0.096 m wide rectangles overlap
  pp.min_step_width = 0.0;
  const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, startAt(-0.17));
  ASSERT_TRUE(p.ok) << p.message();
  const FootGeometry foot;
  bool shifted = false;
  Eigen::Vector3d feet[2] = {p.start_left, p.start_right};
  for (const auto& st : p.steps) {
    feet[static_cast<int>(st.footstep.side)] = st.footstep.position;
    shifted = shifted || st.lateral_shift > 0.0;
    EXPECT_FALSE(rectanglesOverlap(footprint(foot, feet[0].head<2>(), 0.0), footprint(foot, feet[1].head<2>(), 0.0))) << st.index;
  }
  EXPECT_TRUE(shifted);
}

TEST(Planner, TurningLeftLeadsWithTheLeftLeg) {
  // A flat floor and a torso path turning left by 20 deg per 0.25 m.
  std::vector<Polygon3> floor{test::rect(-3, 3, -3, 3, 0.0, 1)};
  std::vector<TorsoPose> path;
  TorsoPose t = startAt(0.0);
  for (int i = 0; i < 4; ++i) {
    t.yaw += 20.0 * M_PI / 180;
    t.position += 0.25 * Eigen::Vector3d(std::cos(t.yaw), std::sin(t.yaw), 0);
    path.push_back(t);
  }
  const Plan p = FootstepPlanner(PlanningParams(), HumanoidDimensions()).plan(floor, startAt(0.0), path, 2);
  ASSERT_TRUE(p.ok) << p.message();
  EXPECT_EQ(p.steps[0].footstep.side, Side::Left);
  EXPECT_GT(p.steps[0].footstep.yaw, 0.0);
}

TEST(Planner, SsContinuesFromStaggeredFeetWithTheTrailingFootFirst) {
  test::Stairs s;  // 4 x 0.13 x 0.28
  const auto polys = test::stairPolygons(s);
  PlanningParams pp;
  pp.gait = "SS";
  const FootstepPlanner planner(pp, HumanoidDimensions());
  // A truncated SS plan: right on tread 1 (id 2), left on tread 2 (id 3), feet a tread apart.
  const Plan first = planner.plan(polys, startAt(-0.17), {}, 2);
  ASSERT_TRUE(first.ok) << first.message();
  ASSERT_EQ(first.steps.size(), 2u);
  ASSERT_EQ(first.steps[0].footstep.side, Side::Right);
  ASSERT_EQ(first.steps[1].footstep.tread_id, 3);
  StartFeet feet;
  feet.right = first.steps[0].footstep.position;
  feet.right_yaw = first.steps[0].footstep.yaw;
  feet.left = first.steps[1].footstep.position;
  feet.left_yaw = first.steps[1].footstep.yaw;
  ASSERT_NEAR(feet.left.x() - feet.right.x(), s.run, 0.03);  // staggered by one tread

  const Plan next = planner.plan(polys, first.steps.back().torso, {}, -1, nullptr, &feet);
  ASSERT_TRUE(next.ok) << next.message();
  EXPECT_EQ(next.start_left, feet.left);
  EXPECT_EQ(next.start_right, feet.right);
  // The trailing (right) foot swings first, past the leading one, then alternating; feet squared
  // on the top tread: right on 3 (id 4), left on 4 (id 5), right on 4.
  ASSERT_EQ(next.steps.size(), 3u);
  const int ids[] = {4, 5, 5};
  const Side sides[] = {Side::Right, Side::Left, Side::Right};
  for (size_t i = 0; i < next.steps.size(); ++i) {
    EXPECT_EQ(next.steps[i].footstep.side, sides[i]) << i;
    EXPECT_EQ(next.steps[i].footstep.tread_id, ids[i]) << i;
  }
  // The first swing starts where the trailing foot stands.
  EXPECT_LT((next.steps[0].start - feet.right).norm(), 1e-9);
  EXPECT_NEAR(next.steps[0].step_length, s.run, 0.05);  // one tread past the stance (leading) foot
  expectContinuousAndBounded(next);
  expectFeetOnTreads(next, polys);
  // The same staggered feet, given in the DS gait: the trailing foot leads the first pair.
  pp.gait = "DS";
  const Plan ds = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, first.steps.back().torso, {}, 2, nullptr, &feet);
  ASSERT_TRUE(ds.ok) << ds.message();
  ASSERT_EQ(ds.steps.size(), 2u);
  EXPECT_EQ(ds.steps[0].footstep.side, Side::Right);
  EXPECT_EQ(ds.steps[0].footstep.tread_id, 4);
  // Non-finite start feet: an explicit no plan.
  StartFeet bad = feet;
  bad.left.x() = std::nan("");
  const Plan nan = planner.plan(polys, first.steps.back().torso, {}, -1, nullptr, &bad);
  EXPECT_FALSE(nan.ok);
  EXPECT_NE(nan.reason.find("start feet"), std::string::npos) << nan.reason;
}

TEST(Planner, TheFloorFarBelowTheTopEndsThePlanAndATrailingFootSquaresUp) {
  // stairs_4 with the floor behind the stairs mapped too (seen from above), 0.52 m below the top.
  test::Stairs s;
  auto polys = test::stairPolygons(s);
  polys.push_back(test::rect(4 * s.run, 4 * s.run + 2.0, -1.5, 1.5, 0.0, 9));
  PlanningParams pp;
  pp.gait = "SS";
  const FootstepPlanner planner(pp, HumanoidDimensions());
  const Plan full = planner.plan(polys, startAt(-0.17));
  ASSERT_TRUE(full.ok) << full.message();
  ASSERT_GE(full.steps.size(), 2u);
  // The plan ends squared on the top tread (id 5): nothing steps down to the far floor.
  EXPECT_EQ(full.steps.back().footstep.tread_id, 5);
  EXPECT_EQ(full.steps[full.steps.size() - 2].footstep.tread_id, 5);
  for (const auto& st : full.steps) EXPECT_NE(st.footstep.tread_id, 9) << st.index;
  // Staggered: the left sole on the top tread, the right one a tread lower; the one step of the
  // plan brings the right foot beside the left.
  const PlannedStep& top = full.steps[full.steps.size() - 2];
  StartFeet feet;
  const Side top_side = top.footstep.side;
  Eigen::Vector3d lead = top.footstep.position, trail = lead - Eigen::Vector3d(s.run, 0, s.rise);
  trail.y() = -lead.y();
  (top_side == Side::Left ? feet.left : feet.right) = lead;
  (top_side == Side::Left ? feet.right : feet.left) = trail;
  TorsoPose t = startAt(0.5 * (lead.x() + trail.x()));
  t.position.z() = trail.z() + pp.torso_height;
  const Plan sq = planner.plan(polys, t, {}, -1, nullptr, &feet);
  ASSERT_TRUE(sq.ok) << sq.message();
  ASSERT_EQ(sq.steps.size(), 1u);
  EXPECT_EQ(sq.steps[0].footstep.side, other(top_side));
  EXPECT_EQ(sq.steps[0].footstep.tread_id, 5);
  EXPECT_NEAR(sq.steps[0].footstep.position.x(), lead.x(), 0.02);
  EXPECT_NEAR(std::abs(sq.steps[0].footstep.position.y() - lead.y()), 2 * pp.y_b, 0.02);
}

namespace {
// A plan down from the up_and_down landing (top z 0.52): the torso at x 1.659, 200 steps at most.
Plan planFromTheLanding(const std::vector<Polygon3>& polys, const PlanningParams& pp) {
  TorsoPose start = startAt(1.659);
  start.position.z() = 0.52 + pp.torso_height;
  return FootstepPlanner(pp, HumanoidDimensions()).plan(polys, start, {}, 200);
}

// That plan in DS and SS: each must succeed and be continuous and bounded; `check` then looks at
// it (with the gait's parameters).
template <class Check>
void planFromTheLandingInBothGaits(const std::vector<Polygon3>& polys, Check check) {
  for (const char* gait : {"DS", "SS"}) {
    PlanningParams pp;
    pp.gait = gait;
    const Plan p = planFromTheLanding(polys, pp);
    ASSERT_TRUE(p.ok) << gait << ": " << p.message();
    expectContinuousAndBounded(p);
    check(gait, pp, p);
  }
}
}  // namespace

TEST(Planner, DescentSpansTheCrackAfterTheLandingWhereTheFloorShowsThrough) {
  // The up_and_down map as the robot saw it from the landing's far end (a run's map.json): the
  // floor (id 1) mapped as one polygon under the whole flight, a 5.8 cm unmapped strip between
  // the landing's far edge (x 1.83) and the first tread down (mapped 1.888-2.122, true
  // 1.84-2.12: its back is hidden under the landing's edge), then cracks of 4.8 and 7.6 cm
  // before the next treads. Through each crack the map shows the floor, 0.26-0.52 m below both
  // sides: a gap the stride spans, not a drop deeper than max_step_down ending the path. (The
  // last tread is given 0.255 m: from the landing it was seen 0.205 m deep, and is remapped
  // before the robot gets there.)
  using test::rect;
  const std::vector<Polygon3> polys = {rect(-0.44, 3.85, -2.0, 2.0, 0.0, 1),   rect(0.01, 0.28, -0.49, 0.5, 0.13, 2),
                                       rect(0.28, 0.56, -0.49, 0.5, 0.26, 3),   rect(0.56, 0.84, -0.49, 0.5, 0.39, 4),
                                       rect(0.85, 1.83, -0.49, 0.5, 0.52, 5),   rect(1.888, 2.122, -0.49, 0.5, 0.39, 6),
                                       rect(2.17, 2.401, -0.49, 0.5, 0.26, 7),  rect(2.477, 2.732, -0.49, 0.5, 0.13, 8)};
  const FootGeometry foot;
  planFromTheLandingInBothGaits(polys, [&](const char* gait, const PlanningParams& pp, const Plan& p) {
    std::vector<int> seen;
    for (const auto& st : p.steps) {
      if (seen.empty() || seen.back() != st.footstep.tread_id) seen.push_back(st.footstep.tread_id);
      // Every sole on its tread, at its height: the heel corners inside it, the toe over the
      // front edge by at most max_toe_overhang (the down treads are shorter than the sole).
      const Polygon3* t = byId(polys, st.footstep.tread_id);
      ASSERT_NE(t, nullptr);
      EXPECT_NEAR(st.footstep.position.z(), t->vertices[0].z(), 1e-9);
      const auto c = footprint(foot, st.footstep.position.head<2>(), st.footstep.yaw).corners();
      for (const auto& v : c) {
        if (v.x() < st.footstep.position.x()) {
          EXPECT_TRUE(insideRing(*t, v, 1e-9)) << gait << " step " << st.index;
        }
      }
      EXPECT_LE(st.toe_overhang, pp.max_toe_overhang + 1e-9) << gait << " step " << st.index;
      EXPECT_EQ(st.heel_overhang, 0.0) << gait << " step " << st.index;
    }
    EXPECT_EQ(seen, (std::vector<int>{6, 7, 8, 1})) << gait;
    for (const auto& st : p.steps) {
      EXPECT_GE(st.swing.min_clearance, pp.swing_clearance - 1e-9) << gait << " step " << st.index;
      const double heel_x = st.footstep.position.x() - foot.ankleToHeel();
      if (st.footstep.tread_id == 6) {
        // The short tread (0.234 m < sole + margins): the heel tread_margin inside its mapped
        // back edge (never over the crack), the toe over the front by 0.27 - 0.234 = 0.036 m.
        EXPECT_NEAR(heel_x, 1.888 + pp.tread_margin, 1e-6) << gait << " step " << st.index;
        EXPECT_NEAR(st.toe_overhang, 0.036, 1e-6) << gait << " step " << st.index;
        EXPECT_LE(st.toe_overhang, pp.max_toe_overhang);
        EXPECT_TRUE(st.descending || st.footstep.position.z() == st.start.z());
      }
      if (st.footstep.tread_id == 1) {
        EXPECT_GE(heel_x, 2.732 - 1e-9) << gait << " step " << st.index;  // on the floor beyond the flight
      }
    }
  });
  // A gap wider than a stride spans (the landing's far edge 0.20 m from the next tread) still
  // ends the walkable path: the plan stops on the landing.
  std::vector<Polygon3> wide = polys;
  wide[5] = rect(2.03, 2.122 + 0.15, -0.49, 0.5, 0.39, 6);
  PlanningParams pp;
  TorsoPose start = startAt(1.3);
  start.position.z() = 0.52 + pp.torso_height;
  const Plan q = FootstepPlanner(pp, HumanoidDimensions()).plan(wide, start, {}, 200);
  ASSERT_TRUE(q.ok) << q.message();
  for (const auto& st : q.steps) EXPECT_EQ(st.footstep.tread_id, 5) << st.index;
  // SS continuing from a stance across the crack (the up_and_down run's step 11): right sole on
  // the landing at x 1.655, left on the first tread down at 2.007; the torso between them
  // (x 1.831) is over the unmapped strip, here 9 cm (that run's map: the tread's back edge
  // ragged, 1.88-1.93). The path starts on the leading foot's tread.
  {
    std::vector<Polygon3> wide = polys;
    wide[5] = rect(1.92, 2.122, -0.49, 0.5, 0.39, 6);
    PlanningParams pp;
    pp.gait = "SS";
    StartFeet feet;
    feet.right = {1.655, -0.09, 0.52};
    feet.left = {2.007, 0.11, 0.39};
    TorsoPose start = startAt(0.5 * (1.655 + 2.007), 0.01);
    start.position.z() = 0.39 + pp.torso_height;
    const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(wide, start, {}, 200, nullptr, &feet);
    ASSERT_TRUE(p.ok) << p.message();
    ASSERT_FALSE(p.steps.empty());
    EXPECT_EQ(p.steps.front().footstep.side, Side::Right);  // the trailing foot first
    EXPECT_EQ(p.steps.back().footstep.tread_id, 1);          // down to the floor
    expectContinuousAndBounded(p);
  }
}

TEST(Planner, ADescentTreadsRaggedBackEdgeDoesNotHideTheCrackBehindIt) {
  // The first tread down (id 6) is mapped 0.195 m deep behind a 7.5 cm crack to the landing's far
  // edge (x 1.83): its back is hidden under that edge. Its mapped back edge is ragged: a 2 cm slit
  // (x 1.885-1.905, from its left side to y -0.3) with a 5 mm sliver of the tread behind it,
  // so along the sole lines the tread is [1.88, 1.885] + [1.905, 2.10]. Heel tread_margin inside
  // 1.905 puts the toe 0.075 m over the nose (> max_toe_overhang 0.05); the crack rule moves the
  // sole back by the excess, the heel over the crack. The scan for the crack must pass the sliver: stopping at the tread
  // itself found no crack and refused the tread (suite n200 seed 1 case 44, "tread too short:
  // toe overhang 0.053 m > 0.050 m": the back edge mapped with such a notch 1.8 cm deep).
  using test::rect;
  Polygon3 ragged;
  const double z6 = 0.39;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {1.88, -0.49}, {2.10, -0.49}, {2.10, 0.5}, {1.905, 0.5}, {1.905, -0.3}, {1.885, -0.3}, {1.885, 0.5}, {1.88, 0.5}}) {
    ragged.vertices.emplace_back(x, y, z6);
  }
  ragged.normal = Eigen::Vector3d::UnitZ();
  ragged.offset = z6;
  ragged.area = 0.22 * 0.99 - 0.02 * 0.8;
  ragged.id = 6;
  const std::vector<Polygon3> polys = {rect(-0.44, 3.85, -2.0, 2.0, 0.0, 1), rect(0.85, 1.83, -0.49, 0.5, 0.52, 5), ragged,
                                       rect(2.17, 2.45, -0.49, 0.5, 0.26, 7), rect(2.50, 2.78, -0.49, 0.5, 0.13, 8)};
  const FootGeometry foot;
  planFromTheLandingInBothGaits(polys, [&](const char* gait, const PlanningParams& pp, const Plan& p) {
    int on6 = 0;
    for (const auto& st : p.steps) {
      if (st.footstep.tread_id != 6) continue;
      ++on6;
      const double heel_x = st.footstep.position.x() - foot.ankleToHeel();
      EXPECT_LE(st.toe_overhang, pp.max_toe_overhang + 1e-9) << gait << " step " << st.index;
      EXPECT_NEAR(st.toe_overhang, pp.max_toe_overhang, 1e-6) << gait << " step " << st.index;
      EXPECT_NEAR(heel_x, 1.905 + pp.tread_margin - 0.025, 1e-6) << gait << " step " << st.index << ": moved back by the excess";
      EXPECT_GE(heel_x, 1.83 + pp.tread_margin - 1e-9) << gait << " step " << st.index << ": tread_margin from the landing's edge";
    }
    EXPECT_GT(on6, 0) << gait;
  });
}

TEST(Planner, ReplanningFromTheLandingsLastStationStepsOnNotInPlace) {
  // Suite case 20 (seed 100023, DS): the robot stood at the landing's last station (toe
  // approach_margin short of its far edge, x 2.38) and every replan began with a station where
  // the soles already were, so it stepped in place for 80 steps. From there the first step now
  // goes down, and no step lands where its foot already stands.
  const std::vector<Polygon3> polys = landingAndDescent();
  for (const char* gait : {"DS", "SS"}) {
    PlanningParams pp;
    pp.gait = gait;
    const FootGeometry foot;
    const double x = 2.38 - pp.approach_margin - foot.ankle_to_toe;  // the landing's last station
    TorsoPose start = startAt(x);
    start.position.z() = 0.612 + pp.torso_height;
    StartFeet feet;
    feet.left = {x, pp.y_b, 0.612};
    feet.right = {x, -pp.y_b, 0.612};
    const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, start, {}, 8, nullptr, &feet);
    ASSERT_TRUE(p.ok) << gait << ": " << p.message();
    ASSERT_FALSE(p.steps.empty());
    EXPECT_EQ(p.steps.front().footstep.tread_id, 9) << gait;
    EXPECT_TRUE(p.steps.front().descending) << gait;
    for (const auto& st : p.steps) {
      EXPECT_GT((st.footstep.position - st.start).head<2>().norm(), 0.015) << gait << " step " << st.index;
    }
  }
}

TEST(Planner, TheTorsoPathRunsBetweenTheFeet) {
  // centredBetweenFeet: the torso moved along its left normal onto the soles' midpoint; its
  // position along the heading, height and yaw kept.
  const double yaw = 0.5;
  TorsoPose t = startAt(1.0, 0.2, yaw);
  StartFeet feet;
  feet.left = {1.3, 0.6, 0.1};
  feet.right = {1.5, 0.1, 0.1};
  const TorsoPose c = centredBetweenFeet(t, feet);
  const Eigen::Vector2d h(std::cos(yaw), std::sin(yaw)), n(-std::sin(yaw), std::cos(yaw));
  const Eigen::Vector2d mid(1.4, 0.35);
  EXPECT_NEAR(n.dot(c.position.head<2>() - mid), 0.0, 1e-12);
  EXPECT_NEAR(h.dot(c.position.head<2>() - t.position.head<2>()), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.position.z(), t.position.z());
  EXPECT_DOUBLE_EQ(c.yaw, yaw);
}

TEST(Planner, ATorsoBesideItsFeetAtTheLandingsLastStationStillStepsDown) {
  // Suite seed 1 cases 99 (SS) and 171 (DS), physics: at the landing's last station the
  // estimated torso stood 2-3 cm to one side of the soles' midpoint. Stations placed off the
  // torso put each sole more than 1.5 cm beside where it stood, so every replan re-stepped the
  // landing's last station, sideways, for 80 steps. The path runs between the feet: the first
  // step goes down.
  const std::vector<Polygon3> polys = landingAndDescent();
  for (const char* gait : {"DS", "SS"}) {
    for (const double dy : {-0.03, 0.03}) {
      PlanningParams pp;
      pp.gait = gait;
      const FootGeometry foot;
      const double x = 2.38 - pp.approach_margin - foot.ankle_to_toe;  // the landing's last station
      TorsoPose start = startAt(x, dy);
      start.position.z() = 0.612 + pp.torso_height;
      StartFeet feet;
      feet.left = {x, pp.y_b, 0.612};
      feet.right = {x, -pp.y_b, 0.612};
      const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, start, {}, gait[0] == 'D' ? 2 : 8, nullptr, &feet);
      ASSERT_TRUE(p.ok) << gait << " dy " << dy << ": " << p.message();
      ASSERT_FALSE(p.steps.empty());
      EXPECT_EQ(p.steps.front().footstep.tread_id, 9) << gait << " dy " << dy;
      EXPECT_TRUE(p.steps.front().descending) << gait << " dy " << dy;
      // The soles keep their spacing about the feet's centre line, not the torso's.
      for (const auto& st : p.steps) {
        const double y_nominal = st.footstep.side == Side::Left ? pp.y_b : -pp.y_b;
        EXPECT_NEAR(st.footstep.position.y(), y_nominal, 0.011) << gait << " dy " << dy << " step " << st.index;
      }
      // The plan's trajectory still starts from the torso where it is.
      EXPECT_NEAR(p.trajectory.front().torso.position.y(), dy, 1e-12) << gait;
    }
  }
}

TEST(Planner, TheFirstStepSwingsTheSoleThatIsNotAtItsStation) {
  // Suite seed 2 case 31 (SS): at the landing's last station one sole stood on its station, the
  // other 1.5-3.6 cm beside its own. The plan's first step swung the one already there, in place;
  // SS executes only the first step before replanning, so the robot stepped in place 66 times.
  // Now the first step is the other sole's, whichever side is off.
  const std::vector<Polygon3> polys = landingAndDescent();
  for (const Side off : {Side::Left, Side::Right}) {
    PlanningParams pp;
    pp.gait = "SS";
    const FootGeometry foot;
    const double x = 2.38 - pp.approach_margin - foot.ankle_to_toe;  // the landing's last station
    TorsoPose start = startAt(x);
    start.position.z() = 0.612 + pp.torso_height;
    StartFeet feet;
    // The sole 2.5 cm behind its station (along the heading: a sideways offset of one sole
    // moves the path's centre line, which runs between the soles, by half of it).
    feet.left = {x - (off == Side::Left ? 0.025 : 0.0), pp.y_b, 0.612};
    feet.right = {x - (off == Side::Right ? 0.025 : 0.0), -pp.y_b, 0.612};
    const Plan p = FootstepPlanner(pp, HumanoidDimensions()).plan(polys, start, {}, 8, nullptr, &feet);
    ASSERT_TRUE(p.ok) << toString(off) << " off: " << p.message();
    ASSERT_FALSE(p.steps.empty());
    EXPECT_EQ(p.steps.front().footstep.side, off) << toString(off) << " off";
    for (const auto& st : p.steps) {
      EXPECT_GT((st.footstep.position - st.start).head<2>().norm(), 0.01) << toString(off) << " off, step " << st.index;
    }
  }
}

TEST(Planner, AShortStripOfFloorAheadIsStillAWalkway) {
  // The camera never sees the floor under and behind the robot: from 0.375 m before the first
  // riser the map's floor is a 0.45 m deep strip. The feet walk up to the riser on it, then step
  // up — a strip that short was taken for a tread the feet already stood on ("no further station
  // on it"): the first step went straight for tread 1, 0.48 m away ("step too long").
  test::Stairs s;
  auto polys = test::stairPolygons(s);
  polys[0] = test::rect(-0.45, 0.0, -0.9, 0.9, 0.0, 1);
  PlanningParams pp;
  pp.gait = "DS";
  const FootstepPlanner planner(pp, HumanoidDimensions());
  const Plan p = planner.plan(polys, startAt(-0.375), {});
  ASSERT_TRUE(p.ok) << p.message();
  ASSERT_GE(p.steps.size(), 4u);
  // The first pair closes up to the riser on the floor, the next one is on tread 1 (id 2).
  EXPECT_EQ(p.steps[0].footstep.tread_id, 1);
  EXPECT_GT(p.steps[0].footstep.position.x(), -0.375 + 0.05);
  EXPECT_EQ(p.steps[2].footstep.tread_id, 2);
  // ... with the toes walkway_riser_margin short of tread 1's mapped edge (x = 0): a nose
  // overhangs the floor there.
  for (const auto& st : p.steps) {
    if (st.footstep.tread_id != 1) continue;
    EXPECT_NEAR(st.footstep.position.x() + FootGeometry().ankle_to_toe, -pp.walkway_riser_margin, 1e-6) << "step " << st.index;
  }
}
