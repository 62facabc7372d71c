#include "plantar/sole/mesh_io.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "plantar/sole/errors.hpp"

namespace plantar::sole {
namespace {

// Reads a text stream line by line, keeping the line number for messages; `path` names the
// stream in them.
class LineReader {
 public:
  LineReader(std::istream& in, const std::string& path) : path_(path), in_(in) {}

  // Next line with content (after stripping `comment` and whitespace); false at the end.
  bool next(std::vector<std::string_view>& tokens, char comment = '\0') {
    while (std::getline(in_, line_)) {
      ++number_;
      if (comment != '\0') {
        line_ = line_.substr(0, line_.find(comment));
      }
      tokens = split(line_);
      if (!tokens.empty()) {
        return true;
      }
    }
    return false;
  }

  std::vector<std::string_view> expect(char comment = '\0') {
    std::vector<std::string_view> tokens;
    if (!next(tokens, comment)) {
      fail("unexpected end of file");
    }
    return tokens;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw MeshError(MeshErrorKind::kParse, path_ + ":" + std::to_string(number_) + ": " + what,
                    MeshError::kNone, number_);
  }
  [[noreturn]] void unsupported(const std::string& what) const {
    throw MeshError(MeshErrorKind::kUnsupported,
                    path_ + ":" + std::to_string(number_) + ": " + what, MeshError::kNone, number_);
  }

  double number(std::string_view token) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || end != token.data() + token.size()) {
      fail("'" + std::string(token) + "' is not a number");
    }
    return v;
  }

  long long integer(std::string_view token) const {
    long long v = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || end != token.data() + token.size()) {
      fail("'" + std::string(token) + "' is not an integer");
    }
    return v;
  }

  // A count that must be >= 0 and not absurd (guards allocations against garbage).
  std::size_t count(std::string_view token) const {
    const long long v = integer(token);
    if (v < 0 || v > 100'000'000) {
      fail("count " + std::string(token) + " out of range");
    }
    return static_cast<std::size_t>(v);
  }

  void need(const std::vector<std::string_view>& tokens, std::size_t n) const {
    if (tokens.size() < n) {
      fail("expected at least " + std::to_string(n) + " fields, found " +
           std::to_string(tokens.size()));
    }
  }

  std::size_t line() const { return number_; }
  const std::string& path() const { return path_; }

 private:
  static std::vector<std::string_view> split(const std::string& s) {
    std::vector<std::string_view> out;
    std::size_t k = 0;
    while (k < s.size()) {
      while (k < s.size() && (std::isspace(static_cast<unsigned char>(s[k])) != 0)) {
        ++k;
      }
      const std::size_t start = k;
      while (k < s.size() && (std::isspace(static_cast<unsigned char>(s[k])) == 0)) {
        ++k;
      }
      if (k > start) {
        out.emplace_back(s.data() + start, k - start);
      }
    }
    return out;
  }

  std::string path_;
  std::istream& in_;
  std::string line_;
  std::size_t number_ = 0;
};

// ---- gmsh ------------------------------------------------------------------------------------

constexpr int kGmshTriangle3 = 2;
constexpr int kGmshTet4 = 4;
constexpr int kGmshTriangle6 = 9;
constexpr int kGmshTet10 = 11;

int gmsh_node_count(int type) {
  switch (type) {
    case kGmshTriangle3:
      return 3;
    case kGmshTet4:
      return 4;
    case kGmshTriangle6:
      return 6;
    case kGmshTet10:
      return 10;
    case 15:
      return 1;  // point
    case 1:
      return 2;  // line
    case 8:
      return 3;  // line3
    default:
      return -1;
  }
}

enum class Surface { kNone, kTop, kBottom };

struct GmshMesh {
  int major = 0;
  std::map<std::pair<int, long long>, std::string> physical_names;  // (dim, tag) -> name
  std::map<long long, std::vector<long long>> surface_physicals;    // v4: entity -> tags
  std::map<long long, int> node_index;                              // tag -> index
  std::vector<Eigen::Vector3d> nodes;
  int volume_type = 0;
  std::vector<std::vector<long long>> volumes;  // node tags
  std::vector<std::size_t> volume_lines;
  std::vector<std::pair<Surface, std::vector<long long>>> marked_triangles;
};

void expect_end(LineReader& r, const std::string& section) {
  const auto t = r.expect();
  if (t[0] != "$End" + section) {
    r.fail("expected $End" + section);
  }
}

