// End-to-end tests of `polygmap climb --robot physics` (the default robot): the MuJoCo humanoid
// with torque-limited joints and sole contacts, walked by its controller along the plan.
// stairs_4 takes ~30-60 s wall per run on the 2-core machine (real-time factor ~1.5 with the
// full camera and perception).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

namespace {

int run(const std::string& args, std::string* out = nullptr) {
  const std::string log = ::testing::TempDir() + "/climb_phys_log_" + std::to_string(::getpid()) + ".txt";
  const int st = std::system((std::string(POLYGMAP_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  if (out) {
    std::ifstream in(log);
    *out = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// Rows of a CSV file as numbers by column name (header first; no quoted numeric fields).
struct NumericCsv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& n) const {
    for (size_t i = 0; i < header.size(); ++i) if (header[i] == n) return static_cast<int>(i);
    return -1;
  }
};

NumericCsv readCsv(const std::string& path) {
  NumericCsv c;
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (!l.empty() && l.back() == ',') f.emplace_back();
    return f;
  };
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line)) if (!line.empty()) c.rows.push_back(split(line));
  return c;
}

nlohmann::json runJson(const std::string& dir) {
  std::ifstream in(dir + "/run.json");
  EXPECT_TRUE(in) << dir;
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

/// What every physical run must show: torques within the joints' limits (the actuator clamps
/// them; the ratio is what was applied), soles that do not sink into the treads, the ZMP
/// reference followed by the centre of pressure the soles' forces produce, and no step judged
/// off its tread.
void expectPhysicalRun(const std::string& dir, const nlohmann::json& j) {
  EXPECT_EQ(j["robot"], "physics");
  ASSERT_TRUE(j.contains("physics")) << j.dump();
  const auto& p = j["physics"];
  EXPECT_LE(p["max_torque_ratio"].get<double>(), 1.0 + 1e-9);
  EXPECT_GT(p["max_torque_ratio"].get<double>(), 0.05);  // the joints carried the robot
  EXPECT_LT(p["max_sole_penetration_mm"].get<double>(), 5.0);
  EXPECT_GT(p["physics_steps"].get<long>(), 1000);
  EXPECT_GE(p["touchdowns"].get<int>(), j["metrics"]["steps"].get<int>());
  EXPECT_FALSE(j["fall"].get<bool>());

  const NumericCsv ph = readCsv(dir + "/physics.csv");
  ASSERT_GT(ph.rows.size(), 100u);
  const int cfl = ph.col("force_left"), cfr = ph.col("force_right"), czx = ph.col("zmp_ref_x"), ccx = ph.col("cop_x"),
            czy = ph.col("zmp_ref_y"), ccy = ph.col("cop_y"), ccz = ph.col("com_z");
  for (int c : {cfl, cfr, czx, ccx, czy, ccy, ccz}) ASSERT_GE(c, 0);
  // Body weight (44.5 kg) is carried by the soles: their mean total normal force over the run is
  // within 10 % of m g (the swing accelerations average out).
  // The measured centre of pressure follows the controller's ZMP reference: its error is a
  // fraction of the reference's own lateral sway (the weight moving from sole to sole).
  double force = 0.0, err2 = 0.0, err_y2 = 0.0, ref_y = 0.0, ref_y2 = 0.0;
  int n_cop = 0;
  for (const auto& r : ph.rows) {
    const double fl = std::stod(r[cfl]), fr = std::stod(r[cfr]);
    force += fl + fr;
    if (fl + fr > 200.0) {  // loaded soles: the CoP is defined
      const double zy = std::stod(r[czy]);
      const double dx = std::stod(r[ccx]) - std::stod(r[czx]), dy = std::stod(r[ccy]) - zy;
      err2 += dx * dx + dy * dy;
      err_y2 += dy * dy;
      ref_y += zy;
      ref_y2 += zy * zy;
      ++n_cop;
    }
  }
  EXPECT_NEAR(force / ph.rows.size(), 44.5 * 9.81, 0.1 * 44.5 * 9.81);
  ASSERT_GT(n_cop, 100);
  const double sway = std::sqrt(std::max(0.0, ref_y2 / n_cop - (ref_y / n_cop) * (ref_y / n_cop)));
  EXPECT_GT(sway, 0.02) << "no lateral weight shift in the ZMP reference";
  EXPECT_LT(std::sqrt(err_y2 / n_cop), 0.5 * sway) << "the centre of pressure does not follow the ZMP reference";
  // ... and within a quarter of the sole's length overall (stairs_4 SS: 50 mm, mostly along x
  // on the step-ups; flat DS walking: well below).
  EXPECT_LT(std::sqrt(err2 / n_cop), 0.065);

  const NumericCsv st = readCsv(dir + "/steps.csv");
  const int csup = st.col("support"), cedge = st.col("edge_contacts");
  ASSERT_GE(csup, 0);
  ASSERT_GE(cedge, 0);
  for (const auto& r : st.rows) EXPECT_GE(std::stod(r[csup]), 0.75) << "step " << r[0];
}

TEST(ClimbPhysics, Stairs4DoubleStepOnTheTrueTreads) {
  // The walking controller alone: planned on the true treads and the true pose, so e_m is the
  // controller's tracking error (touchdown against the planned foothold).
  const std::string dir = ::testing::TempDir() + "/climb_phys_truth";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("climb --scenario stairs_4 --gait DS --map-from-truth --no-report --quiet --out " + dir, &out), 0) << out;
  EXPECT_NE(out.find("physics"), std::string::npos) << out;
  const auto j = runJson(dir);
  EXPECT_TRUE(j["success"].get<bool>()) << j["reason"];
  EXPECT_TRUE(j["map_from_truth"].get<bool>());
  EXPECT_GE(j["metrics"]["steps"].get<int>(), 8);
  EXPECT_LE(j["metrics"]["e_m_mm"].get<double>(), 8.0);
  EXPECT_EQ(j["metrics"]["edge_contact_steps"].get<int>(), 0);
  expectPhysicalRun(dir, j);
}

TEST(ClimbPhysics, SpiralSingleStepOnTheTrueTreads) {
  // SS on the 22 deg spiral swings each foot 44 deg and up to 0.7 m, up two treads: the trailing
  // leg lifts off with its knee straight (a singular leg Jacobian) and the turn's yaw moment
  // reacts on the stance sole. In the closed loop, without the damped leg inverse every joint
  // asked for its torque limit at that lift-off and the foot landed 0.2 m short; without the
  // stance sole's yaw-moment limit the stance feet spun and e_m was 46 mm.
  const std::string dir = ::testing::TempDir() + "/climb_phys_spiral";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("climb --scenario spiral --gait SS --map-from-truth --no-report --quiet --out " + dir, &out), 0) << out;
  const auto j = runJson(dir);
  EXPECT_TRUE(j["success"].get<bool>()) << j["reason"];
  EXPECT_GE(j["metrics"]["steps"].get<int>(), 12);
  EXPECT_LE(j["metrics"]["e_m_mm"].get<double>(), 8.0);
  EXPECT_EQ(j["metrics"]["edge_contact_steps"].get<int>(), 0);
}

