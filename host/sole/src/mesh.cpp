#include "plantar/sole/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "plantar/sole/element.hpp"
#include "plantar/sole/errors.hpp"

namespace plantar::sole {

const char* to_string(MeshErrorKind kind) {
  switch (kind) {
    case MeshErrorKind::kCannotOpen:
      return "cannot open";
    case MeshErrorKind::kParse:
      return "parse error";
    case MeshErrorKind::kUnsupported:
      return "unsupported";
    case MeshErrorKind::kBadIndex:
      return "bad node index";
    case MeshErrorKind::kNonFiniteNode:
      return "non-finite node";
    case MeshErrorKind::kInvertedElement:
      return "inverted element";
    case MeshErrorKind::kDegenerateElement:
      return "degenerate element";
    case MeshErrorKind::kNonManifold:
      return "non-manifold";
    case MeshErrorKind::kNonConforming:
      return "non-conforming";
    case MeshErrorKind::kOpenSurface:
      return "open surface";
    case MeshErrorKind::kUnusedNode:
      return "unused node";
    case MeshErrorKind::kDisconnected:
      return "disconnected";
    case MeshErrorKind::kSurfaceMarking:
      return "surface marking";
  }
  return "?";
}

namespace {

// Outward faces of a positively oriented tetrahedron (0,1,2,3), by local corner index.
constexpr std::array<std::array<int, 3>, 4> kFaces{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

// Local tet10 node on the edge (i, j) of the corners.
int local_midpoint(int i, int j) {
  for (int k = 0; k < 6; ++k) {
    const auto& e = kTet10Edges[static_cast<std::size_t>(k)];
    if ((e[0] == i && e[1] == j) || (e[0] == j && e[1] == i)) {
      return 4 + k;
    }
  }
  return -1;
}

std::string element_label(const TetMesh& mesh, std::size_t e) {
  std::string s = "element " + std::to_string(e);
  if (mesh.line_of(e) != 0) {
    s += " (line " + std::to_string(mesh.line_of(e)) + " of " + mesh.source + ")";
  } else {
    s += " of " + mesh.source;
  }
  return s;
}

[[noreturn]] void fail_element(const TetMesh& mesh, MeshErrorKind kind, std::size_t e,
                               const std::string& what) {
  throw MeshError(kind, element_label(mesh, e) + ": " + what, e, mesh.line_of(e));
}

std::string format(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

struct SortedKey {
  std::array<int, 3> nodes;
  std::size_t element;
  int local;
  bool operator<(const SortedKey& o) const { return nodes < o.nodes; }
};

std::array<int, 3> sorted3(std::array<int, 3> a) {
  std::sort(a.begin(), a.end());
  return a;
}

int corner(const TetMesh& mesh, std::size_t e, int local) {
  return mesh.element(e)[static_cast<std::size_t>(local)];
}

const Eigen::Vector3d& node(const TetMesh& mesh, int n) {
  return mesh.nodes_m[static_cast<std::size_t>(n)];
}

double bounding_box_diagonal(const TetMesh& mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : mesh.nodes_m) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return mesh.nodes_m.empty() ? 0.0 : (hi - lo).norm();
}

void check_indices_and_nodes(const TetMesh& mesh) {
  if (mesh.connectivity.empty() || mesh.connectivity.size() % mesh.element_nodes() != 0) {
    throw MeshError(MeshErrorKind::kParse, mesh.source + ": no elements (or a partial one)");
  }
  for (std::size_t n = 0; n < mesh.nodes_m.size(); ++n) {
    if (!mesh.nodes_m[n].allFinite()) {
      throw MeshError(MeshErrorKind::kNonFiniteNode,
                      mesh.source + ": node " + std::to_string(n) + " has a non-finite coordinate");
    }
  }
  const int count = static_cast<int>(mesh.nodes_m.size());
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const auto nodes = mesh.element(e);
    for (const int n : nodes) {
      if (n < 0 || n >= count) {
        fail_element(
            mesh, MeshErrorKind::kBadIndex, e,
            "node " + std::to_string(n) + " does not exist (" + std::to_string(count) + " nodes)");
      }
    }
    for (std::size_t a = 0; a < nodes.size(); ++a) {
      for (std::size_t b = a + 1; b < nodes.size(); ++b) {
        if (nodes[a] == nodes[b]) {
          fail_element(mesh, MeshErrorKind::kDegenerateElement, e,
                       "uses node " + std::to_string(nodes[a]) + " twice");
        }
      }
    }
  }
}

double element_quality(const TetMesh& mesh, std::size_t e, double volume) {
  double l_max = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      l_max =
          std::max(l_max, (node(mesh, corner(mesh, e, i)) - node(mesh, corner(mesh, e, j))).norm());
    }
  }
  return l_max > 0 ? 6.0 * std::sqrt(2.0) * volume / (l_max * l_max * l_max) : 0.0;
}

