#include "core/config.hpp"
#include "core/errors.hpp"
#include "test_temp.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fras {
namespace {

std::filesystem::path write_yaml(const std::string& name, const std::string& text) {
  const auto path = fras::test::temp_path(("fras_config_test_" + name + ".yaml"));
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::filesystem::path& path, const std::vector<std::string>& overrides = {}) {
  try {
    load_config(path, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, RobustFileEqualsBuiltInDefaults) {
  const Config robust = load_config(FRAS_SOURCE_DIR "/configs/robust.yaml");
  EXPECT_EQ(dump_config(robust), dump_config(Config{}));
}

/// The paper profile as overrides of the built-in defaults.
const std::vector<std::string> kPaperProfileKeys{
    "roi.attachment_clearance_mm=0",
    "tissue.element_mm=3.33",
    "tissue.material=corotated",
};

/// The keys in which the paper profile differs from fras's own strategy (EXPERIMENTS.md, "Two
/// profiles"): a changed default shows up here as an unexpected difference.
TEST(Config, PaperProfileKeepsThePapersValuesAndDiffersOnlyInItsListedKeys) {
  const Config paper = load_config(FRAS_SOURCE_DIR "/configs/paper.yaml");
  for (const Config& c : {paper, Config{}}) {  // §IV: both profiles share the paper's stated values
    EXPECT_DOUBLE_EQ(c.tissue.young_modulus_kpa, 3.0);
    EXPECT_DOUBLE_EQ(c.tissue.poisson_ratio, 0.45);
    EXPECT_EQ(c.awareness.grid, 7);
    EXPECT_DOUBLE_EQ(c.awareness.visibility_threshold, 0.7);
    EXPECT_DOUBLE_EQ(c.force.limit_n, 0.5);
    EXPECT_DOUBLE_EQ(c.motion.pull_height_mm, 50.0);
  }
  const Config expected = load_config("", kPaperProfileKeys);
  EXPECT_EQ(dump_config(paper), dump_config(expected));
}

TEST(Config, DumpRoundTrips) {
  Config c;
  c.awareness.grid = 10;
  c.reasoner.objective = Objective::paper;
  c.tissue.mesh = "my mesh.msh";
  const auto path = write_yaml("roundtrip", dump_config(c));
  EXPECT_EQ(dump_config(load_config(path)), dump_config(c));
}

TEST(Config, DumpWritesTheShortestRoundTripNumbers) {
  Config c;
  c.attachments.fraction = 0.3;
  c.tissue.size_mm = {100.1, 120.0, 5.25};
  const std::string dump = dump_config(c);
  EXPECT_NE(dump.find("fraction: 0.3\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("size_mm: [100.1, 120, 5.25]"), std::string::npos) << dump;
  EXPECT_EQ(dump.find("0.2999"), std::string::npos) << dump;
  const auto path = write_yaml("shortest", dump);
  const Config read = load_config(path);
  EXPECT_EQ(read.attachments.fraction, 0.3);
  EXPECT_EQ(read.tissue.size_mm[0], 100.1);
  EXPECT_EQ(read.tissue.size_mm[2], 5.25);
}

TEST(Config, UnknownKeyNamesFileAndDottedKey) {
  const auto path = write_yaml("unknown", "tissue:\n  youngs_modulus: 3\n");
  const std::string error = error_of(path);
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("tissue.youngs_modulus: unknown key"), std::string::npos) << error;
}

/// fuzz_config found that a YAML complex key ("? support:", a mapping as the key) threw yaml-cpp's
/// BadConversion out of load_config (exit 1); a key that is not a name is an InputError naming
/// the file and line.
TEST(Config, AKeyThatIsNotANameIsAnInputError) {
  const auto complex = write_yaml("complex_key", "tissue:\n  size_mm: [100, 120, 5]\n? support:\n");
  EXPECT_EQ(error_of(complex), complex.string() + ":3: expected a setting name as the key, got a mapping");
  EXPECT_NE(error_of(write_yaml("sequence_key", "tissue:\n  ? [a, b]\n  : 1\n"))
                .find(":2: tissue: expected a setting name as the key, got a sequence"),
            std::string::npos);
  EXPECT_NE(
      error_of(write_yaml("null_key", "~: 1\n")).find(":1: expected a setting name as the key, got a null"),
      std::string::npos);
}

TEST(Config, UnknownTopLevelGroup) {
  EXPECT_NE(error_of(write_yaml("group", "robots: {n: 2}\n")).find("robots: unknown key"), std::string::npos);
}

TEST(Config, WrongTypeIsReported) {
  const std::string error = error_of(write_yaml("type", "awareness:\n  grid: seven\n"));
  EXPECT_NE(error.find("awareness.grid: expected an integer in [2, 64], got 'seven'"), std::string::npos)
      << error;
  EXPECT_NE(error_of(write_yaml("type2", "tissue:\n  support: maybe\n"))
                .find("tissue.support: expected true or false"),
            std::string::npos);
  EXPECT_NE(error_of(write_yaml("type3", "tissue: 5\n")).find("tissue: expected a mapping"),
            std::string::npos);
}

TEST(Config, OutOfRangeValuesAreReportedWithTheRange) {
  EXPECT_NE(error_of(write_yaml("delta", "awareness: {visibility_threshold: 1.5}\n"))
                .find("awareness.visibility_threshold: expected a number in [0, 1], got 1.5"),
            std::string::npos);
  EXPECT_NE(error_of(write_yaml("grid", "awareness: {grid: 1}\n"))
                .find("awareness.grid: expected an integer in [2, 64]"),
            std::string::npos);
  EXPECT_NE(
      error_of(write_yaml("size", "tissue: {size_mm: [100, -1, 5]}\n")).find("tissue.size_mm: expected"),
      std::string::npos);
  EXPECT_NE(error_of(write_yaml("nu", "tissue: {poisson_ratio: 0.5}\n"))
                .find("tissue.poisson_ratio: expected a number in [0, 0.49] (soft tissue"),
            std::string::npos);
  EXPECT_NE(error_of(write_yaml("enum", "force: {measure: peak}\n"))
                .find("force.measure: expected one of tool, max_node"),
            std::string::npos);
}

TEST(Config, AttachmentAndGraspModelsAreParsedAndValidated) {
  const Config c =
      load_config("", {"attachments.model=spring", "attachments.spring_stiffness_n_m=250",
                       "grasp.model=spring", "grasp.spring_stiffness_n_m=40", "force.measure=ap_reaction"});
  EXPECT_EQ(c.attachments.model, AttachmentModel::spring);
  EXPECT_DOUBLE_EQ(c.attachments.spring_stiffness_n_m, 250.0);
  EXPECT_EQ(c.grasp.model, GraspModel::spring);
  EXPECT_DOUBLE_EQ(c.grasp.spring_stiffness_n_m, 40.0);
  EXPECT_EQ(c.force.measure, ForceMeasure::ap_reaction);
  EXPECT_EQ(load_config("", {"attachments.model=through"}).attachments.model, AttachmentModel::through);
  const auto path = write_yaml("models", dump_config(c));
  EXPECT_EQ(dump_config(load_config(path)), dump_config(c));
  EXPECT_NE(error_of("", {"attachments.spring_stiffness_n_m=0"})
                .find("attachments.spring_stiffness_n_m: expected a number in [10, 1000000] (N/m per disc"),
            std::string::npos);
  EXPECT_NE(error_of("", {"grasp.spring_stiffness_n_m=-5"}).find("grasp.spring_stiffness_n_m: expected"),
            std::string::npos);
  EXPECT_NE(error_of(write_yaml("amodel", "attachments: {model: glue}\n"))
                .find("attachments.model: expected one of bottom, through, spring, got 'glue'"),
            std::string::npos);
  EXPECT_NE(error_of("", {"grasp.model=magnet"}).find("grasp.model: expected one of rigid, spring"),
            std::string::npos);
}

TEST(Config, CrossFieldRoiMarginBelowHalfTheTissue) {
  const std::string error = error_of(write_yaml("margin", "roi: {margin_mm: 50}\n"));
  EXPECT_NE(error.find("roi.margin_mm: expected less than half the smaller tissue side"), std::string::npos)
      << error;
}

TEST(Config, InvalidYamlGivesLine) {
  const std::string error = error_of(write_yaml("syntax", "tissue:\n  size_mm: [1, 2\n"));
  EXPECT_NE(error.find("invalid YAML"), std::string::npos) << error;
}

TEST(Config, MissingFile) {
  EXPECT_NE(error_of("/nonexistent/fras.yaml").find("cannot open config file"), std::string::npos);
}

TEST(Config, SetOverridesAreAppliedAndValidated) {
  const Config c = load_config(
      FRAS_SOURCE_DIR "/configs/robust.yaml",
      {"awareness.grid=10", "force.limit_n=0", "reasoner.objective=paper", "tissue.size_mm=[80, 90, 4]"});
  EXPECT_EQ(c.awareness.grid, 10);
  EXPECT_DOUBLE_EQ(c.force.limit_n, 0.0);
  EXPECT_EQ(c.reasoner.objective, Objective::paper);
  EXPECT_DOUBLE_EQ(c.tissue.size_mm[1], 90.0);
  EXPECT_NE(error_of(FRAS_SOURCE_DIR "/configs/robust.yaml", {"awareness.grid=1"})
                .find("--set: awareness.grid: expected"),
            std::string::npos);
  EXPECT_NE(error_of("", {"awareness.gird=7"}).find("--set: awareness.gird: unknown key"), std::string::npos);
  EXPECT_NE(error_of("", {"awareness.grid"}).find("expected key=value"), std::string::npos);
}

/// The lateral-move guard and the safety monitor's force margin are policy: named keys whose
/// defaults are the factors the loop and the monitor applied before they were configurable.
TEST(Config, ForceGuardAndSafetyMarginAreKeysWithTheirDefaultsAndRanges) {
  for (const char* profile :
       {FRAS_SOURCE_DIR "/configs/robust.yaml", FRAS_SOURCE_DIR "/configs/paper.yaml"}) {
    const Config c = load_config(profile);
    EXPECT_DOUBLE_EQ(c.force.move_guard_fraction, 0.1);
    EXPECT_DOUBLE_EQ(c.safety.force_limit_factor, 1.2);
  }
  const Config c = load_config("", {"force.move_guard_fraction=0.25", "safety.force_limit_factor=1.5"});
  EXPECT_DOUBLE_EQ(c.force.move_guard_fraction, 0.25);
  EXPECT_DOUBLE_EQ(c.safety.force_limit_factor, 1.5);
  EXPECT_NE(dump_config(c).find("move_guard_fraction: 0.25"), std::string::npos);
  EXPECT_NE(error_of("", {"force.move_guard_fraction=-0.1"})
                .find("--set: force.move_guard_fraction: expected a number in [0, 10], got -0.1"),
            std::string::npos);
  EXPECT_NE(error_of("", {"safety.force_limit_factor=0"})
                .find("--set: safety.force_limit_factor: expected a number in (0, 100], got 0"),
            std::string::npos);
}

}  // namespace
}  // namespace fras
