// libFuzzer: arbitrary text as a gmsh .msh file (ASCII 2.2 / 4.1). The reader either returns a
// mesh or throws a MeshError; a mesh it returns goes through validate(), which either accepts it
// (then its summary must agree with the mesh) or throws a MeshError. Anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "plantar/sole/errors.hpp"
#include "plantar/sole/mesh.hpp"
#include "plantar/sole/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantar::sole;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const TetMesh mesh = read_gmsh(in, "fuzz.msh");
    if (mesh.connectivity.size() % static_cast<std::size_t>(mesh.element_nodes()) != 0) {
      std::abort();
    }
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
