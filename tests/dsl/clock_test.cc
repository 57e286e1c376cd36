#include "dsl/clock.h"

#include <gtest/gtest.h>

namespace sortie::dsl {
namespace {

TEST(ManualClock, StartsWhereToldAndMovesOnlyWhenAdvanced) {
  ManualClock clock(2.0);
  EXPECT_DOUBLE_EQ(clock.Now(), 2.0);
  clock.Advance(0.5);
  EXPECT_DOUBLE_EQ(clock.Now(), 2.5);
  clock.Set(10.0);
  EXPECT_DOUBLE_EQ(clock.Now(), 10.0);
}

TEST(ManualClockDeathTest, RefusesToGoBackwards) {
  ManualClock clock(5.0);
  EXPECT_DEATH(clock.Set(4.0), "cannot be set into the past");
  EXPECT_DEATH(clock.Advance(-1.0), "cannot go backwards");
}

TEST(WallClock, IsMonotonicAndStartsNearZero) {
  WallClock clock;
  const double first = clock.Now();
  const double second = clock.Now();
  EXPECT_GE(first, 0.0);
  EXPECT_LT(first, 60.0);
  EXPECT_GE(second, first);
}

}  // namespace
}  // namespace sortie::dsl