void skip_section(LineReader& r, const std::string& section) {
  std::vector<std::string_view> t;
  while (r.next(t)) {
    if (t[0] == "$End" + section) {
      return;
    }
  }
  r.fail("section $" + section + " has no $End" + section);
}

void read_format(LineReader& r, GmshMesh& g) {
  const auto t = r.expect();
  r.need(t, 3);
  const std::string version(t[0]);
  if (version == "2.2") {
    g.major = 2;
  } else if (version == "4.1") {
    g.major = 4;
  } else {
    r.unsupported("gmsh format " + version + " (read: 2.2 and 4.1)");
  }
  if (r.integer(t[1]) != 0) {
    r.unsupported("binary gmsh files are not read: save as ASCII");
  }
  expect_end(r, "MeshFormat");
}

void read_physical_names(LineReader& r, GmshMesh& g) {
  const std::size_t n = r.count(r.expect()[0]);
  for (std::size_t k = 0; k < n; ++k) {
    const auto t = r.expect();
    r.need(t, 3);
    std::string name(t[2]);
    for (std::size_t i = 3; i < t.size(); ++i) {
      name += " " + std::string(t[i]);
    }
    if (name.size() < 2 || name.front() != '"' || name.back() != '"') {
      r.fail("physical name must be quoted");
    }
    g.physical_names[{static_cast<int>(r.integer(t[0])), r.integer(t[1])}] =
        name.substr(1, name.size() - 2);
  }
  expect_end(r, "PhysicalNames");
}

void read_entities(LineReader& r, GmshMesh& g) {
  const auto head = r.expect();
  r.need(head, 4);
  const std::array<std::size_t, 4> counts{r.count(head[0]), r.count(head[1]), r.count(head[2]),
                                          r.count(head[3])};
  for (int dim = 0; dim < 4; ++dim) {
    for (std::size_t k = 0; k < counts[static_cast<std::size_t>(dim)]; ++k) {
      const auto t = r.expect();
      const std::size_t first = dim == 0 ? 4 : 7;  // tag + point, or tag + bounding box
      r.need(t, first + 1);
      const std::size_t n_phys = r.count(t[first]);
      r.need(t, first + 1 + n_phys);
      if (dim == 2) {
        auto& tags = g.surface_physicals[r.integer(t[0])];
        for (std::size_t i = 0; i < n_phys; ++i) {
          tags.push_back(r.integer(t[first + 1 + i]));
        }
      }
    }
  }
  expect_end(r, "Entities");
}

// Gmsh 4 $Nodes / $Elements: "numEntityBlocks total minTag maxTag", then per block
// "entityDim entityTag (parametric | elementType) count".
struct Gmsh4Block {
  int dim;
  long long entity;
  long long third;
  std::size_t count;
};

std::size_t read_block_count(LineReader& r) {
  const auto head = r.expect();
  r.need(head, 4);
  return r.count(head[0]);
}

Gmsh4Block read_block_header(LineReader& r) {
  const auto t = r.expect();
  r.need(t, 4);
  return {static_cast<int>(r.integer(t[0])), r.integer(t[1]), r.integer(t[2]), r.count(t[3])};
}

void add_node(LineReader& r, GmshMesh& g, long long tag, const std::vector<std::string_view>& t,
              std::size_t first) {
  r.need(t, first + 3);
  if (!g.node_index.emplace(tag, static_cast<int>(g.nodes.size())).second) {
    r.fail("node " + std::to_string(tag) + " defined twice");
  }
  g.nodes.emplace_back(r.number(t[first]), r.number(t[first + 1]), r.number(t[first + 2]));
}

void read_nodes(LineReader& r, GmshMesh& g) {
  if (g.major == 2) {
    const std::size_t n = r.count(r.expect()[0]);
    for (std::size_t k = 0; k < n; ++k) {
      const auto t = r.expect();
      add_node(r, g, r.integer(t[0]), t, 1);
    }
  } else {
    const std::size_t blocks = read_block_count(r);
    for (std::size_t b = 0; b < blocks; ++b) {
      const Gmsh4Block block = read_block_header(r);
      std::vector<long long> tags;
      for (std::size_t k = 0; k < block.count; ++k) {
        tags.push_back(r.integer(r.expect()[0]));
      }
      for (std::size_t k = 0; k < block.count; ++k) {
        add_node(r, g, tags[k], r.expect(), 0);
      }
    }
  }
  expect_end(r, "Nodes");
}

