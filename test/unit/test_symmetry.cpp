#include <gtest/gtest.h>

#include "neurodyn/core/error.h"
#include "neurodyn/core/symmetry.h"

using namespace neurodyn;

TEST(Symmetry, WithoutSymmetryTheErrorIsTheWrappedDifference) {
  EXPECT_DOUBLE_EQ(symmetricAngleError(10, -10, 1), 20);
  EXPECT_DOUBLE_EQ(symmetricAngleError(170, -170, 1), 20);
  EXPECT_DOUBLE_EQ(symmetricAngleError(180, 0, 1), 180);
  EXPECT_DOUBLE_EQ(symmetricAngleError(-180, 0, 1), 180);
  EXPECT_DOUBLE_EQ(symmetricAngleError(725, 0, 1), 5);
  EXPECT_DOUBLE_EQ(symmetricAngleError(0, 0, 1), 0);
}

TEST(Symmetry, AnglesCompareModuloTheSymmetryPeriod) {
  // A half-turn symmetric object (a lying box): 180 degrees apart is the same pose.
  EXPECT_NEAR(symmetricAngleError(175, -3, 2), 2, 1e-9);
  EXPECT_NEAR(symmetricAngleError(120, -60, 2), 0, 1e-9);
  EXPECT_NEAR(symmetricAngleError(90, 0, 2), 90, 1e-9);   // the farthest two poses can be
  EXPECT_NEAR(symmetricAngleError(100, 0, 2), 80, 1e-9);
  EXPECT_NEAR(symmetricAngleError(-100, 0, 2), 80, 1e-9);
  // A quarter-turn symmetric one (a square box from above).
  EXPECT_NEAR(symmetricAngleError(95, 0, 4), 5, 1e-9);
  EXPECT_NEAR(symmetricAngleError(-130, 0, 4), 40, 1e-9);
  EXPECT_NEAR(symmetricAngleError(45, 0, 4), 45, 1e-9);
  EXPECT_NEAR(symmetricAngleError(181, 0, 3), 59, 1e-9);
  // Every angle alike (a ball, an upright can).
  EXPECT_DOUBLE_EQ(symmetricAngleError(137, -12, 0), 0);
  // The error is the same either way round and never above half the period.
  for (int order : {1, 2, 3, 4, 6})
    for (double a = -400; a <= 400; a += 37)
      for (double b = -190; b <= 190; b += 53) {
        const double e = symmetricAngleError(a, b, order);
        EXPECT_NEAR(e, symmetricAngleError(b, a, order), 1e-9) << a << " " << b << " " << order;
        EXPECT_LE(e, 180.0 / order + 1e-9);
        EXPECT_GE(e, 0);
      }
}

TEST(Symmetry, NearestEquivalentAngleIsOneOfThePosesNextToTheReference) {
  EXPECT_NEAR(nearestEquivalentAngle(170, 0, 2), -10, 1e-9);
  EXPECT_NEAR(nearestEquivalentAngle(-170, 90, 2), 10, 1e-9);
  EXPECT_NEAR(nearestEquivalentAngle(100, 0, 4), 10, 1e-9);
  EXPECT_NEAR(nearestEquivalentAngle(350, 0, 1), -10, 1e-9);
  EXPECT_DOUBLE_EQ(nearestEquivalentAngle(33, 71, 0), 71);
  // Half a period away: the one above the reference, so the answer is unique.
  EXPECT_NEAR(nearestEquivalentAngle(90, 0, 2), 90, 1e-9);
  EXPECT_NEAR(nearestEquivalentAngle(-90, 0, 2), 90, 1e-9);
}

TEST(Symmetry, AnOrderOutsideTheRangeIsRefused) {
  EXPECT_THROW(symmetricAngleError(0, 0, -1), Error);
  EXPECT_THROW(nearestEquivalentAngle(0, 0, kMaxSymmetryOrder + 1), Error);
  EXPECT_NO_THROW(symmetricAngleError(0, 0, kMaxSymmetryOrder));
  try {
    checkSymmetryOrder(-2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside 0..360"), std::string::npos);
  }
}
