// Mesh: box mesher, quadratic conversion, gmsh / TetGen readers, validation errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/mesh.hpp"
#include "plantar/sole/mesh_io.hpp"

namespace {

using namespace plantar::sole;

const std::string kData = PLANTAR_SOLE_TEST_DATA;

MeshError error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const MeshError& e) {
    return e;
  }
  ADD_FAILURE() << "no MeshError thrown";
  return MeshError(MeshErrorKind::kParse, "none");
}

void expect_kind(const std::function<void()>& f, MeshErrorKind kind) {
  const MeshError e = error_of(f);
  EXPECT_EQ(e.kind(), kind) << e.what();
}

std::string temp_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("plantar_sole_" + name);
  std::ofstream(path) << text;
  return path.string();
}

// Euler characteristic of a triangulated ball: V - E + F - T = 1.
std::size_t edge_count_of_ball(const TetMesh& m, std::size_t boundary_faces) {
  const std::size_t t = m.element_count();
  const std::size_t faces = (4 * t + boundary_faces) / 2;
  return m.nodes_m.size() + faces - t - 1;
}

TEST(BoxMesh, DefaultSoleHasTheSeedsSizeAndExactVolume) {
  const TetMesh m = make_box_mesh({});
  EXPECT_EQ(m.element_count(), 12u * 7u * 3u * 6u);  // 1512, the seed meshes 1494
  EXPECT_EQ(m.nodes_m.size(), 13u * 8u * 4u);
  const MeshSummary s = validate(m);
  EXPECT_NEAR(s.volume_m3, 0.20 * 0.10 * 0.02, 1e-13 * 4e-4);  // round-off of 1512 terms
  EXPECT_GT(s.min_quality, 0.1);
  EXPECT_EQ(m.top_nodes.size(), 13u * 8u);
  EXPECT_EQ(m.bottom_nodes.size(), 13u * 8u);
  for (const int n : m.top_nodes) {
    EXPECT_DOUBLE_EQ(m.nodes_m[n].z(), 0.02);
  }
  for (const int n : m.bottom_nodes) {
    EXPECT_DOUBLE_EQ(m.nodes_m[n].z(), 0.0);
  }
  // Boundary of a 12 x 7 x 3 box: 2 triangles per cell face.
  EXPECT_EQ(s.boundary_faces, 2u * 2u * (12u * 7u + 12u * 3u + 7u * 3u));
}

TEST(BoxMesh, MarkingByHeightFindsTheSameSurfaces) {
  TetMesh m = make_box_mesh({0.2, 0.1, 0.02, 5, 3, 2});
  const auto top = m.top_nodes;
  const auto bottom = m.bottom_nodes;
  mark_surfaces_by_height(m);
  EXPECT_EQ(m.top_nodes, top);
  EXPECT_EQ(m.bottom_nodes, bottom);
}

TEST(BoxMesh, RejectsBadSizes) {
  expect_kind([] { make_box_mesh({0.2, -0.1, 0.02, 5, 3, 2}); }, MeshErrorKind::kUnsupported);
  expect_kind([] { make_box_mesh({0.2, 0.1, 0.02, 0, 3, 2}); }, MeshErrorKind::kUnsupported);
}

TEST(QuadraticMesh, AddsOneNodePerEdgeAndKeepsVolume) {
  const TetMesh lin = make_box_mesh({});
  const std::size_t edges = edge_count_of_ball(lin, validate(lin).boundary_faces);
  const TetMesh q = to_quadratic(lin);
  EXPECT_EQ(q.nodes_m.size(), lin.nodes_m.size() + edges);
  const MeshSummary s = validate(q);
  EXPECT_NEAR(s.volume_m3, 0.20 * 0.10 * 0.02, 1e-13 * 4e-4);  // round-off of 1512 terms
  EXPECT_EQ(q.bottom_nodes.size(), 25u * 15u);
  EXPECT_EQ(q.top_nodes.size(), 25u * 15u);
  EXPECT_EQ(contact_nodes(q).size(), 13u * 8u);
  const auto mids = bottom_midpoints(q);
  EXPECT_EQ(mids.size(), 25u * 15u - 13u * 8u);
  for (const auto& m : mids) {
    const Eigen::Vector3d expected = 0.5 * (q.nodes_m[m.corners[0]] + q.nodes_m[m.corners[1]]);
    EXPECT_LT((q.nodes_m[m.node] - expected).norm(), 1e-15);
    EXPECT_EQ(q.nodes_m[m.corners[0]].z(), 0.0);
  }
}