// Volume of element e (straight corners) after checking its orientation and shape.
double checked_volume(const TetMesh& mesh, std::size_t e, double& quality) {
  const double v = signed_volume(node(mesh, corner(mesh, e, 0)), node(mesh, corner(mesh, e, 1)),
                                 node(mesh, corner(mesh, e, 2)), node(mesh, corner(mesh, e, 3)));
  quality = element_quality(mesh, e, v);
  if (std::abs(quality) < kDegenerateQuality) {
    fail_element(mesh, MeshErrorKind::kDegenerateElement, e,
                 "(nearly) zero volume " + format(v) + " m^3, quality " + format(quality));
  }
  if (v < 0) {
    fail_element(mesh, MeshErrorKind::kInvertedElement, e,
                 "inverted (signed volume " + format(v) +
                     " m^3): corners must be ordered with "
                     "(1-0, 2-0, 3-0) right-handed");
  }
  if (mesh.order == ElementOrder::kQuadratic) {
    std::vector<Eigen::Vector3d> points{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                        Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
    for (const auto& q : tet_quadrature_degree2()) {
      points.push_back(q.xi);
    }
    for (const auto& xi : points) {
      const double det = jacobian_determinant(mesh, e, xi);
      if (!(det > kDegenerateQuality * 6.0 * v)) {
        fail_element(mesh, MeshErrorKind::kInvertedElement, e,
                     "Jacobian determinant " + format(det) +
                         " <= 0 inside the element (misplaced edge midpoint)");
      }
    }
  }
  return v;
}

void check_conforming_midpoints(const TetMesh& mesh) {
  if (mesh.order != ElementOrder::kQuadratic) {
    return;
  }
  std::vector<SortedKey> edges;
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    for (int k = 0; k < 6; ++k) {
      const auto& ed = kTet10Edges[static_cast<std::size_t>(k)];
      edges.push_back({sorted3({corner(mesh, e, ed[0]), corner(mesh, e, ed[1]), -1}), e, 4 + k});
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t k = 1; k < edges.size(); ++k) {
    if (edges[k].nodes == edges[k - 1].nodes &&
        corner(mesh, edges[k].element, edges[k].local) !=
            corner(mesh, edges[k - 1].element, edges[k - 1].local)) {
      fail_element(mesh, MeshErrorKind::kNonConforming, edges[k].element,
                   "its edge (" + std::to_string(edges[k].nodes[1]) + ", " +
                       std::to_string(edges[k].nodes[2]) + ") has another midpoint node in " +
                       element_label(mesh, edges[k - 1].element));
    }
  }
}

void check_closed(const TetMesh& mesh, const std::vector<BoundaryFace>& faces) {
  std::vector<SortedKey> edges;
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) {
      edges.push_back({sorted3({f.corners[static_cast<std::size_t>(k)],
                                f.corners[static_cast<std::size_t>((k + 1) % 3)], -1}),
                       f.element, 0});
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t k = 0; k < edges.size();) {
    std::size_t run = 1;
    while (k + run < edges.size() && edges[k + run].nodes == edges[k].nodes) {
      ++run;
    }
    if (run != 2) {
      fail_element(mesh, MeshErrorKind::kOpenSurface, edges[k].element,
                   "the boundary edge (" + std::to_string(edges[k].nodes[1]) + ", " +
                       std::to_string(edges[k].nodes[2]) + ") is in " + std::to_string(run) +
                       " boundary faces instead of 2: the boundary is not a closed 2-manifold");
    }
    k += run;
  }
}

int find_root(std::vector<int>& parent, int n) {
  while (parent[static_cast<std::size_t>(n)] != n) {
    parent[static_cast<std::size_t>(n)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(n)])];
    n = parent[static_cast<std::size_t>(n)];
  }
  return n;
}

