#pragma once
// Twin creases: two crease lines of D that run side by side much closer than D's edges are long
// are one feature, a narrow bevel or fillet (block.obj rounds its box edges with strips 0.002
// wide between faces ~1.5 across: two 45-degree creases where the part has one 90-degree edge).
// Kept as two bone lines, they pin two rows of M vertices a strip's width apart, and every M
// triangle that touches both is a sliver (0.1 degrees on block). The thesis' skeleton takes D's
// creases as they come; here one line of each such pair is dropped before the skeleton is built.
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

// A line is a twin when every point of it (vertices and edge midpoints) lies within this
// fraction of its own mean edge length of another line: far below the faces' size, so a
// designed chamfer as wide as a row of faces stays two creases.
inline constexpr double kTwinTolerance = 0.1;

// The number of flagged edges at v (`feature` per D edge index).
int flagged_degree(const Mesh& d, const std::vector<char>& feature, VertexHandle v);

// `feature` flags D's edges (by index). Splits the flagged edges into lines (maximal chains
// between vertices of other than two flagged edges or sharp bends; closed loops whole) and drops
// the weaker line
// of each twin pair (the smaller mean dihedral angle first, then the shorter, then the later),
// re-checking each candidate against the lines still kept, so that one line of a pair stays.
void merge_twin_creases(const Mesh& d, std::vector<char>& feature);

}  // namespace dynremesh
