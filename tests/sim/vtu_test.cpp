// The VTU reader (sim/mesh/vtu_reader.hpp): every data layout VTK writes (inline base64, appended raw
// or base64; UInt32 or UInt64 headers; either byte order; uncompressed or zlib) reads back the same
// mesh, and bad input is one InputError naming the file and what is wrong, never a crash.

#include "sim/mesh/vtu_reader.hpp"
#include "test_temp.hpp"

#include "core/errors.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/binary.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace fras::sim {
namespace {

using Bytes = std::vector<unsigned char>;

TetMesh small_mesh() {
  TissueConfig t;
  t.size_mm = {20.0, 30.0, 5.0};
  t.element_mm = 5.0;
  t.layers = 2;
  return make_box_mesh(t);
}

enum class Place { inline_single, inline_split, appended_raw, appended_base64 };

struct Layout {
  const char* name;
  Place place;
  bool header64 = false;
  bool big_endian = false;
  bool zlib = false;
};

/// Writes a VTU the way VTK lays out its binary data (vtkXMLWriter): a header of byte counts, then
/// the data; with zlib, the header [blocks, block size, last block size, compressed sizes] and the
/// blocks compressed one by one. Small blocks, so that the arrays span several.
class VtuWriter {
 public:
  explicit VtuWriter(const Layout& layout) : layout_(layout) {}

  std::string write(const TetMesh& mesh) {
    std::vector<double> points;
    for (const Vec3& p : mesh.rest_mm) points.insert(points.end(), {p.x(), p.y(), p.z()});
    std::vector<std::int64_t> connectivity, offsets;
    std::vector<std::uint8_t> types;
    for (const auto& tet : mesh.tets) {
      connectivity.insert(connectivity.end(), tet.begin(), tet.end());
      offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
      types.push_back(10);
    }
    std::string out =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"";
    out += layout_.big_endian ? "BigEndian" : "LittleEndian";
    out += std::string("\" header_type=\"") + (layout_.header64 ? "UInt64" : "UInt32") + "\"";
    if (layout_.zlib) out += " compressor=\"vtkZLibDataCompressor\"";
    out += ">\n<UnstructuredGrid>\n";
    out += "<Piece NumberOfPoints=\"" + std::to_string(mesh.node_count()) + "\" NumberOfCells=\"" +
           std::to_string(mesh.tet_count()) + "\">\n";
    out += "<Points>\n" + array("Float64", "Points", 3, points) + "</Points>\n<Cells>\n";
    out += array("Int64", "connectivity", 1, connectivity);
    out += array("Int64", "offsets", 1, offsets);
    out += array("UInt8", "types", 1, types);
    out += "</Cells>\n</Piece>\n</UnstructuredGrid>\n";
    if (layout_.place == Place::appended_raw || layout_.place == Place::appended_base64) {
      out += std::string("<AppendedData encoding=\"") +
             (layout_.place == Place::appended_raw ? "raw" : "base64") + "\">\n  _" + appended_ +
             "\n</AppendedData>\n";
    }
    return out + "</VTKFile>\n";
  }

 private:
  template <typename T>
  Bytes bytes_of(const std::vector<T>& values) const {
    Bytes out(values.size() * sizeof(T));
    std::memcpy(out.data(), values.data(), out.size());
    if (layout_.big_endian) {
      for (std::size_t k = 0; k < out.size(); k += sizeof(T)) std::reverse(&out[k], &out[k] + sizeof(T));
    }
    return out;
  }
  Bytes word(std::uint64_t value) const {
    if (layout_.header64) return bytes_of(std::vector<std::uint64_t>{value});
    return bytes_of(std::vector<std::uint32_t>{static_cast<std::uint32_t>(value)});
  }
  static std::string base64(const Bytes& b) { return YAML::EncodeBase64(b.data(), b.size()); }

  template <typename T>
  std::string array(const char* type, const char* name, int components, const std::vector<T>& values) {
    const Bytes data = bytes_of(values);
    Bytes header, body;
    if (!layout_.zlib) {
      header = word(data.size());
      body = data;
    } else {
      constexpr std::size_t kBlock = 256;
      const std::size_t blocks = (data.size() + kBlock - 1) / kBlock;
      header = word(blocks);
      for (const Bytes& w : {word(kBlock), word(data.size() % kBlock)})
        header.insert(header.end(), w.begin(), w.end());
      for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t size = std::min(kBlock, data.size() - b * kBlock);
        Bytes packed(compressBound(static_cast<uLong>(size)));
        uLongf length = static_cast<uLongf>(packed.size());
        EXPECT_EQ(compress(packed.data(), &length, data.data() + b * kBlock, static_cast<uLong>(size)), Z_OK);
        packed.resize(length);
        const Bytes w = word(length);
        header.insert(header.end(), w.begin(), w.end());
        body.insert(body.end(), packed.begin(), packed.end());
      }
    }
    std::string tag = std::string("<DataArray type=\"") + type + "\" Name=\"" + name +
                      "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"";
    Bytes both = header;
    both.insert(both.end(), body.begin(), body.end());
    switch (layout_.place) {
      case Place::inline_single: return tag + "binary\">\n" + base64(both) + "\n</DataArray>\n";
      case Place::inline_split:
        return tag + "binary\">\n" + base64(header) + base64(body) + "\n</DataArray>\n";
      case Place::appended_raw:
        tag += "appended\" offset=\"" + std::to_string(appended_.size()) + "\"/>\n";
        appended_.append(both.begin(), both.end());
        return tag;
      case Place::appended_base64:
        tag += "appended\" offset=\"" + std::to_string(appended_.size()) + "\"/>\n";
        appended_ += base64(header) + base64(body);
        return tag;
    }
    return tag;
  }