Surface surface_of(const GmshMesh& g, const std::vector<long long>& physical_tags) {
  for (const long long p : physical_tags) {
    const auto it = g.physical_names.find({2, p});
    if (it == g.physical_names.end()) {
      continue;
    }
    if (it->second == "S_D") {
      return Surface::kTop;
    }
    if (it->second == "S_S") {
      return Surface::kBottom;
    }
  }
  return Surface::kNone;
}

// One element record: node tags in t[first ...]; the type decides what it is.
void add_element(LineReader& r, GmshMesh& g, int type, const std::vector<std::string_view>& t,
                 std::size_t first, const std::vector<long long>& physical_tags) {
  const int n = gmsh_node_count(type);
  if (n < 0) {
    r.unsupported("element type " + std::to_string(type) + " (read: tet4, tet10, triangles)");
  }
  r.need(t, first + static_cast<std::size_t>(n));
  std::vector<long long> nodes;
  nodes.reserve(n);
  for (int k = 0; k < n; ++k) {
    nodes.push_back(r.integer(t[first + static_cast<std::size_t>(k)]));
  }
  if (type == kGmshTet4 || type == kGmshTet10) {
    if (g.volume_type != 0 && g.volume_type != type) {
      r.unsupported("mixed tet4 and tet10 elements");
    }
    g.volume_type = type;
    g.volumes.push_back(std::move(nodes));
    g.volume_lines.push_back(r.line());
  } else if (type == kGmshTriangle3 || type == kGmshTriangle6) {
    const Surface s = surface_of(g, physical_tags);
    if (s != Surface::kNone) {
      g.marked_triangles.emplace_back(s, std::move(nodes));
    }
  }
}

void read_elements(LineReader& r, GmshMesh& g) {
  if (g.major == 2) {
    const std::size_t n = r.count(r.expect()[0]);
    for (std::size_t k = 0; k < n; ++k) {
      const auto t = r.expect();
      r.need(t, 3);
      const int type = static_cast<int>(r.integer(t[1]));
      const std::size_t n_tags = r.count(t[2]);
      r.need(t, 3 + n_tags);
      std::vector<long long> physical;
      if (n_tags > 0) {
        physical.push_back(r.integer(t[3]));
      }
      add_element(r, g, type, t, 3 + n_tags, physical);
    }
  } else {
    const std::size_t blocks = read_block_count(r);
    for (std::size_t b = 0; b < blocks; ++b) {
      const Gmsh4Block block = read_block_header(r);
      std::vector<long long> physical;
      if (block.dim == 2 && g.surface_physicals.count(block.entity) != 0) {
        physical = g.surface_physicals.at(block.entity);
      }
      const int type = static_cast<int>(block.third);
      for (std::size_t k = 0; k < block.count; ++k) {
        add_element(r, g, type, r.expect(), 1, physical);
      }
    }
  }
  expect_end(r, "Elements");
}

int node_of(const GmshMesh& g, const std::string& path, long long tag, std::size_t line) {
  const auto it = g.node_index.find(tag);
  if (it == g.node_index.end()) {
    throw MeshError(
        MeshErrorKind::kBadIndex,
        path + ":" + std::to_string(line) + ": node " + std::to_string(tag) + " is not defined",
        MeshError::kNone, line);
  }
  return it->second;
}

TetMesh assemble(const GmshMesh& g, const std::string& path) {
  if (g.volumes.empty()) {
    throw MeshError(MeshErrorKind::kParse, path + ": no tetrahedra (type 4 or 11)");
  }
  TetMesh mesh;
  mesh.source = path;
  mesh.order = g.volume_type == kGmshTet10 ? ElementOrder::kQuadratic : ElementOrder::kLinear;
  mesh.nodes_m = g.nodes;
  for (std::size_t e = 0; e < g.volumes.size(); ++e) {
    for (const long long tag : g.volumes[e]) {
      mesh.connectivity.push_back(node_of(g, path, tag, g.volume_lines[e]));
    }
  }
  mesh.element_lines = g.volume_lines;
  if (g.marked_triangles.empty()) {
    mark_surfaces_by_height(mesh);
    return mesh;
  }
  std::set<int> top, bottom;
  for (const auto& [surface, tags] : g.marked_triangles) {
    for (const long long tag : tags) {
      (surface == Surface::kTop ? top : bottom).insert(node_of(g, path, tag, 0));
    }
  }
  mesh.top_nodes.assign(top.begin(), top.end());
  mesh.bottom_nodes.assign(bottom.begin(), bottom.end());
  return mesh;
}

// ---- TetGen ----------------------------------------------------------------------------------

struct TetgenNodes {
  std::vector<Eigen::Vector3d> points;
  long long first_index = 0;
};

