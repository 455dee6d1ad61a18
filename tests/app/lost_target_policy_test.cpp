// The lost-target policy: a control decision of the app (perception only says a target is lost).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "pointguard/app/pipeline/lost_target.h"

namespace pointguard::app {
namespace {

TEST(LostTargetPolicy, NamesRoundTripAndBadOnesAreNamed) {
  for (const LostTargetPolicy p : {LostTargetPolicy::kHoldLast, LostTargetPolicy::kReturnToRest}) {
    EXPECT_EQ(ParseLostTargetPolicy(LostTargetPolicyName(p)), p);
  }
  try {
    ParseLostTargetPolicy("wave");
    FAIL() << "expected 'wave' to be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wave"), std::string::npos);
  }
}

}  // namespace
}  // namespace pointguard::app
