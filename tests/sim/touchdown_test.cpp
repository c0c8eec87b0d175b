// Foot contact from force: threshold, hysteresis and the sensor's delay.
#include <gtest/gtest.h>

#include "sim/physics/touchdown.hpp"

using namespace polygmap::sim;

TEST(ContactDetector, LoadsAfterTheDelayAboveOnAndUnloadsBelowOff) {
  ContactDetectionParams p;
  p.on_force = 60.0;
  p.off_force = 30.0;
  p.delay = 0.005;
  ContactDetector d(p, false);
  double t = 0.0;
  // 59 N never loads it.
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(d.update(t += 0.001, 59.0));
  // 61 N loads it after 5 ms.
  const double t_on = t + 0.001;
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(d.update(t += 0.001, 61.0)) << i;
  EXPECT_TRUE(d.update(t += 0.001, 61.0));
  EXPECT_NEAR(d.lastChange(), t_on + 0.005, 1e-9);
  // Hysteresis: 40 N (between off and on) keeps it loaded.
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(d.update(t += 0.001, 40.0));
  // A dip below off_force shorter than the delay does not unload it.
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(d.update(t += 0.001, 10.0));
  EXPECT_TRUE(d.update(t += 0.001, 100.0));
  // 6 ms below it does.
  bool loaded = true;
  for (int i = 0; i < 6; ++i) loaded = d.update(t += 0.001, 5.0);
  EXPECT_FALSE(loaded);
}

TEST(ContactDetector, WithoutDelayItSwitchesAtOnce) {
  ContactDetectionParams p;
  p.delay = 0.0;
  ContactDetector d(p, true);
  EXPECT_TRUE(d.update(0.001, p.off_force + 1));
  EXPECT_FALSE(d.update(0.002, p.off_force));
  EXPECT_TRUE(d.update(0.003, p.on_force));
}
