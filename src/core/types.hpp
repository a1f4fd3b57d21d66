#pragma once
/// Plain data types shared by every module. Frame (docs/architecture.md, "Frames and units"): tissue centred
/// at the origin in x–y, bottom face at z = 0, z up; positions in mm unless a name says otherwise.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>

namespace fras {

/// A 3-vector; in mm in the tissue frame unless the name says otherwise.
using Vec3 = Eigen::Vector3d;

/// The two patient-side manipulators. PSM1 stands on the +y side, PSM2 on the −y side (§III-A).
enum class Arm : std::uint8_t { psm1 = 0, psm2 = 1 };
inline constexpr std::array<Arm, 2> kArms{Arm::psm1, Arm::psm2};

/// ASP and display name of an arm: "psm1" or "psm2".
inline const char* arm_name(Arm arm) {
  return arm == Arm::psm1 ? "psm1" : "psm2";
}
inline int arm_index(Arm arm) {
  return static_cast<int>(arm);
}

/// A block of the N×N grid over the tissue's x–y extent; i along x, j along y, both 1…N.
struct BlockId {
  int i = 0;
  int j = 0;
  friend bool operator==(const BlockId&, const BlockId&) = default;
  friend auto operator<=>(const BlockId&, const BlockId&) = default;
};

/// "b(i,j)", the block's ASP term.
std::string block_term(BlockId block);
/// "(i,j)", the block as a surgeon reads it.
std::string block_label(BlockId block);

}  // namespace fras
