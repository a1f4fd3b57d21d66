// The context reader of `fras plan --context`: exported contexts read, anything that
// could make the grounder run away or allocate without bound is refused with an InputError
// naming its line. Inputs of the kind fuzz/fuzz_context.cpp produces.

#include "core/errors.hpp"
#include "reasoner/reasoner.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace fras::reasoner {
namespace {

std::string error_of(const std::string& facts) {
  try {
    check_context_facts(facts);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ContextReader, ReadsEveryExportedFixture) {
  const std::vector<std::pair<std::string, int>> fixtures{
      {"scenario_a", 4}, {"scenario_b", 4}, {"scenario_c", 4}, {"no_admissible", 3}};
  for (const auto& [name, grid] : fixtures) {
    const std::string facts = testing::read_file(testing::asp_dir() / "tests" / (name + ".lp"));
    EXPECT_EQ(check_context_facts(facts), grid) << name;
  }
}

TEST(ContextReader, RefusesRulesThatWouldGroundForever) {
  const std::string e = error_of("grid(1). block(b(1,1)).\np(0).\np(X+1) :- p(X).\n");
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  EXPECT_NE(e.find("ground fact"), std::string::npos) << e;
}

TEST(ContextReader, RefusesIntervalsPoolsVariablesAndDirectives) {
  EXPECT_NE(error_of("grid(1). block(b(1,1)). big(1..1000000000)."), "");
  EXPECT_NE(error_of("grid(1). block(b(1,1)). p(1;2)."), "");
  EXPECT_NE(error_of("grid(1). block(b(1,1)). p(1+1)."), "");
  EXPECT_NE(error_of("grid(1). block(b(1,1)). #const n = 3."), "");
  EXPECT_NE(error_of("grid(1). block(b(1,1)). {p}."), "");
  EXPECT_EQ(error_of("grid(1). block(b(1,1)). block_point(b(1,1),-3,4,5). label(\"x\")."), "");
}

TEST(ContextReader, RefusesGridsOutsideTheConfigRange) {
  EXPECT_NE(error_of("grid(100000).").find("N in 1..64"), std::string::npos);  // 10¹⁰ blocks
  EXPECT_NE(error_of("grid(a).").find("grid(N)"), std::string::npos);          // was an internal error
  EXPECT_NE(error_of("grid(2). block(b(1,1)).").find("b(2,1) is missing"), std::string::npos);
}

}  // namespace
}  // namespace fras::reasoner
