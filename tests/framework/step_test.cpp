#include "framework/step.hpp"

#include <gtest/gtest.h>

namespace fras::framework {
namespace {

TEST(EpisodeEnd, LimitsTruncateTheRestTerminate) {
  EXPECT_TRUE(time_limit(600.0).truncated());
  EXPECT_TRUE(step_limit(100).truncated());
  for (const EpisodeEnd& end : {roi_exposed(), no_plan("x"), no_executable_action(), replan_limit(5),
                                safe_stop_end("x"), aborted_end(), ended_by_caller("")}) {
    EXPECT_TRUE(end.terminated()) << end.reason;
    EXPECT_FALSE(end.truncated()) << end.reason;
  }
  EXPECT_TRUE(roi_exposed().success());
  EXPECT_FALSE(safe_stop_end("x").success());
  EXPECT_EQ(ended_by_caller("").reason, "ended by the caller");
  EXPECT_EQ(ended_by_caller("done here").reason, "done here");
}

TEST(AgentStepEnd, SafeStopFirstThenExposureThenTheStepsEndThenNothingExecutableThenTheStepLimit) {
  int asked = 0;
  const auto executable = [&asked] {
    ++asked;
    return true;
  };
  const auto nothing = [] { return false; };
  StepOutcome stopped;
  stopped.end = safe_stop_end("force (psm1)");
  EXPECT_EQ(agent_step_end(stopped, true, executable, 1, 100)->kind, EndKind::safe_stop);
  StepOutcome timed_out;
  timed_out.end = time_limit(600.0);
  EXPECT_EQ(agent_step_end(timed_out, true, executable, 1, 100)->kind, EndKind::roi_exposed);
  EXPECT_EQ(agent_step_end(timed_out, false, executable, 1, 100)->kind, EndKind::time_limit);
  EXPECT_EQ(asked, 0);  // the executable actions are asked for only when nothing else ended it
  const StepOutcome done;
  EXPECT_EQ(agent_step_end(done, false, nothing, 1, 100)->kind, EndKind::no_executable);
  EXPECT_EQ(agent_step_end(done, false, executable, 100, 100)->kind, EndKind::step_limit);
  EXPECT_FALSE(agent_step_end(done, false, executable, 99, 100));
  EXPECT_EQ(asked, 2);
}

}  // namespace
}  // namespace fras::framework
