// Mesh readers: gmsh .msh (ASCII 2.2 and 4.1) and TetGen .node/.ele. Readers parse; validate()
// (mesh.hpp) checks the geometry. Errors are MeshError with the file and line.
//
// gmsh: volume elements of type 4 (tet4) or 11 (tet10, gmsh node order), not mixed; other
// element types are ignored except triangles (2, 9) in a physical group named "S_D" or "S_S",
// which mark the glued and the contact surfaces. Without such groups the surfaces are marked by
// height (mark_surfaces_by_height: top plane S_D, bottom plane S_S).
// TetGen: 4-node tetrahedra (the -o2 10-node output is refused: use gmsh for tet10), indices
// starting at 0 or 1 as the .node file's first point says, '#' comments; surfaces by height.
#pragma once

#include <istream>
#include <string>

#include "plantar/sole/mesh.hpp"

namespace plantar::sole {

TetMesh read_gmsh(const std::string& path);
TetMesh read_tetgen(const std::string& node_path, const std::string& ele_path);
// The same from streams (already open files, text in memory); the names go into the messages.
TetMesh read_gmsh(std::istream& in, const std::string& name);
TetMesh read_tetgen(std::istream& node_in, const std::string& node_name, std::istream& ele_in,
                    const std::string& ele_name);

// By extension: .msh -> gmsh; .node or .ele -> TetGen with the sibling file of the same stem.
TetMesh read_mesh(const std::string& path);

}  // namespace plantar::sole
