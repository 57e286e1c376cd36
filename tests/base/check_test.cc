// The one check header: a broken invariant aborts with file:line, the condition and the message;
// bad input throws sortie::InputError with its message.
#include "base/check.h"

#include <gtest/gtest.h>

#include <string>

namespace sortie {
namespace {

int Checked(int value) {
  SORTIE_CHECK(value >= 0, "value must be non-negative, got " + std::to_string(value));
  return value;
}

TEST(Check, APassingCheckDoesNothing) { EXPECT_EQ(Checked(3), 3); }

TEST(CheckDeathTest, AFailingCheckAbortsWithFileLineConditionAndMessage) {
  EXPECT_DEATH(Checked(-2),
               "sortie: .*tests/base/check_test.cc:[0-9]+: check failed: value >= 0: value must "
               "be non-negative, got -2");
}

TEST(Check, TheMessageIsOnlyBuiltWhenTheCheckFails) {
  int built = 0;
  const auto message = [&] {
    ++built;
    return std::string("never");
  };
  SORTIE_CHECK(true, message());
  EXPECT_EQ(built, 0);
}

TEST(Check, BadInputThrowsATypedErrorWithItsLocation) {
  const std::string where = "mission.txt:3";
  try {
    SORTIE_CHECK_INPUT(false, where + ": expected a duration");
    FAIL() << "no throw";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(), "mission.txt:3: expected a duration");
  }
  EXPECT_NO_THROW(SORTIE_CHECK_INPUT(true, "unused"));
}

}  // namespace
}  // namespace sortie
