#pragma once
// Helpers shared by the reasoner tests.

#include "core/config.hpp"
#include "core/plan.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fras::reasoner::testing {

/// The default settings with a deadline no loaded CI machine reaches: tests check plans, not speed.
inline ReasonerConfig test_config() {
  ReasonerConfig config;
  config.deadline_ms = 60000.0;
  return config;
}

inline std::filesystem::path source_dir() {
  return FRAS_SOURCE_DIR;
}
inline std::filesystem::path asp_dir() {
  return source_dir() / "asp";
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> action_atoms(const Plan& plan) {
  std::vector<std::string> atoms;
  for (const Action& a : plan.actions) atoms.push_back(action_atom(a));
  return atoms;
}

/// Runs the clingo CLI on the knowledge base and one context; the last answer's atoms.
inline std::optional<std::vector<std::string>> clingo_cli_answer(const std::filesystem::path& context,
                                                                 const std::string& extra_args = "") {
  if (std::system("clingo --version > /dev/null 2>&1") != 0) return std::nullopt;
  std::string command = "clingo --warn=none --outf=0";
  // asp/*.lp, as a user would type it.
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(asp_dir())) {
    if (entry.path().extension() == ".lp") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) command += " '" + file + "'";
  command += extra_args;
  command += " '" + context.string() + "' 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return std::nullopt;
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe.get())) out += buffer;
  std::istringstream lines(out);
  std::string line, answer;
  bool next_is_answer = false;
  while (std::getline(lines, line)) {
    if (next_is_answer) answer = line, next_is_answer = false;
    if (line.rfind("Answer:", 0) == 0) next_is_answer = true;
  }
  std::vector<std::string> atoms;
  std::istringstream words(answer);
  for (std::string w; words >> w;) atoms.push_back(w);
  return atoms;
}

/// The action atoms of a clingo answer, the grasp point's ones composed as the driver reads them:
/// target(A,B) with reach_target(A,T) is reach(A,B,T) (asp/actions.lp). Sorted.
inline std::vector<std::string> action_subset(const std::vector<std::string>& atoms) {
  std::vector<std::string> out;
  std::vector<std::pair<std::string, std::string>> targets;  // arm, block term
  for (const std::string& a : atoms) {
    if (a.starts_with("target(")) {
      const auto comma = a.find(',');
      targets.emplace_back(a.substr(7, comma - 7), a.substr(comma + 1, a.size() - comma - 2));
    }
  }
  for (const std::string& a : atoms) {
    if (a.starts_with("pull(") || a.starts_with("move(") || a.starts_with("release(")) out.push_back(a);
    for (const char* kind : {"reach", "grasp", "pull"}) {
      const std::string prefix = std::string(kind) + "_target(";
      if (!a.starts_with(prefix)) continue;
      const auto comma = a.find(',');
      const std::string arm = a.substr(prefix.size(), comma - prefix.size());
      const std::string step = a.substr(comma + 1, a.size() - comma - 2);
      for (const auto& [target_arm, block] : targets) {
        if (target_arm == arm) out.push_back(std::string(kind) + "(" + arm + "," + block + "," + step + ")");
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fras::reasoner::testing
