// Meshes: the structured box, MSH/VTK/VTU round trips and the invalid-mesh errors.

#include "sim/mesh/mesh.hpp"
#include "core/errors.hpp"
#include "sim/mesh/mesh_io.hpp"
#include "test_temp.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fras::sim {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fras::test::temp_path("fras_sim_mesh_test");
  fs::create_directories(dir);
  return dir / name;
}

TissueConfig small_box() {
  TissueConfig t;
  t.size_mm = {20.0, 30.0, 5.0};
  t.element_mm = 5.0;
  t.layers = 2;
  return t;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Expects read_mesh to throw InputError whose message contains `needle`.
void expect_mesh_error(const fs::path& path, const std::string& needle) {
  try {
    read_mesh(path);
    FAIL() << path << ": expected an InputError containing '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(BoxMesh, DefaultHasExpectedCountsVolumeAndFrame) {
  const TetMesh mesh = make_box_mesh(TissueConfig{});
  EXPECT_EQ(mesh.node_count(), 21 * 25 * 3);
  EXPECT_EQ(mesh.tet_count(), 20 * 24 * 2 * 6);
  EXPECT_EQ(mesh.top_nodes.size(), 21u * 25u);
  EXPECT_EQ(mesh.bottom_nodes.size(), 21u * 25u);
  double volume = 0.0;
  Vec3 lo = mesh.rest_mm.front(), hi = lo;
  for (const auto& p : mesh.rest_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const auto& t : mesh.tets) {
    const double v =
        signed_volume(mesh.rest_mm[t[0]], mesh.rest_mm[t[1]], mesh.rest_mm[t[2]], mesh.rest_mm[t[3]]);
    EXPECT_GT(v, 0.0);
    volume += v;
  }
  EXPECT_NEAR(volume, 100.0 * 120.0 * 5.0, 1e-6);
  EXPECT_NEAR(lo.x(), -50.0, 1e-12);
  EXPECT_NEAR(hi.x(), 50.0, 1e-12);
  EXPECT_NEAR(lo.y(), -60.0, 1e-12);
  EXPECT_NEAR(hi.y(), 60.0, 1e-12);
  EXPECT_NEAR(lo.z(), 0.0, 1e-12);
  EXPECT_NEAR(hi.z(), 5.0, 1e-12);
  for (int v : mesh.top_nodes) EXPECT_NEAR(mesh.rest_mm[v].z(), 5.0, 1e-12);
  for (int v : mesh.bottom_nodes) EXPECT_NEAR(mesh.rest_mm[v].z(), 0.0, 1e-12);
  EXPECT_NO_THROW(validate_mesh(mesh));
}

TEST(BoxMesh, IsConformingEveryInteriorFaceSharedByTwoTets) {
  const TetMesh mesh = make_box_mesh(small_box());
  std::map<std::array<int, 3>, int> faces;
  for (const auto& t : mesh.tets) {
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f{};
      int k = 0;
      for (int a = 0; a < 4; ++a) {
        if (a != skip) f[static_cast<std::size_t>(k++)] = t[static_cast<std::size_t>(a)];
      }
      std::sort(f.begin(), f.end());
      ++faces[f];
    }
  }
  double boundary_area = 0.0;
  for (const auto& [f, count] : faces) {
    ASSERT_LE(count, 2);
    if (count == 1) {
      boundary_area +=
          0.5 *
          (mesh.rest_mm[f[1]] - mesh.rest_mm[f[0]]).cross(mesh.rest_mm[f[2]] - mesh.rest_mm[f[0]]).norm();
    }
  }
  // A non-conforming mesh would leave hanging faces inside and more boundary area.
  EXPECT_NEAR(boundary_area, 2 * (20.0 * 30.0 + 20.0 * 5.0 + 30.0 * 5.0), 1e-9);
}

TEST(BoxMesh, SurfaceSetsFromNormalsMatchTheStructuredSets) {
  const TetMesh box = make_box_mesh(small_box());
  TetMesh copy = box;
  assign_surfaces_by_normals(copy);
  EXPECT_EQ(copy.top_nodes, box.top_nodes);
  EXPECT_EQ(copy.bottom_nodes, box.bottom_nodes);
}

TEST(BoxMesh, RejectsNonPositiveSizes) {
  TissueConfig t = small_box();
  t.element_mm = 0.0;
  EXPECT_THROW(make_box_mesh(t), InputError);
  t = small_box();
  t.layers = 0;
  EXPECT_THROW(make_box_mesh(t), InputError);
}

struct Format {
  const char* name;
  const char* file;
  int kind;  // 0 msh ascii, 1 msh binary, 2 vtu, 3 vtk ascii, 4 vtk binary
};

class MeshRoundTrip : public ::testing::TestWithParam<Format> {};

TEST_P(MeshRoundTrip, ReadsBackTheSameMesh) {
  const TetMesh box = make_box_mesh(small_box());
  const fs::path path = scratch(GetParam().file);
  switch (GetParam().kind) {
    case 0: write_msh(box, path, false); break;
    case 1: write_msh(box, path, true); break;
    case 2: write_vtu(box, path); break;
    case 3: write_vtk(box, path, false); break;
    default: write_vtk(box, path, true); break;
  }
  const TetMesh read = read_mesh(path);
  ASSERT_EQ(read.node_count(), box.node_count());
  ASSERT_EQ(read.tets, box.tets);
  for (int i = 0; i < box.node_count(); ++i) EXPECT_LE((read.rest_mm[i] - box.rest_mm[i]).norm(), 1e-12);
  EXPECT_EQ(read.top_nodes, box.top_nodes);
  EXPECT_EQ(read.bottom_nodes, box.bottom_nodes);
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshRoundTrip,
                         ::testing::Values(Format{"msh_ascii", "box_ascii.msh", 0},
                                           Format{"msh_binary", "box_binary.msh", 1},
                                           Format{"vtu", "box.vtu", 2},
                                           Format{"vtk_ascii", "box_ascii.vtk", 3},
                                           Format{"vtk_binary", "box_binary.vtk", 4}),
                         [](const ::testing::TestParamInfo<Format>& p) { return std::string(p.param.name); });

TEST(MeshRead, MshPhysicalGroupsDefineTopAndBottom) {
  // Only the central top triangles are tagged "top": the reader must use the groups, not normals.
  const TetMesh box = make_box_mesh(small_box());
  TetMesh partial = box;
  partial.top_nodes.clear();
  for (int v : box.top_nodes) {
    if (std::abs(box.rest_mm[v].x()) <= 5.0 + 1e-9) partial.top_nodes.push_back(v);
  }
  const fs::path path = scratch("partial_top.msh");
  write_msh(partial, path, false);
  EXPECT_EQ(read_mesh(path).top_nodes, partial.top_nodes);
}

TEST(MeshRead, TruncatedMshNamesTheLine) {
  const fs::path full = scratch("full.msh");
  write_msh(make_box_mesh(small_box()), full, false);
  const std::string text = read_text(full);
  const fs::path cut = scratch("truncated.msh");
  write_text(cut, text.substr(0, text.find("$Elements") + 40));
  expect_mesh_error(cut, "line ");
}

TEST(MeshRead, TruncatedBinaryMshIsAnError) {
  const fs::path full = scratch("full_binary.msh");
  write_msh(make_box_mesh(small_box()), full, true);
  const std::string text = read_text(full);
  const fs::path cut = scratch("truncated_binary.msh");
  write_text(cut, text.substr(0, text.size() / 2));
  expect_mesh_error(cut, "truncated_binary.msh");
}

TEST(MeshRead, TruncatedVtuIsAnError) {
  const fs::path full = scratch("full.vtu");
  write_vtu(make_box_mesh(small_box()), full);
  const std::string text = read_text(full);
  const fs::path cut = scratch("truncated.vtu");
  write_text(cut, text.substr(0, text.size() / 2));
  expect_mesh_error(cut, "line ");
}

const char* kTwoTetsHeader = "# vtk DataFile Version 4.2\ntest\nASCII\nDATASET UNSTRUCTURED_GRID\n";

TEST(MeshRead, OnlyNonTetCellsIsAnError) {
  const fs::path path = scratch("triangles.vtk");
  write_text(path, std::string(kTwoTetsHeader) +
                       "POINTS 3 double\n0 0 0\n1 0 0\n0 1 0\nCELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n5\n");
  expect_mesh_error(path, "no tetrahedra");
}

TEST(MeshRead, DegenerateTetNamesTheElement) {
  const fs::path path = scratch("degenerate.vtk");
  write_text(path,
             std::string(kTwoTetsHeader) +
                 "POINTS 5 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n2 0 0\nCELLS 2 10\n4 0 1 2 3\n4 0 1 4 1\n"
                 "CELL_TYPES 2\n10\n10\n");
  expect_mesh_error(path, "element 1: degenerate");
}

TEST(MeshRead, InvertedTetNamesTheElement) {
  const fs::path path = scratch("inverted.vtk");
  write_text(path, std::string(kTwoTetsHeader) +
                       "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nCELLS 2 10\n4 0 1 2 3\n4 0 2 1 3\n"
                       "CELL_TYPES 2\n10\n10\n");
  expect_mesh_error(path, "element 1: inverted");
}

TEST(MeshRead, UnreferencedNodeIsNamed) {
  const fs::path path = scratch("unreferenced.vtk");
  write_text(
      path,
      std::string(kTwoTetsHeader) +
          "POINTS 5 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n7 7 7\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n");
  expect_mesh_error(path, "node 4: not referenced");
}

TEST(MeshRead, IndexOutOfRangeNamesTheElement) {
  const fs::path path = scratch("out_of_range.vtk");
  write_text(path, std::string(kTwoTetsHeader) +
                       "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nCELLS 2 10\n4 0 1 2 3\n4 0 1 2 9\n"
                       "CELL_TYPES 2\n10\n10\n");
  expect_mesh_error(path, "element 1: node index 9 out of range");
}

TEST(MeshRead, MshUnknownNodeTagNamesTheLine) {
  const fs::path full = scratch("tags.msh");
  write_msh(make_box_mesh(small_box()), full, false);
  std::string text = read_text(full);
  const std::size_t at = text.rfind("\n", text.find("$EndElements") - 2);
  text.insert(at, " 999999");  // an extra node tag on the last tet line breaks the next token
  const fs::path bad = scratch("bad_tag.msh");
  write_text(bad, text);
  expect_mesh_error(bad, "line ");
}

// Counts and indices from the file never size an allocation or a cast unchecked (the first
// case is the input fuzz/fuzz_mesh.cpp found, which threw std::length_error).
TEST(MeshRead, MshNodeCountBeyondTheFileIsAnError) {
  const fs::path full = scratch("count.msh");
  write_msh(make_box_mesh(small_box()), full, false);
  std::string text = read_text(full);
  const std::size_t nodes = text.find("$Nodes\n");
  const std::size_t line_end = text.find('\n', nodes + 7);
  std::istringstream header(text.substr(nodes + 7, line_end - nodes - 7));
  long long blocks = 0, total = 0;
  header >> blocks >> total;
  text.replace(nodes + 7, line_end - nodes - 7, fmt::format("{} 9223372036854775807 1 {}", blocks, total));
  write_text(full, text);
  expect_mesh_error(full, "the number of nodes 9223372036854775807: expected a count in [0, ");
}

TEST(MeshRead, VtkNegativeOrHugeCountsAreErrors) {
  const fs::path path = scratch("counts.vtk");
  write_text(path, std::string(kTwoTetsHeader) + "POINTS -4 double\n0 0 0\n");
  expect_mesh_error(path, "the number of points -4");
  write_text(path, std::string(kTwoTetsHeader) +
                       "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nCELLS 1 99999999999\n4 0 1 2 3\n");
  expect_mesh_error(path, "the number of integers 99999999999");
}

TEST(MeshRead, VtuIndexBeyondAnIntegerIsAnError) {
  const fs::path path = scratch("huge_index.vtu");
  write_text(path,
             "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" "
             "NumberOfCells=\"1\"><Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" "
             "format=\"ascii\">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points><Cells>"
             "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 1e300</DataArray>"
             "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">4</DataArray>"
             "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray>"
             "</Cells></Piece></UnstructuredGrid></VTKFile>\n");
  expect_mesh_error(path, "huge_index.vtu");
}

TEST(MeshRead, UnknownExtensionIsAnError) {
  expect_mesh_error(scratch("mesh.stl"), "unknown mesh format");
}

}  // namespace
}  // namespace fras::sim
