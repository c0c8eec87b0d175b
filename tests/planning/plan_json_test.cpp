// The plan's controller formats (KUAVO foot-pose targets, per-step list) and polygon-list JSON.
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "io/plan_json.hpp"
#include "polygmap/core/error.hpp"
#include "stair_polygons.hpp"

using namespace polygmap;
using namespace polygmap::planning;

namespace {
Plan stairPlan(const char* gait) {
  PlanningParams pp;
  pp.gait = gait;
  TorsoPose t;
  t.position = {-0.17, 0.0, 0.72};
  return FootstepPlanner(pp, HumanoidDimensions()).plan(test::stairPolygons(test::Stairs()), t);
}
}  // namespace

TEST(PlanJson, KuavoFootPoseTargets) {
  const Plan p = stairPlan("DS");
  ASSERT_TRUE(p.ok) << p.message();
  const auto j = planToKuavoJson(p);
  const auto& time = j.at("timeTrajectory");
  const auto& idx = j.at("footIndexTrajectory");
  const auto& poses = j.at("footPoseTrajectory");
  ASSERT_EQ(time.size(), 2 * p.steps.size());  // a swing target and a double-support entry per step
  ASSERT_EQ(idx.size(), time.size());
  ASSERT_EQ(poses.size(), time.size());
  ASSERT_EQ(j.at("additionalFootPoseTrajectory").size(), time.size());
  for (size_t i = 0; i < p.steps.size(); ++i) {
    const auto& s = p.steps[i];
    EXPECT_DOUBLE_EQ(time[2 * i].get<double>(), s.footstep.t_touchdown);
    EXPECT_EQ(idx[2 * i].get<int>(), s.footstep.side == Side::Left ? 0 : 1);
    EXPECT_EQ(idx[2 * i + 1].get<int>(), 2);
    EXPECT_DOUBLE_EQ(time[2 * i + 1].get<double>(), s.footstep.t_touchdown + s.t_transfer);
    const auto fp = poses[2 * i].at("footPose").get<std::vector<double>>();
    ASSERT_EQ(fp.size(), 4u);
    EXPECT_DOUBLE_EQ(fp[0], s.footstep.position.x());
    EXPECT_DOUBLE_EQ(fp[2], s.footstep.position.z());
    EXPECT_EQ(poses[2 * i].at("torsoPose").size(), 4u);
    // Swing waypoints at every dt from lift-off to touchdown, ending on the target.
    const auto& wp = j["additionalFootPoseTrajectory"][2 * i]["data"];
    EXPECT_EQ(wp.size(), static_cast<size_t>(std::lround((s.footstep.t_touchdown - s.footstep.t_liftoff) / p.dt)) + 1);
    const auto last = wp.back().at("footPose").get<std::vector<double>>();
    EXPECT_NEAR(last[2], s.footstep.position.z(), 1e-12);
  }
  // Times increase.
  for (size_t i = 1; i < time.size(); ++i) EXPECT_GT(time[i].get<double>(), time[i - 1].get<double>());
}

TEST(PlanJson, PerStepListAndFile) {
  const Plan p = stairPlan("SS");
  ASSERT_TRUE(p.ok);
  const auto j = planToStepListJson(p);
  EXPECT_TRUE(j.at("ok").get<bool>());
  EXPECT_EQ(j.at("gait"), "SS");
  ASSERT_EQ(j.at("steps").size(), p.steps.size());
  const auto& s0 = j["steps"][0];
  EXPECT_EQ(s0.at("side"), "right");
  EXPECT_EQ(s0.at("tread_id"), 2);
  EXPECT_NEAR(s0.at("swing_duration").get<double>(), 0.6, 1e-12);
  EXPECT_NEAR(s0.at("transfer_duration").get<double>(), 0.2, 1e-12);
  EXPECT_GE(s0.at("clearance").get<double>(), 0.03);
  EXPECT_GT(s0.at("swing_height").get<double>(), 0.0);
  const std::string path = ::testing::TempDir() + "/plan_json_test.json";
  writePlanJson(p, path);
  std::ifstream in(path);
  const auto back = nlohmann::json::parse(in);
  EXPECT_TRUE(back.contains("kuavo"));
  EXPECT_EQ(back["steps"]["steps"].size(), p.steps.size());
  std::remove(path.c_str());
  // A failed plan: ok false and the reason.
  TorsoPose bad;
  bad.position.x() = std::nan("");
  const Plan none = FootstepPlanner(PlanningParams(), HumanoidDimensions()).plan(test::stairPolygons(test::Stairs()), bad);
  const auto jn = planToStepListJson(none);
  EXPECT_FALSE(jn["ok"].get<bool>());
  EXPECT_EQ(jn["reason"], "no plan: start torso pose is not finite");
  EXPECT_TRUE(jn["steps"].empty());
}

