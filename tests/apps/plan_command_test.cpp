// End-to-end tests of `polygmap plan` through the built binary: a map.json of the nosing stairs
// in, a plan in both controller formats out, the per-step table, and "no plan" / bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "../command_runner.hpp"
#include <nlohmann/json.hpp>

#include "../planning/stair_polygons.hpp"
#include "io/plan_json.hpp"

using namespace polygmap;
namespace fs = std::filesystem;

namespace {

struct Tmp : test_util::ScratchDir {
  Tmp() : ScratchDir("plancmd") {}
};

using polygmap::test_util::slurp;

using CmdResult = polygmap::test_util::CommandResult;
CmdResult runCmd(const std::string& args, const Tmp& tmp) { return polygmap::test_util::runPolygmap(args, tmp.dir); }

}  // namespace

TEST(PlanCommand, PlansTheNosingStairsInBothFormats) {
  Tmp tmp;
  test::Stairs s;
  s.steps = 5;
  s.rise = 0.15;
  s.nosing = 0.03;
  writePolygonsJson(test::stairPolygons(s), tmp / "map.json");
  for (const char* gait : {"SS", "DS"}) {
    const CmdResult r = runCmd("plan --map '" + (tmp / "map.json") + "' --from '-0.8 0 0.72 0' --gait " + gait + " --steps 8 --out '" +
                          (tmp / "plan.json") + "'",
                      tmp);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("clearance"), std::string::npos) << r.out;  // the table header
    EXPECT_NE(r.out.find("8 steps"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(slurp(tmp / "plan.json"));
    ASSERT_TRUE(j["steps"]["ok"].get<bool>());
    EXPECT_EQ(j["steps"]["gait"], gait);
    ASSERT_EQ(j["steps"]["steps"].size(), 8u);
    EXPECT_EQ(j["kuavo"]["timeTrajectory"].size(), j["kuavo"]["footIndexTrajectory"].size());
    EXPECT_GE(j["kuavo"]["timeTrajectory"].size(), 8u);
    for (const auto& st : j["steps"]["steps"]) {
      if (!st["clearance"].is_null()) {
        EXPECT_GE(st["clearance"].get<double>(), 0.03);
      }
    }
  }
}

TEST(PlanCommand, NoPlanAndBadInput) {
  Tmp tmp;
  test::Stairs s;
  s.rise = 0.25;
  writePolygonsJson(test::stairPolygons(s), tmp / "high.json");
  const CmdResult high = runCmd("plan --map '" + (tmp / "high.json") + "' --from '-0.17 0 0.72 0' --out '" + (tmp / "p.json") + "'", tmp);
  EXPECT_EQ(high.code, 2);
  EXPECT_NE(high.err.find("no plan: step too high (0.25 m > 0.20 m)"), std::string::npos) << high.err;
  const auto j = nlohmann::json::parse(slurp(tmp / "p.json"));  // the reason is in the file too
  EXPECT_FALSE(j["steps"]["ok"].get<bool>());

  const CmdResult from = runCmd("plan --map '" + (tmp / "high.json") + "' --from '1 2 nan' --out '" + (tmp / "p.json") + "'", tmp);
  EXPECT_EQ(from.code, 2);
  EXPECT_NE(from.err.find("--from"), std::string::npos) << from.err;
  const CmdResult nomap = runCmd("plan --map '" + (tmp / "none.json") + "' --from '0 0 0.72 0' --out '" + (tmp / "p.json") + "'", tmp);
  EXPECT_EQ(nomap.code, 2);
  EXPECT_NE(nomap.err.find("cannot open map file"), std::string::npos) << nomap.err;
  std::ofstream(tmp / "empty.json") << R"({"polygons": []})";
  const CmdResult empty = runCmd("plan --map '" + (tmp / "empty.json") + "' --from '0 0 0.72 0' --out '" + (tmp / "p.json") + "'", tmp);
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("no plan: empty map"), std::string::npos) << empty.err;
  const CmdResult gait = runCmd("plan --map '" + (tmp / "empty.json") + "' --from '0 0 0.72 0' --gait XX --out '" + (tmp / "p.json") + "'", tmp);
  EXPECT_EQ(gait.code, 2);
}

TEST(PlanCommand, FollowsATurningStaircaseFromTheGivenFeet) {
  // A 22 deg spiral (as the pipeline plans: the torso path along the map's treads). The plan
  // climbs all 6 treads, each footstep on a tread (a straight path leaves the spiral after 2-3),
  // and starts from the staggered soles given with --feet (the right one 6 cm behind).
  Tmp tmp;
  writePolygonsJson(test::spiralPolygons(6, 22.0, 0.15, 0.25, 0.9), tmp / "spiral.json");
  const CmdResult r = runCmd("plan --map '" + (tmp / "spiral.json") + "' --from '-0.3 0 0.72 0' --feet '-0.3 0.1 0 0 -0.36 -0.1 0 0' --gait DS --out '" +
                                 (tmp / "plan.json") + "'",
                             tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(tmp / "plan.json"));
  ASSERT_TRUE(j["steps"]["ok"].get<bool>());
  int top = 0;
  for (const auto& st : j["steps"]["steps"]) top = std::max(top, st["tread_id"].get<int>());
  EXPECT_EQ(top, 7) << r.out;  // treads are ids 2..7
  // Bad --feet: a clear error naming the option.
  const CmdResult bad = runCmd("plan --map '" + (tmp / "spiral.json") + "' --from '-0.3 0 0.72 0' --feet '1 2 3' --out '" + (tmp / "p.json") + "'", tmp);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--feet: expected"), std::string::npos) << bad.err;
}