void check_used_and_connected(const TetMesh& mesh) {
  std::vector<int> parent(mesh.nodes_m.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<bool> used(mesh.nodes_m.size(), false);
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const auto nodes = mesh.element(e);
    for (const int n : nodes) {
      used[static_cast<std::size_t>(n)] = true;
      parent[static_cast<std::size_t>(find_root(parent, n))] = find_root(parent, nodes[0]);
    }
  }
  for (std::size_t n = 0; n < used.size(); ++n) {
    if (!used[n]) {
      throw MeshError(MeshErrorKind::kUnusedNode,
                      mesh.source + ": node " + std::to_string(n) +
                          " belongs to no element (its stiffness would be singular)");
    }
  }
  std::size_t pieces = 0;
  for (std::size_t n = 0; n < parent.size(); ++n) {
    pieces += find_root(parent, static_cast<int>(n)) == static_cast<int>(n) ? 1u : 0u;
  }
  if (pieces != 1) {
    throw MeshError(
        MeshErrorKind::kDisconnected,
        mesh.source + ": the mesh has " + std::to_string(pieces) + " disconnected pieces");
  }
}

void check_marking(const TetMesh& mesh, const std::vector<BoundaryFace>& faces) {
  if (mesh.top_nodes.empty() || mesh.bottom_nodes.empty()) {
    throw MeshError(MeshErrorKind::kSurfaceMarking,
                    mesh.source +
                        ": S_D (glued top) and S_S (contact bottom) must both be "
                        "non-empty; have " +
                        std::to_string(mesh.top_nodes.size()) + " and " +
                        std::to_string(mesh.bottom_nodes.size()) + " nodes");
  }
  std::vector<bool> on_boundary(mesh.nodes_m.size(), false);
  for (const auto& f : faces) {
    for (const int n : f.corners) {
      on_boundary[static_cast<std::size_t>(n)] = true;
    }
    for (const int n : f.midpoints) {
      if (n >= 0) {
        on_boundary[static_cast<std::size_t>(n)] = true;
      }
    }
  }
  for (const auto* set : {&mesh.top_nodes, &mesh.bottom_nodes}) {
    for (std::size_t k = 0; k < set->size(); ++k) {
      const int n = (*set)[k];
      const bool ok = n >= 0 && static_cast<std::size_t>(n) < mesh.nodes_m.size() &&
                      (k == 0 || (*set)[k - 1] < n);
      if (!ok || !on_boundary[static_cast<std::size_t>(n)]) {
        throw MeshError(MeshErrorKind::kSurfaceMarking,
                        mesh.source + ": marked node " + std::to_string(n) +
                            (ok ? " is not on the boundary" : " is out of range or unsorted"));
      }
    }
  }
  std::vector<int> both;
  std::set_intersection(mesh.top_nodes.begin(), mesh.top_nodes.end(), mesh.bottom_nodes.begin(),
                        mesh.bottom_nodes.end(), std::back_inserter(both));
  if (!both.empty()) {
    throw MeshError(MeshErrorKind::kSurfaceMarking,
                    mesh.source + ": node " + std::to_string(both.front()) +
                        " is in both S_D and S_S (they must be disjoint, eq. 2)");
  }
}

}  // namespace

double signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d) {
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

std::vector<BoundaryFace> boundary_faces(const TetMesh& mesh) {
  std::vector<SortedKey> keys;
  keys.reserve(4 * mesh.element_count());
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    for (int f = 0; f < 4; ++f) {
      const auto& lf = kFaces[static_cast<std::size_t>(f)];
      keys.push_back(
          {sorted3({corner(mesh, e, lf[0]), corner(mesh, e, lf[1]), corner(mesh, e, lf[2])}), e,
           f});
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<BoundaryFace> out;
  for (std::size_t k = 0; k < keys.size();) {
    std::size_t run = 1;
    while (k + run < keys.size() && keys[k + run].nodes == keys[k].nodes) {
      ++run;
    }
    if (run > 2) {
      fail_element(mesh, MeshErrorKind::kNonManifold, keys[k].element,
                   "a face is shared by " + std::to_string(run) + " elements");
    }
    if (run == 1) {
      const std::size_t e = keys[k].element;
      const auto& lf = kFaces[static_cast<std::size_t>(keys[k].local)];
      BoundaryFace face{{corner(mesh, e, lf[0]), corner(mesh, e, lf[1]), corner(mesh, e, lf[2])},
                        {-1, -1, -1},
                        e};
      if (mesh.order == ElementOrder::kQuadratic) {
        for (int i = 0; i < 3; ++i) {
          face.midpoints[static_cast<std::size_t>(i)] =
              corner(mesh, e,
                     local_midpoint(lf[static_cast<std::size_t>(i)],
                                    lf[static_cast<std::size_t>((i + 1) % 3)]));
        }
      }
      out.push_back(face);
    }
    k += run;
  }
  return out;
}

MeshSummary validate(const TetMesh& mesh) {
  check_indices_and_nodes(mesh);
  MeshSummary s;
  s.nodes = mesh.nodes_m.size();
  s.elements = mesh.element_count();
  s.min_quality = 1e300;
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    double quality = 0;
    s.volume_m3 += checked_volume(mesh, e, quality);
    s.min_quality = std::min(s.min_quality, quality);
  }
  check_conforming_midpoints(mesh);
  const auto faces = boundary_faces(mesh);
  check_closed(mesh, faces);
  check_used_and_connected(mesh);
  check_marking(mesh, faces);
  s.boundary_faces = faces.size();
  return s;
}

void mark_surfaces_by_height(TetMesh& mesh) {
  const auto faces = boundary_faces(mesh);
  double z_lo = 1e300, z_hi = -1e300;
  for (const auto& p : mesh.nodes_m) {
    z_lo = std::min(z_lo, p.z());
    z_hi = std::max(z_hi, p.z());
  }
  const double tol = 1e-9 * bounding_box_diagonal(mesh);
  std::vector<int> top, bottom;
  for (const auto& f : faces) {
    const Eigen::Vector3d n = (node(mesh, f.corners[1]) - node(mesh, f.corners[0]))
                                  .cross(node(mesh, f.corners[2]) - node(mesh, f.corners[0]));
    const double nz = n.z() / n.norm();
    const auto all_at = [&](double z) {
      return std::all_of(f.corners.begin(), f.corners.end(),
                         [&](int c) { return std::abs(node(mesh, c).z() - z) <= tol; });
    };
    std::vector<int>* target = nullptr;
    if (nz > 1 - 1e-9 && all_at(z_hi)) {
      target = &top;
    }
    if (nz < -1 + 1e-9 && all_at(z_lo)) {
      target = &bottom;
    }
    if (target != nullptr) {
      target->insert(target->end(), f.corners.begin(), f.corners.end());
      for (const int m : f.midpoints) {
        if (m >= 0) {
          target->push_back(m);
        }
      }
    }
  }
  for (auto* set : {&top, &bottom}) {
    std::sort(set->begin(), set->end());
    set->erase(std::unique(set->begin(), set->end()), set->end());
  }
  mesh.top_nodes = std::move(top);
  mesh.bottom_nodes = std::move(bottom);
}

TetMesh to_quadratic(const TetMesh& linear) {
  if (linear.order != ElementOrder::kLinear) {
    throw MeshError(MeshErrorKind::kUnsupported, linear.source + ": already quadratic");
  }
  TetMesh q;
  q.order = ElementOrder::kQuadratic;
  q.nodes_m = linear.nodes_m;
  q.element_lines = linear.element_lines;
  q.source = linear.source;
  std::vector<std::pair<std::pair<int, int>, int>> edge_nodes;  // sorted edge -> midpoint node
  const auto midpoint = [&](int a, int b) {
    const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
    const auto it = std::lower_bound(edge_nodes.begin(), edge_nodes.end(), std::make_pair(key, -1));
    if (it != edge_nodes.end() && it->first == key) {
      return it->second;
    }
    const int n = static_cast<int>(q.nodes_m.size());
    q.nodes_m.emplace_back(0.5 * (node(linear, a) + node(linear, b)));
    edge_nodes.insert(it, {key, n});
    return n;
  };
  for (std::size_t e = 0; e < linear.element_count(); ++e) {
    const auto c = linear.element(e);
    q.connectivity.insert(q.connectivity.end(), c.begin(), c.end());
    for (const auto& ed : kTet10Edges) {
      q.connectivity.push_back(
          midpoint(c[static_cast<std::size_t>(ed[0])], c[static_cast<std::size_t>(ed[1])]));
    }
  }
  // Midpoints of the marked faces' edges join the face's set.
  const auto mark = [&](const std::vector<int>& corners_set) {
    std::vector<int> out = corners_set;
    const auto in = [&](int n) {
      return std::binary_search(corners_set.begin(), corners_set.end(), n);
    };
    for (const auto& f : boundary_faces(linear)) {
      if (in(f.corners[0]) && in(f.corners[1]) && in(f.corners[2])) {
        for (int i = 0; i < 3; ++i) {
          out.push_back(midpoint(f.corners[static_cast<std::size_t>(i)],
                                 f.corners[static_cast<std::size_t>((i + 1) % 3)]));
        }
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  q.top_nodes = mark(linear.top_nodes);
  q.bottom_nodes = mark(linear.bottom_nodes);
  return q;
}

TetMesh make_box_mesh(const BoxMeshSpec& s) {
  const bool sizes_ok = std::isfinite(s.length_m) && std::isfinite(s.width_m) &&
                        std::isfinite(s.thickness_m) && s.length_m > 0 && s.width_m > 0 &&
                        s.thickness_m > 0;
  const bool cells_ok = s.cells_x >= 1 && s.cells_y >= 1 && s.cells_z >= 1 &&
                        static_cast<long long>(s.cells_x) * s.cells_y * s.cells_z <= 2'000'000;
  if (!sizes_ok || !cells_ok) {
    throw MeshError(MeshErrorKind::kUnsupported,
                    "box mesh: sizes must be finite and > 0 and cells 1..2e6 in total");
  }
  TetMesh mesh;
  mesh.source = "box mesh";
  const int nx = s.cells_x + 1, ny = s.cells_y + 1, nz = s.cells_z + 1;
  const auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        mesh.nodes_m.emplace_back(s.length_m * (static_cast<double>(i) / s.cells_x - 0.5),
                                  s.width_m * (static_cast<double>(j) / s.cells_y - 0.5),
                                  s.thickness_m * static_cast<double>(k) / s.cells_z);
      }
    }
  }
  constexpr std::array<std::array<int, 3>, 6> kPermutations{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < s.cells_z; ++k) {
    for (int j = 0; j < s.cells_y; ++j) {
      for (int i = 0; i < s.cells_x; ++i) {
        for (const auto& p : kPermutations) {
          // Path 000 -> e_p0 -> e_p0 + e_p1 -> 111 along the cell's edges.
          std::array<int, 3> step{0, 0, 0};
          std::array<int, 4> tet{};
          tet[0] = id(i, j, k);
          for (int v = 1; v <= 3; ++v) {
            step[static_cast<std::size_t>(p[static_cast<std::size_t>(v - 1)])] = 1;
            tet[static_cast<std::size_t>(v)] = id(i + step[0], j + step[1], k + step[2]);
          }
          if (signed_volume(node(mesh, tet[0]), node(mesh, tet[1]), node(mesh, tet[2]),
                            node(mesh, tet[3])) < 0) {
            std::swap(tet[2], tet[3]);
          }
          mesh.connectivity.insert(mesh.connectivity.end(), tet.begin(), tet.end());
        }
      }
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      mesh.bottom_nodes.push_back(id(i, j, 0));
      mesh.top_nodes.push_back(id(i, j, nz - 1));
    }
  }
  return mesh;
}

namespace {

std::vector<bool> corner_mask(const TetMesh& mesh) {
  std::vector<bool> is_corner(mesh.nodes_m.size(), false);
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    for (int c = 0; c < 4; ++c) {
      is_corner[static_cast<std::size_t>(corner(mesh, e, c))] = true;
    }
  }
  return is_corner;
}

}  // namespace

