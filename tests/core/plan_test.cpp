#include "core/plan.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>

#include <string>

namespace fras {
namespace {

TEST(ParseAction, ReadsWhatActionAtomWrites) {
  for (ActionKind kind : {ActionKind::reach, ActionKind::grasp, ActionKind::pull, ActionKind::move}) {
    Action action;
    action.kind = kind;
    action.arm = Arm::psm2;
    action.block = BlockId{3, 12};
    action.step = 4;
    EXPECT_EQ(parse_action(action_atom(action)), action) << action_atom(action);
  }
  Action release;
  release.kind = ActionKind::release;
  release.arm = Arm::psm1;
  release.step = 7;
  EXPECT_EQ(parse_action(action_atom(release)), release);
}

TEST(ParseAction, AcceptsTheUsersSpellingWithoutStep) {
  const Action a = parse_action(" reach( psm2, b(2,3) ).");
  EXPECT_EQ(a.kind, ActionKind::reach);
  EXPECT_EQ(a.arm, Arm::psm2);
  EXPECT_EQ(a.block, (BlockId{2, 3}));
  EXPECT_EQ(a.step, 0);
  EXPECT_FALSE(parse_action("release(psm1)").block.has_value());
  EXPECT_EQ(parse_action("release(psm1,b(1,1))").block, (BlockId{1, 1}));
}

/// The message names the atom and says what was expected.
void expect_error(const std::string& atom, const std::string& part) {
  try {
    parse_action(atom);
    ADD_FAILURE() << atom << " parsed";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'" + atom + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(part), std::string::npos) << message;
  }
}

TEST(ParseAction, RejectsMalformedAtomsWithTheReason) {
  expect_error("lift(psm1,b(1,1))", "expected one of reach, grasp, release, pull, move, got 'lift'");
  expect_error("reach(psm3,b(1,1))", "expected psm1 or psm2, got 'psm3'");
  expect_error("reach(psm1)", "reach names a block");
  expect_error("reach(psm1,b(0,2))", "integers i, j >= 1");
  expect_error("reach(psm1,b(x,2))", "integers i, j >= 1");
  expect_error("reach(psm1,b(1,2)", "unbalanced parentheses");
  expect_error("reach psm1", "expected kind(arm,b(i,j))");
  expect_error("grasp(psm1,b(1,2),-1)", "expected a block b(i,j) or a step");
  expect_error("grasp(psm1,3,b(1,2))", "expected a block b(i,j) or a step");
  expect_error("pull(psm1,b(1,2),1,2)", "at most 3 arguments");
}

}  // namespace
}  // namespace fras
