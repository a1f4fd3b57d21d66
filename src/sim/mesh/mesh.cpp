#include "sim/mesh/mesh.hpp"

#include "core/errors.hpp"

#include <Eigen/Geometry>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace fras::sim {

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

RestBounds rest_bounds(const TetMesh& mesh) {
  RestBounds box;
  if (mesh.rest_mm.empty()) return box;
  box.low_mm = box.high_mm = mesh.rest_mm.front();
  for (const auto& p : mesh.rest_mm) {
    box.low_mm = box.low_mm.cwiseMin(p);
    box.high_mm = box.high_mm.cwiseMax(p);
  }
  return box;
}

TetMesh make_box_mesh(const TissueConfig& tissue) {
  for (int axis = 0; axis < 3; ++axis) {
    if (!(tissue.size_mm[axis] > 0.0)) {
      throw InputError(
          fmt::format("tissue.size_mm[{}]: expected a positive size, got {}", axis, tissue.size_mm[axis]));
    }
  }
  if (!(tissue.element_mm > 0.0)) {
    throw InputError(fmt::format("tissue.element_mm: expected a positive size, got {}", tissue.element_mm));
  }
  if (tissue.layers < 1) {
    throw InputError(fmt::format("tissue.layers: expected at least 1, got {}", tissue.layers));
  }
  const int nx = std::max(1, static_cast<int>(std::lround(tissue.size_mm[0] / tissue.element_mm)));
  const int ny = std::max(1, static_cast<int>(std::lround(tissue.size_mm[1] / tissue.element_mm)));
  const int nz = tissue.layers;
  const double hx = tissue.size_mm[0] / nx, hy = tissue.size_mm[1] / ny, hz = tissue.size_mm[2] / nz;
  const auto node = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };

  TetMesh mesh;
  mesh.source = "box";
  mesh.rest_mm.resize(static_cast<std::size_t>((nx + 1) * (ny + 1) * (nz + 1)));
  for (int k = 0; k <= nz; ++k) {
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        mesh.rest_mm[static_cast<std::size_t>(node(i, j, k))] =
            Vec3(-0.5 * tissue.size_mm[0] + i * hx, -0.5 * tissue.size_mm[1] + j * hy, k * hz);
        if (k == 0) mesh.bottom_nodes.push_back(node(i, j, k));
        if (k == nz) mesh.top_nodes.push_back(node(i, j, k));
      }
    }
  }
  // Kuhn subdivision: the 6 paths from corner 0 to corner 7 along the three axes in every
  // order. Corner c of a cell has offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
  static constexpr std::array<std::array<int, 3>, 6> kAxisOrders{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  mesh.tets.reserve(static_cast<std::size_t>(6 * nx * ny * nz));
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const auto corner = [&](int c) { return node(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)); };
        for (const auto& order : kAxisOrders) {
          const int c1 = 1 << order[0];
          const int c2 = c1 | (1 << order[1]);
          std::array<int, 4> tet{corner(0), corner(c1), corner(c2), corner(7)};
          const auto p = [&](int a) {
            return mesh.rest_mm[static_cast<std::size_t>(tet[static_cast<std::size_t>(a)])];
          };
          if (signed_volume(p(0), p(1), p(2), p(3)) < 0.0) std::swap(tet[2], tet[3]);
          mesh.tets.push_back(tet);
        }
      }
    }
  }
  return mesh;
}