TetgenNodes read_tetgen_nodes(std::istream& in, const std::string& path) {
  LineReader r(in, path);
  const auto head = r.expect('#');
  r.need(head, 1);
  const std::size_t n = r.count(head[0]);
  if (head.size() > 1 && r.integer(head[1]) != 3) {
    r.unsupported("dimension " + std::string(head[1]) + " (need 3)");
  }
  TetgenNodes out;
  for (std::size_t k = 0; k < n; ++k) {
    const auto t = r.expect('#');
    r.need(t, 4);
    const long long index = r.integer(t[0]);
    if (k == 0) {
      if (index != 0 && index != 1) {
        r.fail("the first point must be numbered 0 or 1");
      }
      out.first_index = index;
    } else if (index != out.first_index + static_cast<long long>(k)) {
      r.fail("points must be numbered consecutively");
    }
    out.points.emplace_back(r.number(t[1]), r.number(t[2]), r.number(t[3]));
  }
  return out;
}

std::ifstream open_mesh_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw MeshError(MeshErrorKind::kCannotOpen, path + ": cannot open");
  }
  return in;
}

}  // namespace

TetMesh read_gmsh(const std::string& path) {
  std::ifstream in = open_mesh_file(path);
  return read_gmsh(in, path);
}

TetMesh read_gmsh(std::istream& in, const std::string& path) {
  LineReader r(in, path);
  GmshMesh g;
  std::vector<std::string_view> t;
  while (r.next(t)) {
    if (t[0].empty() || t[0][0] != '$') {
      r.fail("expected a $Section");
    }
    const std::string section(t[0].substr(1));
    if (section == "MeshFormat") {
      read_format(r, g);
    } else if (g.major == 0) {
      r.fail("the file must start with $MeshFormat");
    } else if (section == "PhysicalNames") {
      read_physical_names(r, g);
    } else if (section == "Entities") {
      read_entities(r, g);
    } else if (section == "Nodes") {
      read_nodes(r, g);
    } else if (section == "Elements") {
      read_elements(r, g);
    } else {
      skip_section(r, section);
    }
  }
  return assemble(g, path);
}

TetMesh read_tetgen(const std::string& node_path, const std::string& ele_path) {
  std::ifstream node_in = open_mesh_file(node_path);
  std::ifstream ele_in = open_mesh_file(ele_path);
  return read_tetgen(node_in, node_path, ele_in, ele_path);
}

TetMesh read_tetgen(std::istream& node_in, const std::string& node_path, std::istream& ele_in,
                    const std::string& ele_path) {
  const TetgenNodes nodes = read_tetgen_nodes(node_in, node_path);
  LineReader r(ele_in, ele_path);
  const auto head = r.expect('#');
  r.need(head, 2);
  const std::size_t n = r.count(head[0]);
  if (r.integer(head[1]) != 4) {
    r.unsupported(std::string(head[1]) +
                  "-node tetrahedra: TetGen's -o2 output is not read, use gmsh for tet10");
  }
  TetMesh mesh;
  mesh.source = ele_path;
  mesh.nodes_m = nodes.points;
  for (std::size_t k = 0; k < n; ++k) {
    const auto t = r.expect('#');
    r.need(t, 5);
    for (int c = 1; c <= 4; ++c) {
      // Range-checked before the offset is subtracted: any long long may come in.
      const long long number = r.integer(t[static_cast<std::size_t>(c)]);
      const auto point_count = static_cast<long long>(nodes.points.size());
      if (number < nodes.first_index || number - nodes.first_index >= point_count) {
        std::string what = ele_path + ":" + std::to_string(r.line()) + ": point ";
        what += std::string(t[static_cast<std::size_t>(c)]) + " is not in " + node_path;
        throw MeshError(MeshErrorKind::kBadIndex, what, k, r.line());
      }
      mesh.connectivity.push_back(static_cast<int>(number - nodes.first_index));
    }
    mesh.element_lines.push_back(r.line());
  }
  mark_surfaces_by_height(mesh);
  return mesh;
}

TetMesh read_mesh(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  if (ext == ".msh") {
    return read_gmsh(path);
  }
  if (ext == ".node" || ext == ".ele") {
    std::filesystem::path stem = p;
    return read_tetgen(stem.replace_extension(".node").string(),
                       stem.replace_extension(".ele").string());
  }
  throw MeshError(MeshErrorKind::kUnsupported,
                  path + ": unknown mesh format (read: .msh, .node/.ele)");
}

}  // namespace plantar::sole