// ---- readers ---------------------------------------------------------------------------------

void expect_block(const TetMesh& m, ElementOrder order) {
  EXPECT_EQ(m.order, order);
  EXPECT_EQ(m.element_count(), 12u);
  const MeshSummary s = validate(m);
  EXPECT_NEAR(s.volume_m3, 0.04 * 0.02 * 0.02, 1e-18);
  const std::size_t plane_nodes = order == ElementOrder::kLinear ? 6u : 15u;
  ASSERT_EQ(m.top_nodes.size(), plane_nodes);
  ASSERT_EQ(m.bottom_nodes.size(), plane_nodes);
  for (const int n : m.top_nodes) {
    EXPECT_DOUBLE_EQ(m.nodes_m[n].z(), 0.02);
  }
  for (const int n : m.bottom_nodes) {
    EXPECT_DOUBLE_EQ(m.nodes_m[n].z(), 0.0);
  }
}

TEST(GmshReader, Version22WithPhysicalGroups) {
  const TetMesh m = read_gmsh(kData + "/block_tet4_v22.msh");
  expect_block(m, ElementOrder::kLinear);
  // Element lines: $Elements on line 25, the count, 8 marked triangles, then the tets.
  EXPECT_EQ(m.line_of(0), 27u + 8u);
}

TEST(GmshReader, Version41WithEntitiesAndPhysicalGroups) {
  const TetMesh a = read_gmsh(kData + "/block_tet4_v41.msh");
  const TetMesh b = read_gmsh(kData + "/block_tet4_v22.msh");
  expect_block(a, ElementOrder::kLinear);
  EXPECT_EQ(a.connectivity, b.connectivity);
  EXPECT_EQ(a.top_nodes, b.top_nodes);
  EXPECT_EQ(a.bottom_nodes, b.bottom_nodes);
  for (std::size_t n = 0; n < a.nodes_m.size(); ++n) {
    EXPECT_EQ(a.nodes_m[n], b.nodes_m[n]);
  }
}

TEST(GmshReader, QuadraticTet10MarkedByHeight) {
  const TetMesh m = read_gmsh(kData + "/block_tet10_v22.msh");
  expect_block(m, ElementOrder::kQuadratic);
  EXPECT_EQ(contact_nodes(m).size(), 6u);
}

TEST(TetgenReader, OneBasedNodeAndEleFiles) {
  const TetMesh m = read_mesh(kData + "/block_tet4.ele");
  expect_block(m, ElementOrder::kLinear);
  const TetMesh g = read_gmsh(kData + "/block_tet4_v22.msh");
  EXPECT_EQ(m.connectivity, g.connectivity);
  EXPECT_EQ(m.line_of(3), 5u);
}