void validate_mesh(const TetMesh& mesh) {
  const int n = mesh.node_count();
  if (n == 0) throw InputError(fmt::format("{}: the mesh has no nodes", mesh.source));
  if (mesh.tets.empty()) throw InputError(fmt::format("{}: the mesh has no tetrahedra", mesh.source));
  for (int i = 0; i < n; ++i) {
    if (!mesh.rest_mm[static_cast<std::size_t>(i)].allFinite()) {
      throw InputError(fmt::format("{}: node {}: coordinates are not finite", mesh.source, i));
    }
  }
  std::vector<char> referenced(static_cast<std::size_t>(n), 0);
  double total = 0.0;
  std::vector<double> volumes(mesh.tets.size());
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) {
    const auto& tet = mesh.tets[e];
    for (int v : tet) {
      if (v < 0 || v >= n) {
        throw InputError(
            fmt::format("{}: element {}: node index {} out of range [0, {})", mesh.source, e, v, n));
      }
      referenced[static_cast<std::size_t>(v)] = 1;
    }
    const auto p = [&](int a) {
      return mesh.rest_mm[static_cast<std::size_t>(tet[static_cast<std::size_t>(a)])];
    };
    volumes[e] = signed_volume(p(0), p(1), p(2), p(3));
    total += std::abs(volumes[e]);
  }
  const double mean = total / static_cast<double>(mesh.tets.size());
  for (std::size_t e = 0; e < mesh.tets.size(); ++e) {
    if (std::abs(volumes[e]) <= 1e-9 * mean) {
      throw InputError(fmt::format("{}: element {}: degenerate tetrahedron (volume {:.3g} mm^3)", mesh.source,
                                   e, volumes[e]));
    }
    if (volumes[e] < 0.0) {
      throw InputError(fmt::format("{}: element {}: inverted tetrahedron (volume {:.3g} mm^3)", mesh.source,
                                   e, volumes[e]));
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!referenced[static_cast<std::size_t>(i)]) {
      throw InputError(fmt::format("{}: node {}: not referenced by any tetrahedron", mesh.source, i));
    }
  }
  for (const auto* set : {&mesh.top_nodes, &mesh.bottom_nodes}) {
    for (int v : *set) {
      if (v < 0 || v >= n) {
        throw InputError(fmt::format("{}: surface node index {} out of range [0, {})", mesh.source, v, n));
      }
    }
  }
}

void assign_surfaces_by_normals(TetMesh& mesh) {
  // The faces are read through the element indices: check them (and the geometry) first, so that
  // a bad file gets its error line instead of an out-of-range read.
  validate_mesh(mesh);
  // Faces opposite each vertex, ordered so that the normal points away from that vertex.
  static constexpr std::array<std::array<int, 3>, 4> kFaces{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 3>>> faces;  // sorted → (count, oriented)
  for (const auto& tet : mesh.tets) {
    for (const auto& f : kFaces) {
      std::array<int, 3> oriented{tet[static_cast<std::size_t>(f[0])], tet[static_cast<std::size_t>(f[1])],
                                  tet[static_cast<std::size_t>(f[2])]};
      std::array<int, 3> key = oriented;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = faces.try_emplace(key, 0, oriented);
      ++it->second.first;
    }
  }
  std::vector<char> top(mesh.rest_mm.size(), 0), bottom(mesh.rest_mm.size(), 0);
  for (const auto& [key, value] : faces) {
    if (value.first != 1) continue;
    const auto& f = value.second;
    const Vec3& a = mesh.rest_mm[static_cast<std::size_t>(f[0])];
    const Vec3 normal = (mesh.rest_mm[static_cast<std::size_t>(f[1])] - a)
                            .cross(mesh.rest_mm[static_cast<std::size_t>(f[2])] - a);
    const double length = normal.norm();
    if (length <= 0.0) continue;
    const double nz = normal.z() / length;
    for (int v : f) {
      if (nz > 0.7) top[static_cast<std::size_t>(v)] = 1;
      if (nz < -0.7) bottom[static_cast<std::size_t>(v)] = 1;
    }
  }
  mesh.top_nodes.clear();
  mesh.bottom_nodes.clear();
  for (std::size_t i = 0; i < mesh.rest_mm.size(); ++i) {
    if (top[i]) mesh.top_nodes.push_back(static_cast<int>(i));
    if (bottom[i]) mesh.bottom_nodes.push_back(static_cast<int>(i));
  }
}

}  // namespace fras::sim
