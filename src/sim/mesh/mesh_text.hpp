#pragma once
/// Internals of the MSH and legacy VTK readers (mesh_io.hpp): the whole file in memory and a
/// cursor over it that reads text tokens (tracking the line, for error messages) and raw binary
/// values (tracking the byte offset).

#include "core/errors.hpp"
#include "sim/mesh/mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <string>

namespace fras::sim::detail {

/// The whole file. @throws InputError "<path>: cannot open the mesh file".
std::string read_mesh_file(const std::filesystem::path& path);

/// Gmsh MSH 4.1, ASCII or binary (msh_reader.cpp); not validated yet (read_mesh does that).
TetMesh read_msh(const std::filesystem::path& path);
/// Legacy VTK, ASCII or BINARY, up to 4.2 and 5.1 cell layouts (vtk_legacy_reader.cpp); not
/// validated yet.
TetMesh read_vtk_legacy(const std::filesystem::path& path);

/// A cursor over a whole file that reads text tokens (tracking the line) and raw binary values.
class Cursor {
 public:
  Cursor(std::string data, std::string name) : data_(std::move(data)), name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: line {}: {}", name_, line_at(pos_), what));
  }
  int line_at(std::size_t pos) const {
    return 1 + static_cast<int>(std::count(
                   data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(std::min(pos, data_.size())),
                   '\n'));
  }
  bool at_end() {
    skip_space();
    return pos_ >= data_.size();
  }
  void skip_space() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
  }
  std::string token(const char* expected) {
    skip_space();
    if (pos_ >= data_.size()) fail(fmt::format("unexpected end of file, expected {}", expected));
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    return data_.substr(start, pos_ - start);
  }
  /// The rest of the current line (without the newline).
  std::string rest_of_line() {
    const std::size_t start = pos_;
    while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
    std::string line = data_.substr(start, pos_ - start);
    if (pos_ < data_.size()) ++pos_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  }
  long long integer(const char* expected) {
    const std::string t = token(expected);
    std::size_t used = 0;
    long long value = 0;
    try {
      value = std::stoll(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty()) fail(fmt::format("expected {} (an integer), got '{}'", expected, t));
    return value;
  }
  double real(const char* expected) {
    const std::string t = token(expected);
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty()) fail(fmt::format("expected {} (a number), got '{}'", expected, t));
    return value;
  }
  void expect(const std::string& word) {
    const std::string t = token(word.c_str());
    if (t != word) fail(fmt::format("expected '{}', got '{}'", word, t));
  }
  template <typename T>
  T binary(bool big_endian = false) {
    if (pos_ + sizeof(T) > data_.size()) {
      throw InputError(fmt::format("{}: byte {}: unexpected end of binary data", name_, pos_));
    }
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    if (big_endian && std::endian::native == std::endian::little) {
      auto* bytes = reinterpret_cast<unsigned char*>(&value);
      std::reverse(bytes, bytes + sizeof(T));
    }
    pos_ += sizeof(T);
    return value;
  }
  bool peek(const std::string& word) const { return data_.compare(pos_, word.size(), word) == 0; }
  void skip_one_newline() {
    if (pos_ < data_.size() && data_[pos_] == '\r') ++pos_;
    if (pos_ < data_.size() && data_[pos_] == '\n') ++pos_;
  }
  /// Moves past the next occurrence of `marker`.
  void skip_past(const std::string& marker) {
    const std::size_t found = data_.find(marker, pos_);
    if (found == std::string::npos) fail(fmt::format("missing '{}'", marker));
    pos_ = found + marker.size();
  }
  const std::string& name() const { return name_; }
  std::size_t pos() const { return pos_; }
  /// Fails unless `count` items of at least `min_bytes` bytes each fit in the rest of the file, so
  /// that a corrupt count never sizes an allocation (found by fuzz/fuzz_mesh.cpp: a node count of
  /// 2⁶³ threw std::length_error).
  std::size_t count_within(long long count, std::size_t min_bytes, const char* what) const {
    const std::size_t left = pos_ < data_.size() ? data_.size() - pos_ : 0;
    if (count < 0 || static_cast<unsigned long long>(count) > left / min_bytes) {
      fail(fmt::format("{} {}: expected a count in [0, {}], what the rest of the file can hold", what, count,
                       left / min_bytes));
    }
    return static_cast<std::size_t>(count);
  }

 private:
  std::string data_;
  std::string name_;
  std::size_t pos_ = 0;
};

}  // namespace fras::sim::detail