  Layout layout_;
  std::string appended_;
};

/// Expects parse_vtu to throw InputError whose message contains every one of `needles`.
void expect_vtu_error(const std::string& text, std::initializer_list<const char*> needles) {
  try {
    parse_vtu(text, "bad.vtu");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("bad.vtu: ", 0), 0u) << message;
    for (const char* needle : needles) EXPECT_NE(message.find(needle), std::string::npos) << message;
  }
}

class VtuLayouts : public ::testing::TestWithParam<Layout> {};

TEST_P(VtuLayouts, ReadBackTheSameMesh) {
  const TetMesh mesh = small_mesh();
  const TetMesh read = parse_vtu(VtuWriter(GetParam()).write(mesh), "layout.vtu");
  ASSERT_EQ(read.node_count(), mesh.node_count());
  EXPECT_EQ(read.tets, mesh.tets);
  for (int i = 0; i < mesh.node_count(); ++i) EXPECT_EQ(read.rest_mm[i], mesh.rest_mm[i]) << "node " << i;
  EXPECT_EQ(read.top_nodes, mesh.top_nodes);
  EXPECT_EQ(read.bottom_nodes, mesh.bottom_nodes);
}

INSTANTIATE_TEST_SUITE_P(
    Vtu, VtuLayouts,
    ::testing::Values(Layout{"inline", Place::inline_single},
                      Layout{"inline_split_uint64", Place::inline_split, true},
                      Layout{"appended_raw", Place::appended_raw},
                      Layout{"appended_raw_uint64_big_endian", Place::appended_raw, true, true},
                      Layout{"appended_base64", Place::appended_base64},
                      Layout{"zlib_inline", Place::inline_split, false, false, true},
                      Layout{"zlib_appended_raw", Place::appended_raw, false, false, true},
                      Layout{"zlib_appended_base64_uint64_big_endian", Place::appended_base64, true, true,
                             true}),
    [](const ::testing::TestParamInfo<Layout>& p) { return std::string(p.param.name); });

TEST(VtuRead, TheWritersAsciiFileReadsBack) {
  const TetMesh mesh = small_mesh();
  const auto path = fras::test::temp_path("fras_vtu_test_ascii.vtu");
  write_vtu(mesh, path);
  EXPECT_EQ(read_vtu(path).tets, mesh.tets);
  std::filesystem::remove(path);
}

TEST(VtuRead, OtherCompressorsAreRejectedByName) {
  std::string text = VtuWriter(Layout{"zlib", Place::appended_raw, false, false, true}).write(small_mesh());
  const std::string zlib = "vtkZLibDataCompressor";
  text.replace(text.find(zlib), zlib.size(), "vtkLZ4DataCompressor");
  expect_vtu_error(text, {"line 2: ", "compressor 'vtkLZ4DataCompressor' not supported"});
}

TEST(VtuRead, MalformedXmlNamesTheLine) {
  std::string text = VtuWriter(Layout{"inline", Place::inline_single}).write(small_mesh());
  text.replace(text.find("<Cells>"), 7, "<Cells");  // line 10; the parser stops on the next tag
  expect_vtu_error(text, {"line 11: malformed XML"});
}

TEST(VtuRead, TruncatedAppendedDataIsAnError) {
  const std::string text = VtuWriter(Layout{"raw", Place::appended_raw}).write(small_mesh());
  const std::size_t data = text.find('_', text.find("<AppendedData")) + 1;
  expect_vtu_error(text.substr(0, data + 100), {"DataArray 'Points'", "declared", "truncated file?"});
  const std::string zipped =
      VtuWriter(Layout{"zlib", Place::appended_raw, false, false, true}).write(small_mesh());
  const std::size_t zipped_data = zipped.find('_', zipped.find("<AppendedData")) + 1;
  expect_vtu_error(zipped.substr(0, zipped_data + 40), {"DataArray 'Points'", "shorter"});
}

TEST(VtuRead, CorruptCompressedBlockIsAnError) {
  std::string text = VtuWriter(Layout{"zlib", Place::appended_raw, false, false, true}).write(small_mesh());
  // Points: 105 nodes x 24 bytes = 10 blocks of 256 bytes (header 13 words); spoil the first block.
  const std::size_t data = text.find('_', text.find("<AppendedData")) + 1;
  for (std::size_t k = 0; k < 8; ++k) text[data + 13 * 4 + k] = 'x';
  expect_vtu_error(text, {"DataArray 'Points'", "block 0 does not inflate"});
}

