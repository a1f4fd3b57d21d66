#include "sim/mesh/vtu_reader.hpp"

#include "core/errors.hpp"
#include "sim/mesh/mesh_text.hpp"

#include <fmt/format.h>
#include <zlib.h>
#include <pugixml.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <vector>

namespace fras::sim {
namespace {

using Bytes = std::vector<unsigned char>;

/// deflate's largest compression ratio is 1032:1 (zlib's technical details, "Maximum
/// compression factor"); a block declaring more than that is corrupt, and is not allocated.
constexpr std::uint64_t kZlibMaxRatio = 1032;

/// The 6-bit value of a base64 digit (RFC 4648, section 4: A-Z, a-z, 0-9, '+', '/'), or -1 for
/// any other byte.
int base64_digit(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

/// A byte of the file for an error message: itself if it is printable ASCII, else its hex code.
std::string show_byte(unsigned char c) {
  return c >= 0x20 && c < 0x7f ? fmt::format("'{}'", static_cast<char>(c)) : fmt::format("byte 0x{:02x}", c);
}

/// Decodes base64 (RFC 4648, section 4) into `out`, checking every byte first, since yaml-cpp's
/// YAML::DecodeBase64 indexes its table with a signed char and reads far out of bounds on a byte
/// above 0x7f (found by fuzz_mesh_vtu). The text is groups of four digits, the last two of a group
/// possibly '=' padding, with XML whitespace anywhere; a padded group may be followed by another,
/// since VTK (vtkXMLWriter) encodes a binary array's header and its data, and each appended
/// array, as separate base64 strings written one after the other. Returns what is wrong (the
/// offending byte and its position in `text`) and leaves `out` partial when the text is malformed.
std::optional<std::string> decode_base64_quanta(std::string_view text, Bytes& out) {
  out.reserve(text.size() / 4 * 3);
  std::uint32_t group = 0;  // the digits of the current group, 6 bits each
  int digits = 0;           // digits and padding read of the current group (0-3)
  int padding = 0;          // '=' in the current group
  std::size_t significant = 0;
  for (std::size_t at = 0; at < text.size(); ++at) {
    const auto c = static_cast<unsigned char>(text[at]);
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') continue;
    ++significant;
    if (c == '=') {
      if (digits < 2) {
        return fmt::format(
            "'=' at character {} is padding in place {} of a group of four (expected only "
            "in place 3 or 4)",
            at, digits + 1);
      }
      ++padding;
      group <<= 6;
    } else {
      const int digit = base64_digit(c);
      if (digit < 0) {
        return fmt::format("{} at character {} is not a base64 digit (A-Z, a-z, 0-9, +, /) or '=' padding",
                           show_byte(c), at);
      }
      if (padding > 0)
        return fmt::format("{} at character {} follows '=' padding in its group", show_byte(c), at);
      group = (group << 6) | static_cast<std::uint32_t>(digit);
    }
    if (++digits == 4) {
      const unsigned char bytes[3] = {static_cast<unsigned char>(group >> 16),
                                      static_cast<unsigned char>(group >> 8),
                                      static_cast<unsigned char>(group)};
      out.insert(out.end(), bytes, bytes + 3 - padding);
      group = 0;
      digits = padding = 0;
    }
  }
  if (digits != 0) {
    return fmt::format("{} base64 characters, not a whole number of groups of four (truncated?)",
                       significant);
  }
  return std::nullopt;
}

/// One VTU file: its XML parsed by pugixml, with the appended data (which is raw bytes in the
/// "raw" encoding, not XML) cut out before parsing and kept aside.
class VtuReader {
 public:
  VtuReader(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  TetMesh read() {
    split_appended();
    const pugi::xml_parse_result parsed =
        doc_.load_buffer(xml_.data(), xml_.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!parsed)
      fail(static_cast<std::size_t>(parsed.offset), fmt::format("malformed XML: {}", parsed.description()));
    const pugi::xml_node file = doc_.child("VTKFile");
    if (!file || std::string_view(file.attribute("type").value()) != "UnstructuredGrid") {
      fail(0, "expected a VTKFile of type UnstructuredGrid");
    }
    read_format(file);
    const pugi::xml_node piece = file.child("UnstructuredGrid").child("Piece");
    if (!piece) fail(file, "missing UnstructuredGrid/Piece");
    if (piece.next_sibling("Piece")) fail(piece.next_sibling("Piece"), "several Pieces are not supported");
    return read_piece(piece);
  }

 private:
  [[noreturn]] void fail(std::size_t offset, const std::string& what) const {
    const std::size_t end = std::min(offset, text_.size());
    const auto line = 1 + std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(end), '\n');
    throw InputError(fmt::format("{}: line {}: {}", name_, line, what));
  }
  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& what) const {
    fail(static_cast<std::size_t>(std::max<std::ptrdiff_t>(node.offset_debug(), 0)), what);
  }

  /// Cuts `<AppendedData encoding="…"> _…` out of the text: the XML parser reads the file up to
  /// that tag (closed by us), the data after the '_' marker stays in appended_.
  void split_appended() {
    const std::size_t tag = text_.find("<AppendedData");
    if (tag == std::string_view::npos) {
      xml_ = std::string(text_);
      return;
    }
    const std::size_t tag_end = text_.find('>', tag);
    if (tag_end == std::string_view::npos) fail(tag, "unterminated AppendedData tag");
    const bool empty = text_[tag_end - 1] == '/';
    xml_ = std::string(text_.substr(0, tag_end + 1)) + (empty ? "" : "</AppendedData>") + "</VTKFile>";
    if (empty) return;
    const std::size_t marker = text_.find_first_not_of(" \t\r\n", tag_end + 1);
    if (marker == std::string_view::npos || text_[marker] != '_') {
      fail(tag_end, "AppendedData: expected '_' before the data");
    }
    const std::size_t close = text_.rfind("</AppendedData>");
    const std::size_t end = close != std::string_view::npos && close > marker ? close : text_.size();
    appended_ = text_.substr(marker + 1, end - marker - 1);
    has_appended_ = true;
  }

  void read_format(const pugi::xml_node& file) {
    const std::string_view header = file.attribute("header_type").as_string("UInt32");
    if (header == "UInt64") {
      header_bytes_ = 8;
    } else if (header != "UInt32") {
      fail(file, fmt::format("header_type '{}' not supported (expected UInt32 or UInt64)", header));
    }
    const std::string_view order = file.attribute("byte_order").as_string("LittleEndian");
    if (order == "BigEndian") {
      swap_ = std::endian::native == std::endian::little;
    } else if (order == "LittleEndian") {
      swap_ = std::endian::native == std::endian::big;
    } else {
      fail(file, fmt::format("byte_order '{}' not supported (expected LittleEndian or BigEndian)", order));
    }
    const std::string_view compressor = file.attribute("compressor").as_string();
    if (compressor == "vtkZLibDataCompressor") {
      zlib_ = true;
    } else if (!compressor.empty()) {
      fail(file,
           fmt::format("compressor '{}' not supported (expected vtkZLibDataCompressor or none)", compressor));
    }
    const pugi::xml_node appended = file.child("AppendedData");
    if (appended) {
      const std::string_view encoding = appended.attribute("encoding").as_string();
      if (encoding == "base64") {
        appended_base64_ = true;
      } else if (encoding != "raw") {
        fail(appended,
             fmt::format("AppendedData encoding '{}' not supported (expected raw or base64)", encoding));
      }
    }
  }

  /// Whole-number attribute `key` of `node`, >= 0.
  std::uint64_t count_attribute(const pugi::xml_node& node, const char* key) const {
    const std::string_view value = node.attribute(key).as_string();
    std::uint64_t n = 0;
    const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), n);
    if (value.empty() || error != std::errc() || end != value.data() + value.size()) {
      fail(node, fmt::format("{}: expected {} (a whole number), got '{}'", node.name(), key, value));
    }
    return n;
  }

