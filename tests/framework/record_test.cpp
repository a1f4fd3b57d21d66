#include "framework/record.hpp"
#include "test_temp.hpp"

#include "core/errors.hpp"
#include "framework/scenario.hpp"
#include "framework/trace.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fras::framework {
namespace {

TissueConfig small_tissue() {
  TissueConfig tissue;
  tissue.size_mm = {40.0, 30.0, 5.0};
  tissue.element_mm = 5.0;
  return tissue;
}

/// Decodes encode_surface's text (base64 of little-endian int16) back to mm.
std::vector<double> decode_surface(const std::string& text, double quantum_mm) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> bytes;
  for (std::size_t k = 0; k + 3 < text.size(); k += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (std::size_t m = 0; m < 4; ++m) {
      const char c = text[k + m];
      v <<= 6;
      if (c == '=')
        ++pad;
      else
        v |= static_cast<std::uint32_t>(alphabet.find(c));
    }
    bytes.push_back(static_cast<std::uint8_t>(v >> 16));
    if (pad < 2) bytes.push_back(static_cast<std::uint8_t>(v >> 8));
    if (pad < 1) bytes.push_back(static_cast<std::uint8_t>(v));
  }
  std::vector<double> mm;
  for (std::size_t k = 0; k + 1 < bytes.size(); k += 2) {
    const auto value = static_cast<std::int16_t>(static_cast<std::uint16_t>(bytes[k] | (bytes[k + 1] << 8)));
    mm.push_back(value * quantum_mm);
  }
  return mm;
}

TEST(TopSurface, BoxMeshTopIsCoveredByUpwardTriangles) {
  const sim::TetMesh mesh = sim::make_box_mesh(small_tissue());
  const TopSurface surface = top_surface(mesh);
  EXPECT_EQ(surface.nodes.size(), 9u * 7u);
  ASSERT_EQ(surface.triangles.size(), 2u * 8u * 6u);
  double area_mm2 = 0.0;
  for (const auto& t : surface.triangles) {
    const Vec3 normal =
        (surface.rest_mm[static_cast<std::size_t>(t[1])] - surface.rest_mm[static_cast<std::size_t>(t[0])])
            .cross(surface.rest_mm[static_cast<std::size_t>(t[2])] -
                   surface.rest_mm[static_cast<std::size_t>(t[0])]);
    EXPECT_GT(normal.z(), 0.0) << "triangles are counter-clockwise seen from +z";
    area_mm2 += 0.5 * normal.norm();
  }
  EXPECT_NEAR(area_mm2, 40.0 * 30.0, 1e-9);
  for (const Vec3& p : surface.rest_mm) EXPECT_DOUBLE_EQ(p.z(), 5.0);
}

TEST(TopSurface, EncodedPositionsDecodeWithinHalfAQuantum) {
  const sim::TetMesh mesh = sim::make_box_mesh(small_tissue());
  const TopSurface surface = top_surface(mesh);
  std::vector<Vec3> moved = mesh.rest_mm;
  for (std::size_t k = 0; k < moved.size(); ++k) moved[k] += Vec3(0.123, -4.567, 17.0 + 0.001 * k);
  const std::string text = encode_surface(surface, moved);
  EXPECT_EQ(text.size(), surface.nodes.size() * 8) << "6 bytes per vertex, 8 in base64";
  const std::vector<double> mm = decode_surface(text, surface.quantum_mm);
  ASSERT_EQ(mm.size(), surface.nodes.size() * 3);
  for (std::size_t v = 0; v < surface.nodes.size(); ++v)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(mm[3 * v + static_cast<std::size_t>(k)],
                  moved[static_cast<std::size_t>(surface.nodes[v])][k], 0.5 * surface.quantum_mm + 1e-12);
}

class RecordFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fras::test::temp_path(
        "fras-record-test-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  /// A short record as fras run --record writes it, with the tissue's surface.
  std::filesystem::path record() {
    Config config;
    config.tissue = small_tissue();
    const Environment environment = make_environment(Config{}, 3);  // the small tissue has no room for an ROI
    sim::TissueSimulation tissue(config, sim::make_box_mesh(config.tissue), {});
    const std::filesystem::path path = dir_ / "run.jsonl";
    JsonlRecorder recorder(path);
    recorder.on_start(config, ScenarioKind::standard, environment, tissue.mesh().node_count(),
                      tissue.mesh().tet_count());
    recorder.record_surface(tissue);
    TickRecord tick;
    tick.tick = 1;
    tick.t_s = 0.05;
    recorder.on_tick(tick);
    tissue.grasp(Arm::psm1, Vec3(0.0, 0.0, 5.0));
    tick.tick = 2;
    recorder.on_tick(tick);
    EpisodeResult result;
    result.end_reason = "ROI exposed";
    recorder.on_end(result);
    recorder.commit();
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(RecordFile, RecorderWritesAVersionedRecordWithTheSurface) {
  const std::vector<std::string> lines = read_record(record());
  ASSERT_EQ(lines.size(), 5u);
  const auto start = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(start["version"], kRecordVersion);
  const auto mesh = nlohmann::json::parse(lines[1]);
  EXPECT_EQ(mesh["type"], "mesh");
  EXPECT_EQ(mesh["vertices_mm"].size(), 9u * 7u * 3u);
  EXPECT_EQ(mesh["triangles"].size(), 2u * 8u * 6u * 3u);
  // The tissue did not move: the ticks carry no positions; the grasp is written when it changed.
  const auto first = nlohmann::json::parse(lines[2]), second = nlohmann::json::parse(lines[3]);
  EXPECT_FALSE(first.contains("surface"));
  EXPECT_FALSE(first.contains("grasped"));
  ASSERT_TRUE(second.contains("grasped"));
  EXPECT_FALSE(second["grasped"][0].empty()) << "psm1 holds the vertices at the centre";
  EXPECT_TRUE(second["grasped"][1].empty());
  EXPECT_EQ(nlohmann::json::parse(lines[4])["result"]["end_reason"], "ROI exposed");
}

TEST_F(RecordFile, OlderRecordIsRejectedNamingTheVersion) {
  const auto path = write("old.jsonl", "{\"type\":\"start\",\"seed\":1}\n{\"type\":\"end\",\"result\":{}}\n");
  try {
    read_record(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("old.jsonl:1: record written by an older fras"), std::string::npos)
        << e.what();
  }
}

TEST_F(RecordFile, RecordCutShortIsRejected) {
  std::ifstream in(record());
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut =
      whole.substr(0, whole.rfind("{\"type\":\"end\"") + 20);  // mid-way through the end line
  try {
    read_record(write("cut.jsonl", cut));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "cut.jsonl:5: not a JSON line of a fras record (the record was cut short)"),
              std::string::npos)
        << e.what();
  }
  const std::string without_end = whole.substr(0, whole.rfind("{\"type\":\"end\""));
  try {
    read_record(write("noend.jsonl", without_end));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noend.jsonl:4: the record was cut short"), std::string::npos)
        << e.what();
  }
}

TEST_F(RecordFile, FieldsTheConsoleReadsOfAnotherTypeAreRejected) {
  // Each of these crashed fuzz_record before the fix (inputs written by hand while writing the
  // target): fras monitor --replay read the lines with nlohmann's value(), which threw type_error
  // out of Console::replay (exit 1, "internal error") or cast 1e300 to int (undefined behaviour).
  std::ifstream in(record());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);  // start, mesh, tick, tick, end
  const auto with = [&](std::size_t k, const char* key, const nlohmann::json& value, bool in_result = false) {
    std::vector<std::string> changed = lines;
    nlohmann::json j = nlohmann::json::parse(changed[k]);
    (in_result ? j["result"][key] : j[key]) = value;
    changed[k] = j.dump();
    std::string text;
    for (const std::string& line : changed) text += line + '\n';
    return text;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with(2, "action", 1), "run.jsonl:3: tick line: \"action\" must be a string, found number"},
      {with(3, "tick", 1e300), "run.jsonl:4: tick line: \"tick\" must be an integer, found number"},
      {with(3, "tool_force_N", nlohmann::json::array({0.1})),
       "run.jsonl:4: tick line: \"tool_force_N\" must be an array of two numbers"},
      {with(4, "end_reason", nlohmann::json::array({1}), true),
       "run.jsonl:5: end line: \"result\".\"end_reason\" must be a string, found array"},
      {with(4, "result", "ROI exposed"), "run.jsonl:5: end line: \"result\" must be an object, found string"},
  };
  for (const auto& [text, message] : cases) {
    std::istringstream stream(text);
    try {
      read_record(stream, "run.jsonl");
      ADD_FAILURE() << "no error for " << message;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  std::string plan = R"j({"type":"plan","t_s":0,"trigger":["initial plan"]})j";
  std::istringstream stream(lines[0] + "\n" + plan + "\n" + lines[4] + "\n");
  EXPECT_THROW(read_record(stream, "run.jsonl"), InputError);
}

TEST_F(RecordFile, NotARecordIsRejected) {
  EXPECT_THROW(read_record(write("empty.jsonl", "")), InputError);
  EXPECT_THROW(read_record(write("tick.jsonl", "{\"type\":\"tick\"}\n")), InputError);
  EXPECT_THROW(read_record(dir_ / "missing.jsonl"), InputError);
}

}  // namespace
}  // namespace fras::framework
