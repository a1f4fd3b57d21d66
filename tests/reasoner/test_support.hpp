#pragma once
// Helpers shared by the reasoner tests.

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

inline std::vector<std::string> action_subset(std::vector<std::string> atoms) {
  std::erase_if(atoms, [](const std::string& a) {
    return !(a.starts_with("reach(") || a.starts_with("grasp(") || a.starts_with("pull(") ||
             a.starts_with("move(") || a.starts_with("release("));
  });
  std::sort(atoms.begin(), atoms.end());
  return atoms;
}

}  // namespace fras::reasoner::testing