std::vector<int> contact_nodes(const TetMesh& mesh) {
  const auto is_corner = corner_mask(mesh);
  std::vector<int> out;
  for (const int n : mesh.bottom_nodes) {
    if (is_corner[static_cast<std::size_t>(n)]) {
      out.push_back(n);
    }
  }
  return out;
}

std::vector<BottomMidpoint> bottom_midpoints(const TetMesh& mesh) {
  if (mesh.order == ElementOrder::kLinear) {
    return {};
  }
  std::vector<std::array<int, 2>> ends(mesh.nodes_m.size(), {-1, -1});
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    for (int k = 0; k < 6; ++k) {
      const auto& ed = kTet10Edges[static_cast<std::size_t>(k)];
      ends[static_cast<std::size_t>(corner(mesh, e, 4 + k))] = {corner(mesh, e, ed[0]),
                                                                corner(mesh, e, ed[1])};
    }
  }
  const auto is_corner = corner_mask(mesh);
  std::vector<BottomMidpoint> out;
  for (const int n : mesh.bottom_nodes) {
    if (!is_corner[static_cast<std::size_t>(n)]) {
      out.push_back({n, ends[static_cast<std::size_t>(n)]});
    }
  }
  return out;
}

std::vector<BoundaryFace> bottom_faces(const TetMesh& mesh) {
  std::vector<BoundaryFace> out;
  const auto in = [&](int n) {
    return std::binary_search(mesh.bottom_nodes.begin(), mesh.bottom_nodes.end(), n);
  };
  for (const auto& f : boundary_faces(mesh)) {
    if (in(f.corners[0]) && in(f.corners[1]) && in(f.corners[2])) {
      out.push_back(f);
    }
  }
  return out;
}

}  // namespace plantar::sole