TEST(Readers, ErrorsNameTheFileAndLine) {
  const MeshError garbled = error_of([] { read_gmsh(kData + "/garbled_v22.msh"); });
  EXPECT_EQ(garbled.kind(), MeshErrorKind::kParse);
  EXPECT_EQ(garbled.line(), 13u);
  EXPECT_NE(std::string(garbled.what()).find("garbled_v22.msh:13"), std::string::npos);
  const MeshError bad = error_of([] { read_gmsh(kData + "/bad_index_v22.msh"); });
  EXPECT_EQ(bad.kind(), MeshErrorKind::kBadIndex);
  EXPECT_EQ(bad.line(), 46u);
  expect_kind([] { read_gmsh(kData + "/does_not_exist.msh"); }, MeshErrorKind::kCannotOpen);
  expect_kind([] { read_mesh(kData + "/make_meshes.py"); }, MeshErrorKind::kUnsupported);
  const std::string binary = temp_file("binary.msh", "$MeshFormat\n2.2 1 8\n$EndMeshFormat\n");
  expect_kind([&] { read_gmsh(binary); }, MeshErrorKind::kUnsupported);
  const std::string v3 = temp_file("v3.msh", "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n");
  expect_kind([&] { read_gmsh(v3); }, MeshErrorKind::kUnsupported);
  const std::string truncated = temp_file("truncated.msh", "$MeshFormat\n2.2 0 8\n");
  expect_kind([&] { read_gmsh(truncated); }, MeshErrorKind::kParse);
  const std::string node = temp_file("o2.node", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
  const std::string ele = temp_file("o2.ele", "1 10 0\n0 0 1 2 3 4 5 6 7 8 9\n");
  expect_kind([&] { read_tetgen(node, ele); }, MeshErrorKind::kUnsupported);
}

// Fuzzing findings (tests/fuzz, docs/fuzzing.md): the readers from memory streams.
TEST(Readers, TetgenIndexAtTheLimitsOfLongLongIsABadIndex) {
  // LLONG_MIN minus the first index overflowed (UBSan) before the range check.
  for (const char* index : {"-9223372036854775808", "9223372036854775807", "0", "5"}) {
    std::istringstream node("4 3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n");
    std::istringstream ele(std::string("1 4\n1 ") + index + " 2 3 4\n");
    const MeshError e = error_of([&] { read_tetgen(node, "a.node", ele, "a.ele"); });
    EXPECT_EQ(e.kind(), MeshErrorKind::kBadIndex) << index << ": " << e.what();
    EXPECT_EQ(e.line(), 2u);
  }
  std::istringstream node("4 3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n");
  std::istringstream ele("1 4\n1 1 2 3 4\n");
  const TetMesh m = read_tetgen(node, "a.node", ele, "a.ele");
  EXPECT_EQ(m.connectivity, (std::vector<int>{0, 1, 2, 3}));
}

TEST(Validation, InvertedElementFromAFileNamesElementAndLine) {
  const TetMesh m = read_gmsh(kData + "/inverted_tet4_v22.msh");
  const MeshError e = error_of([&] { validate(m); });
  EXPECT_EQ(e.kind(), MeshErrorKind::kInvertedElement);
  EXPECT_EQ(e.element(), 5u);
  EXPECT_EQ(e.line(), 26u);
  EXPECT_NE(std::string(e.what()).find("element 5 (line 26 of"), std::string::npos) << e.what();
}

TEST(Validation, EdgeSharedByTwoSeparateTetsIsNotAClosedManifold) {
  const TetMesh m = read_gmsh(kData + "/bowtie_tet4_v22.msh");
  expect_kind([&] { validate(m); }, MeshErrorKind::kOpenSurface);
}

TetMesh small_box() {
  return make_box_mesh({0.04, 0.02, 0.02, 2, 1, 1});
}

TEST(Validation, GeometricAndTopologicalDefects) {
  {
    TetMesh m = small_box();
    m.nodes_m[3].x() = std::nan("");
    expect_kind([&] { validate(m); }, MeshErrorKind::kNonFiniteNode);
  }
  {
    TetMesh m = small_box();  // a corner used twice
    m.connectivity[1] = m.connectivity[0];
    expect_kind([&] { validate(m); }, MeshErrorKind::kDegenerateElement);
  }
  {
    TetMesh flat = small_box();  // a corner moved into the plane of the element's others
    const auto c = flat.element(0);
    flat.nodes_m.emplace_back((flat.nodes_m[c[0]] + flat.nodes_m[c[1]] + flat.nodes_m[c[2]]) / 3.0);
    flat.connectivity[3] = static_cast<int>(flat.nodes_m.size()) - 1;
    expect_kind([&] { validate(flat); }, MeshErrorKind::kDegenerateElement);
  }
  {
    TetMesh m = small_box();
    m.connectivity[5] = 99;
    expect_kind([&] { validate(m); }, MeshErrorKind::kBadIndex);
  }
  {
    TetMesh m = small_box();
    m.nodes_m.emplace_back(1.0, 1.0, 1.0);
    expect_kind([&] { validate(m); }, MeshErrorKind::kUnusedNode);
  }
  {
    TetMesh m = small_box();  // a copy shifted away: two pieces
    const TetMesh copy = m;
    const int offset = static_cast<int>(m.nodes_m.size());
    for (const auto& p : copy.nodes_m) {
      m.nodes_m.emplace_back(p + Eigen::Vector3d(1, 0, 0));
    }
    for (const int n : copy.connectivity) {
      m.connectivity.push_back(n + offset);
    }
    expect_kind([&] { validate(m); }, MeshErrorKind::kDisconnected);
  }
  {
    TetMesh m;  // one face shared by three tetrahedra
    m.nodes_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.2, 0.2, -1}, {0.3, 0.1, -2}};
    m.connectivity = {0, 1, 2, 3, 0, 2, 1, 4, 0, 2, 1, 5};
    expect_kind([&] { validate(m); }, MeshErrorKind::kNonManifold);
  }
}

