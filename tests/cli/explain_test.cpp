// fras plan --explain renders what the knowledge base shows: the clingo CLI run on the same
// exported context (clingo asp/*.lp ctx.lp) prints the same explanation atoms — each action's
// expected effects, the release reasons, the candidates' costs, the pull trajectories — that
// fras plan --explain --json reports, and the runner-up the explanation names is the cheapest
// candidate the CLI shows.

#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fras::test {
namespace {

const std::filesystem::path kAsp = std::filesystem::path(FRAS_SOURCE_DIR) / "asp";

bool explanation_atom(const std::string& atom) {
  for (const char* name : {"expected(", "release_reason(", "grasp_cost(", "pull_trajectory("}) {
    if (atom.rfind(name, 0) == 0) return true;
  }
  return false;
}

/// The explanation atoms of the last answer of `clingo asp/*.lp context`; nothing without clingo.
std::optional<std::set<std::string>> clingo_explanation(const std::filesystem::path& context) {
  if (std::system("clingo --version > /dev/null 2>&1") != 0) return std::nullopt;
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(kAsp)) {
    if (entry.path().extension() == ".lp") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  std::string command = "clingo --warn=none --outf=0";
  for (const auto& file : files) command += " '" + file + "'";
  command += " '" + context.string() + "' 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return std::nullopt;
  std::string out, line, answer;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe.get())) out += buffer.data();
  std::istringstream lines(out);
  bool next_is_answer = false;
  while (std::getline(lines, line)) {
    if (next_is_answer) answer = line, next_is_answer = false;
    if (line.rfind("Answer:", 0) == 0) next_is_answer = true;
  }
  std::set<std::string> atoms;
  std::istringstream words(answer);
  for (std::string w; words >> w;) {
    if (explanation_atom(w)) atoms.insert(w);
  }
  return atoms;
}

std::vector<std::string> fixtures() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(kAsp / "tests")) {
    if (entry.path().extension() == ".lp") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CliExplain, ClingoCliShowsTheExplanationAtomsFrasPlanReports) {
  int with_costs = 0, with_release = 0, with_expected = 0;
  for (const std::string& name : fixtures()) {
    const auto context = kAsp / "tests" / (name + ".lp");
    const auto cli = clingo_explanation(context);
    if (!cli) GTEST_SKIP() << "clingo CLI not installed";
    const CliResult r = run_cli("plan --context asp/tests/" + name + ".lp --explain --json");
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << name << ": " << r.err;
    const nlohmann::json j = last_json_line(r.out);
    std::set<std::string> reported;
    for (const auto& atom : j.at("atoms")) {
      if (explanation_atom(atom.get<std::string>())) reported.insert(atom.get<std::string>());
    }
    EXPECT_EQ(reported, *cli) << name;
    for (const std::string& a : *cli) {
      with_costs += a.rfind("grasp_cost(", 0) == 0;
      with_release += a.rfind("release_reason(", 0) == 0;
      with_expected += a.rfind("expected(", 0) == 0;
    }
  }
  // The fixtures exercise every kind of explanation atom, so an empty comparison cannot pass.
  EXPECT_GT(with_costs, 0);
  EXPECT_GT(with_release, 0);
  EXPECT_GT(with_expected, 0);
}

TEST(CliExplain, RunnerUpAndReleaseReasonAreTheOnesClingoShows) {
  const auto context = kAsp / "tests" / "scenario_c.lp";
  const auto cli = clingo_explanation(context);
  if (!cli) GTEST_SKIP() << "clingo CLI not installed";
  // The cheapest candidate other than the grasp point, by the costs clingo shows (priority 2
  // first), and the grasp point itself (the reach of the plan).
  const CliResult r = run_cli("plan --context asp/tests/scenario_c.lp --explain --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = last_json_line(r.out);
  std::string target;
  for (const auto& a : j.at("actions")) {
    if (a.at(0) == "reach") target = a.at(2).get<std::string>();
  }
  ASSERT_FALSE(target.empty()) << r.out;
  const std::regex cost_atom(R"(grasp_cost\((psm[12]),(b\(\d+,\d+\)),(\d),(\d+)\))");
  std::map<std::string, std::array<long, 3>> costs;
  for (const std::string& a : *cli) {
    std::smatch m;
    if (std::regex_match(a, m, cost_atom)) costs[m[2]][2 - std::stoi(m[3])] = std::stol(m[4]);
  }
  std::string runner_up;
  for (const auto& [block, cost] : costs) {
    if (block != target && (runner_up.empty() || cost < costs.at(runner_up))) runner_up = block;
  }
  ASSERT_FALSE(runner_up.empty());
  const std::string label = std::regex_replace(runner_up, std::regex(R"(b\((\d+),(\d+)\))"), "($1,$2)");
  std::string reasons;
  for (const auto& reason : j.at("reasons")) reasons += reason.get<std::string>() + "\n";
  EXPECT_NE(reasons.find("runner-up " + label), std::string::npos) << reasons;
  ASSERT_TRUE(cli->count("release_reason(psm1,b(3,3),near_ap)")) << "scenario_c: the grasp near an AP";
  EXPECT_NE(reasons.find("close to an attachment point"), std::string::npos) << reasons;
}

}  // namespace
}  // namespace fras::test
