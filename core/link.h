#pragma once
// The link L (thesis 3.1): every vertex of the remesh M maps to a triangle of the domain D with
// barycentric coordinates (all >= 0, summing to 1). M's positions are lifted from the link, so M's
// vertices lie on D exactly and never need a projection.
#include "core/domain.h"
#include "core/mesh.h"

namespace dynremesh {

struct LinkPoint {
  int face = -1;              // D face index
  Vec3 bary = Vec3(1, 0, 0);  // barycentric coordinates w.r.t. Domain::corners(face)

  bool valid() const { return face >= 0; }
};

// The point of D that the link point denotes.
inline Vec3 lift(const Domain& d, const LinkPoint& lp) {
  const auto& c = d.corners(lp.face);
  return d.point(c[0]) * lp.bary[0] + d.point(c[1]) * lp.bary[1] + d.point(c[2]) * lp.bary[2];
}

// Clamps tiny negative coordinates from rounding to zero and renormalizes to sum 1.
LinkPoint normalized(LinkPoint lp);

// The link point of D vertex v expressed in one of its faces (the identity link).
LinkPoint link_of_domain_vertex(const Domain& d, int v);

// True when the barycentrics are valid: all >= 0 and summing to 1 (within tol).
bool is_valid_link(const Domain& d, const LinkPoint& lp, double tol = 1e-12);

// The link stored as a typed property of M (thesis App. A: shared per-element data lives in the
// mesh as a property; module-private data lives in Hub clients).
using LinkProperty = OpenMesh::VPropHandleT<LinkPoint>;

}  // namespace dynremesh