TEST(Validation, SurfaceMarking) {
  {
    TetMesh m = small_box();
    m.top_nodes.clear();
    expect_kind([&] { validate(m); }, MeshErrorKind::kSurfaceMarking);
  }
  {
    TetMesh m = small_box();
    m.top_nodes.push_back(m.bottom_nodes.back() + 100);
    expect_kind([&] { validate(m); }, MeshErrorKind::kSurfaceMarking);
  }
  {
    TetMesh m = make_box_mesh({0.04, 0.02, 0.02, 2, 1, 1});
    m.top_nodes.insert(m.top_nodes.begin(), m.bottom_nodes.front());
    expect_kind([&] { validate(m); }, MeshErrorKind::kSurfaceMarking);
  }
  {
    TetMesh m = make_box_mesh({0.03, 0.03, 0.03, 3, 3, 3});  // node (1, 1, 1) is interior
    m.top_nodes.insert(m.top_nodes.begin(), 1 + 4 * (1 + 4 * 1));
    expect_kind([&] { validate(m); }, MeshErrorKind::kSurfaceMarking);
  }
}

TEST(Validation, QuadraticDefects) {
  {
    TetMesh q = to_quadratic(small_box());  // midpoint pulled past the opposite corner
    const auto e = q.element(0);
    q.nodes_m[e[4]] = q.nodes_m[e[1]] + 0.9 * (q.nodes_m[e[1]] - q.nodes_m[e[0]]);
    expect_kind([&] { validate(q); }, MeshErrorKind::kInvertedElement);
  }
  {
    TetMesh q = to_quadratic(small_box());  // element 1 gets its own midpoint on a shared edge
    const auto e0 = q.element(0);
    const std::set<int> corners0(e0.begin(), e0.begin() + 4);
    for (std::size_t e = 1; e < q.element_count(); ++e) {
      const auto c = q.element(e);
      for (int k = 0; k < 6; ++k) {
        const int a = c[kTet10Edges[k][0]], b = c[kTet10Edges[k][1]];
        if (corners0.count(a) != 0 && corners0.count(b) != 0) {
          q.nodes_m.push_back(q.nodes_m[c[4 + k]]);
          q.connectivity[e * 10 + 4 + k] = static_cast<int>(q.nodes_m.size()) - 1;
          expect_kind([&] { validate(q); }, MeshErrorKind::kNonConforming);
          return;
        }
      }
    }
    ADD_FAILURE() << "no shared edge found";
  }
}

}  // namespace
