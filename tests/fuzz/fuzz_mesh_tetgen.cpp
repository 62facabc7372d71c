// libFuzzer: arbitrary text as a TetGen .node and .ele pair, split at the first "%%\n" (without
// one, the same text is both). As fuzz_mesh_gmsh: a mesh or a MeshError, and a mesh that
// validate() accepts has a consistent summary.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <string_view>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/mesh.hpp"
#include "plantar/sole/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantar::sole;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::size_t split = text.find("%%\n");
  const std::string_view node_text = text.substr(0, split);
  const std::string_view ele_text = split == std::string_view::npos ? text : text.substr(split + 3);
  std::istringstream node_in{std::string(node_text)};
  std::istringstream ele_in{std::string(ele_text)};
  try {
    const TetMesh mesh = read_tetgen(node_in, "fuzz.node", ele_in, "fuzz.ele");
    if (mesh.connectivity.size() != 4 * mesh.element_lines.size()) std::abort();
    const MeshSummary summary = validate(mesh);
    if (summary.nodes != mesh.nodes_m.size() || summary.elements != mesh.element_count() ||
        !(summary.volume_m3 > 0.0)) {
      std::abort();
    }
  } catch (const MeshError& e) {
    if (e.what()[0] == '\0') std::abort();
  }
  return 0;
}