TEST(PlanJson, PolygonListsRoundTripAndBadInput) {
  const auto polys = test::stairPolygons(test::Stairs());
  const std::string path = ::testing::TempDir() + "/polys_test.json";
  writePolygonsJson(polys, path);
  const auto back = readPolygonsJson(path);
  ASSERT_EQ(back.size(), polys.size());
  for (size_t i = 0; i < polys.size(); ++i) {
    EXPECT_EQ(back[i].id, polys[i].id);
    EXPECT_NEAR(back[i].offset, polys[i].offset, 1e-12);
    EXPECT_NEAR(back[i].area, polys[i].area, 1e-9);
    EXPECT_TRUE(back[i].validate().empty());
  }
  std::remove(path.c_str());
  // treads.json style, plane fitted from the vertices.
  const auto j = nlohmann::json::parse(R"({"surfaces": [{"id": 3, "polygon": [[0,0,0.2],[1,0,0.2],[1,1,0.2],[0,1,0.2]]}]})");
  const auto t = polygonsFromJson(j, "treads.json");
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t[0].offset, 0.2, 1e-12);
  EXPECT_NEAR(t[0].normal.z(), 1.0, 1e-12);
  EXPECT_THROW(polygonsFromJson(nlohmann::json::parse(R"({"polygons": [{"vertices": [[0,0,0],[1,0,0]]}]})"), "m"), InputError);
  EXPECT_THROW(polygonsFromJson(nlohmann::json::parse(R"({"x": 1})"), "m"), InputError);
  EXPECT_THROW(polygonsFromJson(nlohmann::json::parse(R"({"polygons": [{"vertices": [[0,0,"a"],[1,0,0],[1,1,0]]}]})"), "m"), InputError);
  EXPECT_THROW(readPolygonsJson("/nonexistent/map.json"), InputError);
}

TEST(PlanJson, AtMostKMaxStackedPolygonsOverOnePlace) {
  // `stack` triangles over the same 0.4 m place, `floors` 30 m squares under all of them (boxes
  // over more than kStackBigCells cells, counted over every place) and 200 triangles spread 2 m
  // apart (one per place, never the busiest).
  auto map = [](int stack, int floors) {
    nlohmann::json list = nlohmann::json::array();
    int id = 0;
    for (int i = 0; i < stack; ++i) {
      const double z = 0.1 * (i + 1);
      list.push_back({{"id", id++}, {"vertices", {{0.05, 0.05, z}, {0.45, 0.05, z}, {0.45, 0.45, z}}}});
    }
    for (int i = 0; i < floors; ++i) list.push_back({{"id", id++}, {"vertices", {{-15, -15, -i}, {15, -15, -i}, {15, 15, -i}, {-15, 15, -i}}}});
    for (int i = 0; i < 200; ++i) {
      const double x = 2.0 * (i % 20) - 20.0, y = 2.0 * (i / 20) + 3.0;
      list.push_back({{"id", id++}, {"vertices", {{x, y, 0.0}, {x + 0.4, y, 0.0}, {x + 0.4, y + 0.4, 0.0}}}});
    }
    return nlohmann::json{{"polygons", list}};
  };
  EXPECT_EQ(polygonsFromJson(map(static_cast<int>(kMaxStackedPolygons), 0), "m.json").size(), kMaxStackedPolygons + 200);
  EXPECT_EQ(polygonsFromJson(map(static_cast<int>(kMaxStackedPolygons) - 2, 2), "m.json").size(), kMaxStackedPolygons + 200);
  for (const auto& [stack, floors] : {std::pair{static_cast<int>(kMaxStackedPolygons) + 1, 0}, std::pair{static_cast<int>(kMaxStackedPolygons) - 1, 2}}) {
    try {
      polygonsFromJson(map(stack, floors), "m.json");
      ADD_FAILURE() << stack << " + " << floors << " over one place accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), "m.json: 129 polygons over one place (bounding boxes sharing the 0.5 m cell at x 0.0, y 0.0), more "
                                       "than the 128 a map may stack");
    }
  }
}