  std::uint64_t word(std::span<const unsigned char> bytes, std::size_t at) const {
    std::uint64_t value = 0;
    unsigned char buffer[8] = {};
    std::memcpy(buffer, bytes.data() + at, header_bytes_);
    if (swap_) std::reverse(buffer, buffer + header_bytes_);
    if (header_bytes_ == 8) {
      std::memcpy(&value, buffer, 8);
    } else {
      std::uint32_t small = 0;
      std::memcpy(&small, buffer, 4);
      value = small;
    }
    return value;
  }

  /// The data of a binary array after its header: `bytes` holds the header and (at least) the data.
  Bytes unpack(std::span<const unsigned char> bytes, const pugi::xml_node& array,
               const std::string& label) const {
    if (bytes.size() < header_bytes_)
      fail(array, fmt::format("DataArray '{}': shorter than its header", label));
    if (!zlib_) {
      const std::uint64_t length = word(bytes, 0);
      if (length > bytes.size() - header_bytes_) {
        fail(array, fmt::format("DataArray '{}': {} bytes declared, {} present (truncated file?)", label,
                                length, bytes.size() - header_bytes_));
      }
      return Bytes(bytes.begin() + static_cast<std::ptrdiff_t>(header_bytes_),
                   bytes.begin() + static_cast<std::ptrdiff_t>(header_bytes_ + length));
    }
    // vtkZLibDataCompressor: [blocks, block size, last block size, compressed size of each block],
    // then the compressed blocks one after the other.
    const std::uint64_t words = bytes.size() / header_bytes_;
    if (words < 3) fail(array, fmt::format("DataArray '{}': shorter than its compression header", label));
    const std::uint64_t blocks = word(bytes, 0);
    const std::uint64_t block_size = word(bytes, header_bytes_);
    const std::uint64_t last_size = word(bytes, 2 * header_bytes_);
    if (blocks > words - 3)
      fail(array,
           fmt::format("DataArray '{}': {} compressed blocks declared, the data is shorter", label, blocks));
    std::size_t at = static_cast<std::size_t>((3 + blocks) * header_bytes_);
    Bytes out;
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::uint64_t packed = word(bytes, static_cast<std::size_t>((3 + b) * header_bytes_));
      const std::uint64_t size = b + 1 == blocks && last_size != 0 ? last_size : block_size;
      if (packed > bytes.size() - at) {
        fail(array, fmt::format("DataArray '{}': compressed block {} shorter than declared (truncated file?)",
                                label, b));
      }
      if (size > kZlibMaxRatio * packed + 64) {
        fail(array,
             fmt::format("DataArray '{}': block {} declares {} bytes from {} compressed (corrupt header)",
                         label, b, size, packed));
      }
      const std::size_t start = out.size();
      out.resize(start + static_cast<std::size_t>(size));
      uLongf produced = static_cast<uLongf>(size);
      const int status =
          uncompress(out.data() + start, &produced, bytes.data() + at, static_cast<uLong>(packed));
      if (status != Z_OK || produced != size) {
        fail(array, fmt::format("DataArray '{}': block {} does not inflate to {} bytes (zlib: {})", label, b,
                                size, status == Z_OK ? "short" : zError(status)));
      }
      at += static_cast<std::size_t>(packed);
    }
    return out;
  }

  Bytes decode_base64(std::string_view text, const pugi::xml_node& array, const std::string& label) const {
    Bytes bytes;
    if (const std::optional<std::string> wrong = decode_base64_quanta(text, bytes)) {
      fail(array, fmt::format("DataArray '{}': invalid base64 data: {}", label, *wrong));
    }
    return bytes;
  }

  /// The data of a binary (inline or appended) array, without its header, in the file's byte order.
  Bytes binary_data(const pugi::xml_node& array, const std::string& label, std::string_view format) const {
    if (format == "binary") return unpack(decode_base64(array.child_value(), array, label), array, label);
    if (!has_appended_)
      fail(array, fmt::format("DataArray '{}': format appended, but no AppendedData", label));
    const std::uint64_t offset = count_attribute(array, "offset");
    if (offset > appended_.size()) {
      fail(array, fmt::format("DataArray '{}': offset {} beyond the {} bytes of AppendedData", label, offset,
                              appended_.size()));
    }
    const std::string_view rest = appended_.substr(static_cast<std::size_t>(offset));
    if (appended_base64_) return unpack(decode_base64(rest, array, label), array, label);
    return unpack(std::span(reinterpret_cast<const unsigned char*>(rest.data()), rest.size()), array, label);
  }

  /// Converts the elements of `data` (type `type`, the file's byte order) with `emit(value)`.
  template <typename Emit>
  void convert(const Bytes& data, std::string_view type, const pugi::xml_node& array,
               const std::string& label, Emit emit) const {
    const auto each = [&](auto zero) {
      using T = decltype(zero);
      if (data.size() % sizeof(T) != 0) {
        fail(array,
             fmt::format("DataArray '{}': {} bytes is not a whole number of {}", label, data.size(), type));
      }
      for (std::size_t k = 0; k < data.size(); k += sizeof(T)) {
        unsigned char buffer[sizeof(T)];
        std::memcpy(buffer, data.data() + k, sizeof(T));
        if (swap_) std::reverse(buffer, buffer + sizeof(T));
        T value;
        std::memcpy(&value, buffer, sizeof(T));
        emit(value);
      }
    };
    if (type == "Float64") return each(double{});
    if (type == "Float32") return each(float{});
    if (type == "Int64") return each(std::int64_t{});
    if (type == "UInt64") return each(std::uint64_t{});
    if (type == "Int32") return each(std::int32_t{});
    if (type == "UInt32") return each(std::uint32_t{});
    if (type == "Int16") return each(std::int16_t{});
    if (type == "UInt16") return each(std::uint16_t{});
    if (type == "Int8") return each(std::int8_t{});
    if (type == "UInt8") return each(std::uint8_t{});
    fail(array, fmt::format("DataArray '{}': type '{}' not supported", label, type));
  }

  /// The values of a DataArray as T (double or std::int64_t): ascii text, or binary of any VTK
  /// numeric type; integers are read exactly, and an integer array holding fractions is an error.
  template <typename T>
  std::vector<T> values(const pugi::xml_node& array, const std::string& label) const {
    const std::string_view type = array.attribute("type").as_string();
    const std::string_view format = array.attribute("format").as_string();
    std::vector<T> out;
    if (format == "ascii") {
      const std::string_view body = array.child_value();
      std::size_t at = body.find_first_not_of(" \t\r\n");
      while (at != std::string_view::npos) {
        const std::size_t end = std::min(body.find_first_of(" \t\r\n", at), body.size());
        T value{};
        const auto [stop, error] = std::from_chars(body.data() + at, body.data() + end, value);
        if (error != std::errc() || stop != body.data() + end) {
          fail(array, fmt::format("DataArray '{}': '{}' is not {}", label, body.substr(at, end - at),
                                  std::is_integral_v<T> ? "an integer" : "a number"));
        }
        out.push_back(value);
        at = body.find_first_not_of(" \t\r\n", end);
      }
      return out;
    }
    if (format != "binary" && format != "appended") {
      fail(array,
           fmt::format("DataArray '{}': format '{}' not supported (expected ascii, binary or appended)",
                       label, format));
    }
    convert(binary_data(array, label, format), type, array, label, [&](auto value) {
      using V = decltype(value);
      if constexpr (std::is_integral_v<T> && std::is_floating_point_v<V>) {
        fail(array, fmt::format("DataArray '{}': expected an integer type, got {}", label, type));
      } else if constexpr (std::is_integral_v<T> && std::is_same_v<V, std::uint64_t>) {
        if (value > static_cast<std::uint64_t>(INT64_MAX)) {
          fail(array, fmt::format("DataArray '{}': {} is out of range", label, value));
        }
        out.push_back(static_cast<T>(value));
      } else {
        out.push_back(static_cast<T>(value));
      }
    });
    return out;
  }

  pugi::xml_node cell_array(const pugi::xml_node& piece, const char* name) const {
    const pugi::xml_node cells = piece.child("Cells");
    if (!cells) fail(piece, "missing Cells");
    const pugi::xml_node array = cells.find_child_by_attribute("DataArray", "Name", name);
    if (!array) fail(cells, fmt::format("Cells: missing DataArray '{}'", name));
    return array;
  }

  TetMesh read_piece(const pugi::xml_node& piece) {
    const std::uint64_t npoints = count_attribute(piece, "NumberOfPoints");
    const std::uint64_t ncells = count_attribute(piece, "NumberOfCells");
    if (npoints > static_cast<std::uint64_t>(INT_MAX))
      fail(piece, fmt::format("{} points are too many", npoints));
    const pugi::xml_node points_array = piece.child("Points").child("DataArray");
    if (!points_array) fail(piece, "missing Points/DataArray");
    if (points_array.attribute("NumberOfComponents").as_int(1) != 3) {
      fail(points_array, "Points: expected NumberOfComponents=\"3\"");
    }
    const std::vector<double> points = values<double>(points_array, "Points");
    if (points.size() != 3 * npoints) {
      fail(points_array, fmt::format("Points has {} values, expected 3 x {}", points.size(), npoints));
    }
    const pugi::xml_node connectivity_array = cell_array(piece, "connectivity");
    const pugi::xml_node offsets_array = cell_array(piece, "offsets");
    const pugi::xml_node types_array = cell_array(piece, "types");
    const auto connectivity = values<std::int64_t>(connectivity_array, "connectivity");
    const auto offsets = values<std::int64_t>(offsets_array, "offsets");
    const auto types = values<std::int64_t>(types_array, "types");
    if (offsets.size() != ncells || types.size() != ncells) {
      fail(piece, fmt::format("Cells arrays do not hold NumberOfCells = {} entries (offsets {}, types {})",
                              ncells, offsets.size(), types.size()));
    }
    TetMesh mesh;
    mesh.source = name_;
    mesh.rest_mm.resize(static_cast<std::size_t>(npoints));
    for (std::size_t i = 0; i < mesh.rest_mm.size(); ++i) {
      mesh.rest_mm[i] = Vec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
    }
    std::int64_t begin = 0;
    for (std::size_t c = 0; c < ncells; ++c) {
      const std::int64_t end = offsets[c];
      if (end < begin || end > static_cast<std::int64_t>(connectivity.size())) {
        fail(offsets_array,
             fmt::format("cell {}: offset {} outside [{}, {}]", c, end, begin, connectivity.size()));
      }
      if (types[c] == 10) {
        if (end - begin != 4)
          fail(connectivity_array, fmt::format("cell {}: a tetra (type 10) needs 4 nodes", c));
        std::array<int, 4> tet{};
        for (std::size_t k = 0; k < 4; ++k) {
          const std::int64_t node = connectivity[static_cast<std::size_t>(begin) + k];
          if (node < 0 || node >= static_cast<std::int64_t>(npoints)) {
            fail(connectivity_array,
                 fmt::format("cell {}: node index {} out of range [0, {})", c, node, npoints));
          }
          tet[k] = static_cast<int>(node);
        }
        mesh.tets.push_back(tet);
      }
      begin = end;
    }
    if (mesh.tets.empty()) fail(piece, "no tetrahedra (VTK cell type 10) in the mesh");
    assign_surfaces_by_normals(mesh);
    return mesh;
  }

  std::string_view text_;
  std::string name_;
  std::string xml_;
  pugi::xml_document doc_;
  std::string_view appended_;
  bool has_appended_ = false;
  bool appended_base64_ = false;
  std::size_t header_bytes_ = 4;
  bool swap_ = false;
  bool zlib_ = false;
};

}  // namespace

TetMesh parse_vtu(std::string_view text, const std::string& name) {
  return VtuReader(text, name).read();
}

TetMesh read_vtu(const std::filesystem::path& path) {
  return parse_vtu(detail::read_mesh_file(path), path.string());
}

}  // namespace fras::sim
