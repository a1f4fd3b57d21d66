#pragma once
// Runs the fras CLI as a subprocess and captures exit code, stdout and stderr.

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fras::test {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `fras <args>` in the folder `cwd`.
inline CliResult run_cli_in(const std::filesystem::path& cwd, const std::string& args) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const auto tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out = dir / ("fras_cli_out_" + tag);
  const auto err = dir / ("fras_cli_err_" + tag);
  const std::string command = std::string("cd '") + cwd.string() + "' && '" + FRAS_CLI + "' " + args + " >'" +
                              out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int status = std::system(command.c_str());
  CliResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = slurp(out);
  result.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return result;
}

/// Runs `fras <args>` in the source tree (relative paths such as asp/tests/... resolve there).
inline CliResult run_cli(const std::string& args) {
  return run_cli_in(FRAS_SOURCE_DIR, args);
}

/// The JSON object of `--json`: the last line of stdout.
inline nlohmann::json last_json_line(const std::string& out) {
  const auto end = out.find_last_not_of('\n');
  const auto start = out.rfind('\n', end);
  return nlohmann::json::parse(out.substr(start == std::string::npos ? 0 : start + 1, end - start));
}

/// Number of lines in a string (a trailing newline ends the last line).
inline int line_count(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines + (!text.empty() && text.back() != '\n');
}

}  // namespace fras::test