TEST(ClimbPhysics, Stairs4SingleStepOnItsOwnPerception) {
  // The whole loop on the physical robot: depth frames of the simulated camera on the moving
  // body, the state estimator on the simulated IMU, encoders and contacts, the map, the plans.
  const std::string dir = ::testing::TempDir() + "/climb_phys_ss";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("climb --scenario stairs_4 --gait SS --no-report --quiet --out " + dir, &out), 0) << out;
  const auto j = runJson(dir);
  EXPECT_TRUE(j["success"].get<bool>()) << j["reason"];
  EXPECT_FALSE(j["map_from_truth"].get<bool>());
  EXPECT_GE(j["metrics"]["steps"].get<int>(), 5);
  EXPECT_LE(j["metrics"]["e_m_mm"].get<double>(), 12.4);  // the paper's Gazebo figure
  EXPECT_GE(j["metrics"]["perception_hz_sim"].get<double>(), 29.0);
  expectPhysicalRun(dir, j);
}

TEST(ClimbPhysics, TooWeakKneesFallAndTheRunSaysSo) {
  // 20 N m knees cannot hold 44.5 kg on bent legs: the robot falls while standing up, the run
  // ends at the fall with exit 1, the reason names it, and the outputs up to it are written.
  const std::string dir = ::testing::TempDir() + "/climb_phys_fall";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/weak.yaml") << "robot:\n  joints:\n    knee:\n      max_torque: 20\n";
  std::string out;
  ASSERT_EQ(run("climb --scenario stairs_4 --gait DS --map-from-truth --no-report --config " + dir + "/weak.yaml --out " +
                    dir + "/run --quiet", &out), 1) << out;
  EXPECT_NE(out.find("FAILURE"), std::string::npos) << out;
  const auto j = runJson(dir + "/run");
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_TRUE(j["fall"].get<bool>()) << j["reason"];
  EXPECT_NE(j["reason"].get<std::string>().find("fall"), std::string::npos) << j["reason"];
  EXPECT_NEAR(j["physics"]["max_torque_ratio"].get<double>(), 1.0, 1e-6);  // saturated knees
  EXPECT_GT(j["physics"]["max_demand_ratio"].get<double>(), 1.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/run/physics.csv"));
}

TEST(ClimbPhysics, SimMjcfPrintsTheLoadablePhysicalRobot) {
  // `sim mjcf --robot physics`: the world MuJoCo loads, with the humanoid's 12 torque motors,
  // its free base and the standing keyframe.
  const std::string path = ::testing::TempDir() + "/climb_phys_world.xml";
  std::string out;
  ASSERT_EQ(run("sim mjcf --scenario stairs_4 --robot physics", &out), 0) << out;
  std::ofstream(path) << out;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_EQ(m->nu, 12);
  EXPECT_EQ(m->nkey, 1);
  EXPECT_EQ(m->nq, 7 + 12);  // the free base and the legs (the scene is static)
  for (int i = 0; i < m->nu; ++i) {
    EXPECT_TRUE(m->actuator_ctrllimited[i]);
    EXPECT_GT(m->actuator_ctrlrange[2 * i + 1], 0.0);
  }
  mj_deleteModel(m);
}

}  // namespace
