// TALOS's collision matrix against its SRDF, and the controller's pairs derived from it.
#include <gtest/gtest.h>

#include <set>

#include "pointguard/robot_model/srdf.h"
#include "talos_fixture.h"

namespace pointguard::robot_model {
namespace {

TEST(CollisionMatrix, TalosKeepsNoPairTheSrdfDisablesAndSkipsEveryAdjacentOne) {
  const ImportedRobot& talos = testing::Talos();
  const Srdf srdf = ReadSrdf(testing::TalosSrdf());
  std::set<NamePair> disabled;
  for (const auto& [a, b] : srdf.disabled) disabled.insert(Canonical(a, b));
  const auto& links = talos.report.segment_links;
  // An active pair must have at least one link pair the SRDF does not disable.
  for (const auto& [a, b] : talos.report.matrix.active) {
    bool some_enabled = false;
    for (const std::string& la : links.at(a)) {
      for (const std::string& lb : links.at(b)) some_enabled = some_enabled || !disabled.contains(Canonical(la, lb));
    }
    EXPECT_TRUE(some_enabled) << a << " / " << b << " is disabled by the SRDF but kept";
  }
  // Every SRDF pair between two single-link segments is skipped, for one reason or another.
  std::set<NamePair> skipped;
  for (const SkippedPair& s : talos.report.matrix.skipped) skipped.insert(Canonical(s.a, s.b));
  int checked = 0;
  for (const NamePair& pair : disabled) {
    if (!links.contains(pair.first) || !links.contains(pair.second)) continue;
    if (links.at(pair.first).size() != 1 || links.at(pair.second).size() != 1) continue;
    EXPECT_TRUE(skipped.contains(pair)) << pair.first << " / " << pair.second;
    ++checked;
  }
  EXPECT_GT(checked, 200);
  // Adjacent: a URDF joint connects them (e.g. the upper arm and the elbow link).
  EXPECT_TRUE(skipped.contains(Canonical("arm_right_3_link", "arm_right_4_link")));
  EXPECT_EQ(talos.report.matrix.samples, 0);  // the SRDF decides: no sampling
  // Locked legs are rigid with the pelvis.
  EXPECT_GT(talos.report.matrix.Count(SkipReason::kRigid), 0);
  const size_t n = talos.description.segments.size();
  EXPECT_EQ(talos.report.matrix.active.size() + talos.report.matrix.skipped.size(), n * (n - 1) / 2);
}

TEST(CollisionMatrix, TalosPairsAreTheHandsForearmsAndHandsAgainstTheRest) {
  const ImportedRobot& talos = testing::Talos();
  const control::RobotModel model(talos.description);
  const std::set<std::string> distal = {"arm_right_4_link", "arm_right_5_link", "arm_right_6_link", "arm_right_7_link",
                                        "gripper_right_motor_double_link", "arm_left_4_link", "arm_left_5_link",
                                        "arm_left_6_link", "arm_left_7_link", "gripper_left_motor_double_link"};
  ASSERT_FALSE(talos.description.pairs.empty());
  std::set<NamePair> active;
  for (const auto& [a, b] : talos.report.matrix.active) active.insert(Canonical(a, b));
  for (const auto& [arm, other] : talos.description.pairs) {
    EXPECT_TRUE(distal.contains(arm)) << arm;
    EXPECT_TRUE(active.contains(Canonical(arm, other))) << arm << " / " << other;
  }
  // No checked pair touches at rest: those that do are skipped (and reported) as MoveIt's "Default".
  for (const auto& [a, b] : talos.report.matrix.in_contact_at_rest) {
    for (const auto& [arm, other] : talos.description.pairs) EXPECT_NE(Canonical(a, b), Canonical(arm, other));
  }
}

}  // namespace
}  // namespace pointguard::robot_model
