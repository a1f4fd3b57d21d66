// The console's command line: bad input is one error line and exit 2, before anything runs or is served.

#include "cli_helpers.hpp"
#include "test_temp.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fras::test {
namespace {

void expect_one_error_line(const CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("monitor:"), std::string::npos) << "nothing was served: " << r.out;
}

TEST(CliConsole, ConsoleOptionsWithoutMonitorAreBadInput) {
  expect_one_error_line(run_cli("run --seed 1 --start-paused"), "--start-paused needs --monitor");
  expect_one_error_line(run_cli("run --seed 1 --approve"), "--approve needs --monitor");
  expect_one_error_line(run_cli("run --seed 1 --pace 2"), "--pace needs --monitor");
}

TEST(CliConsole, BadAddressOrPaceIsBadInput) {
  expect_one_error_line(run_cli("run --seed 1 --monitor localhost"),
                        "--monitor localhost: expected [HOST:]PORT");
  expect_one_error_line(run_cli("run --seed 1 --monitor 0 --pace -1"), "--pace -1");
}

TEST(CliConsole, ReplayOfAnOlderOrCutShortRecordIsOneErrorLine) {
  const auto dir = fras::test::temp_path("fras_cli_console");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "old.jsonl") << "{\"type\":\"start\",\"seed\":1}\n{\"type\":\"end\",\"result\":{}}\n";
  expect_one_error_line(run_cli("monitor --replay '" + (dir / "old.jsonl").string() + "'"),
                        "old.jsonl:1: record written by an older fras");
  std::ofstream(dir / "cut.jsonl")
      << "{\"type\":\"start\",\"version\":2}\n{\"type\":\"tick\",\"tick\":1}\n{\"type\":\"ti";
  expect_one_error_line(run_cli("monitor --replay '" + (dir / "cut.jsonl").string() + "'"),
                        "cut.jsonl:3: not a JSON line of a fras record (the record was cut short)");
  expect_one_error_line(run_cli("monitor --replay '" + (dir / "missing.jsonl").string() + "'"),
                        "cannot open");
  // A field the console reads, of another type, was exit 1, "internal error" (crashed fuzz_record).
  std::ofstream(dir / "typed.jsonl")
      << "{\"type\":\"start\",\"version\":2}\n{\"type\":\"tick\",\"action\":1}\n"
         "{\"type\":\"end\",\"result\":{}}\n";
  expect_one_error_line(run_cli("monitor --replay '" + (dir / "typed.jsonl").string() + "'"),
                        "typed.jsonl:2: tick line: \"action\" must be a string, found number");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fras::test