TEST(VtuRead, InvalidBase64IsAnError) {
  std::string text = VtuWriter(Layout{"inline", Place::inline_single}).write(small_mesh());
  const std::size_t at = text.find('\n', text.find("Name=\"offsets\"")) + 5;
  text[at] = '*';
  expect_vtu_error(text, {"DataArray 'offsets': invalid base64"});
}

/// The input fuzz_mesh_vtu found: bytes above 0x7f in a base64 array made yaml-cpp's
/// YAML::DecodeBase64 read far outside its table (a crash); now it is one InputError naming the
/// file, the line and the DataArray.
TEST(VtuRead, FuzzFoundNonAsciiBase64IsAnInputError) {
  const std::string path = FRAS_SOURCE_DIR "/tests/sim/data/fuzz_vtu_base64_non_ascii.vtu";
  try {
    read_mesh(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), (path + ": line 9: DataArray 'connectivity': invalid base64 data: byte 0xc0 at "
                                   "character 417 is not a base64 digit (A-Z, a-z, 0-9, +, /) or '=' padding")
                               .c_str());
  }
}

/// Each way base64 can be malformed (a byte outside the alphabet, misplaced padding, a digit
/// after padding, an incomplete group), inline and appended, is an InputError naming the array.
TEST(VtuRead, MalformedBase64NamesTheArrayAndTheByte) {
  const std::string text = VtuWriter(Layout{"inline", Place::inline_single}).write(small_mesh());
  const std::size_t data = text.find('\n', text.find("Name=\"offsets\"")) + 1;
  const auto spoiled = [&](std::size_t at, const std::string& with) {
    std::string damaged = text;
    damaged.replace(data + at, with.size(), with);
    return damaged;
  };
  expect_vtu_error(spoiled(5, "\xbe"), {"line 14: DataArray 'offsets'", "byte 0xbe at character 6 is not"});
  expect_vtu_error(spoiled(4, "*"), {"DataArray 'offsets'", "'*' at character 5 is not a base64 digit"});
  expect_vtu_error(spoiled(5, "="), {"'=' at character 6 is padding in place 2 of a group of four"});
  expect_vtu_error(spoiled(6, "=A"), {"'A' at character 8 follows '=' padding in its group"});
  std::string extra = text;  // one digit more after the last whole group
  extra.insert(extra.find("\n</DataArray>", data), "A");
  expect_vtu_error(extra, {"DataArray 'offsets'", "not a whole number of groups of four (truncated?)"});
  std::string appended = VtuWriter(Layout{"base64", Place::appended_base64}).write(small_mesh());
  appended[appended.find('_', appended.find("<AppendedData")) + 9] = '\x80';
  expect_vtu_error(appended, {"DataArray 'Points'", "byte 0x80 at character 8"});
}

TEST(VtuRead, NodeIndexOutOfRangeNamesTheCell) {
  const TetMesh mesh = small_mesh();
  TetMesh bad = mesh;
  bad.tets[3][2] = mesh.node_count() + 7;
  expect_vtu_error(VtuWriter(Layout{"raw", Place::appended_raw}).write(bad),
                   {"cell 3: node index 112 out of range"});
}

TEST(VtuRead, NoPieceIsAnError) {
  expect_vtu_error("<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>",
                   {"missing UnstructuredGrid/Piece"});
  expect_vtu_error("<VTKFile type=\"PolyData\"/>", {"line 1: expected a VTKFile of type UnstructuredGrid"});
}

/// Every prefix of a compressed appended file, and every byte of it changed, gives a mesh or one
/// InputError: never another exception (nor, under the sanitizers, a memory error).
TEST(VtuRead, DamagedFilesAreInputErrorsNeverCrashes) {
  TissueConfig t;
  t.size_mm = {10.0, 10.0, 5.0};
  t.element_mm = 5.0;
  t.layers = 1;
  for (const Layout& layout : {Layout{"zlib", Place::appended_raw, true, false, true},
                               Layout{"base64", Place::appended_base64, false, true, false}}) {
    const std::string text = VtuWriter(layout).write(make_box_mesh(t));
    const auto outcome = [](const std::string& damaged) {
      try {
        parse_vtu(damaged, "damaged.vtu");
      } catch (const InputError&) {
      }
    };
    for (std::size_t n = 0; n < text.size(); n += 7) ASSERT_NO_THROW(outcome(text.substr(0, n))) << n;
    for (std::size_t k = 0; k < text.size(); k += 3) {
      std::string damaged = text;
      damaged[k] = static_cast<char>(damaged[k] ^ 0x5A);
      ASSERT_NO_THROW(outcome(damaged)) << k;
    }
  }
}

}  // namespace
}  // namespace fras::sim
