// The master watchdog's decision (no master needed): a lost master after the timeout, a restarted master at once.
#include <gtest/gtest.h>

#include "dkff_localization/ros/master_watchdog.h"

namespace dkff_localization {
namespace {

TEST(MasterWatchdogJudge, SameMasterKeepsGoing) {
  MasterWatchdog::Judge judge(3.0);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(judge.update("run1 pid 7", 0.5 * i), "");
  EXPECT_EQ(judge.check(50.0), "");
}

TEST(MasterWatchdogJudge, NewIdentityTripsAtOnce) {
  MasterWatchdog::Judge judge(3.0);
  EXPECT_EQ(judge.update("run1 pid 7", 0.0), "");
  EXPECT_EQ(judge.update("", 0.5), "");  // killed ...
  const std::string reason = judge.update("run2 pid 9", 1.0);  // ... and restarted within the timeout
  EXPECT_NE(reason.find("restarted"), std::string::npos) << reason;
  EXPECT_NE(reason.find("run1 pid 7 -> run2 pid 9"), std::string::npos) << reason;
}

TEST(MasterWatchdogJudge, SilenceTripsAfterTheTimeoutOnly) {
  MasterWatchdog::Judge judge(3.0);
  EXPECT_EQ(judge.update("run1 pid 7", 10.0), "");
  EXPECT_EQ(judge.update("", 11.0), "");
  EXPECT_EQ(judge.check(12.9), "");
  EXPECT_EQ(judge.update("", 13.0), "");
  EXPECT_NE(judge.check(13.1).find("has not answered"), std::string::npos);
  EXPECT_NE(judge.update("", 13.2).find("has not answered"), std::string::npos);
}

TEST(MasterWatchdogJudge, ShortOutageOfTheSameMasterIsForgiven) {
  MasterWatchdog::Judge judge(3.0);
  EXPECT_EQ(judge.update("run1 pid 7", 0.0), "");
  EXPECT_EQ(judge.update("", 2.0), "");
  EXPECT_EQ(judge.update("run1 pid 7", 2.5), "");
  EXPECT_EQ(judge.check(5.0), "");
}

TEST(MasterWatchdogJudge, NoAnswerFromTheStartCountsFromTheFirstQuery) {
  MasterWatchdog::Judge judge(1.0);
  EXPECT_EQ(judge.check(100.0), "");  // before the first query: nothing known yet
  EXPECT_EQ(judge.update("", 100.0), "");
  EXPECT_NE(judge.check(101.5), "");
}

}  // namespace
}  // namespace dkff_localization

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
