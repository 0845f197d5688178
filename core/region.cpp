#include "core/region.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace dynremesh {

void RegionSpec::validate(const Domain& d) const {
  std::ostringstream msg;
  if (!faces.empty() && center) msg << "give a region as D faces or as a ball, not both";
  if (center && (!(radius > 0) || !std::isfinite(radius)))
    msg << "the region's radius must be positive and finite (got " << radius << ")";
  for (int f : faces)
    if (f < 0 || f >= d.num_faces()) {
      msg << "region face " << f << " is not a face of D (" << d.num_faces() << " faces)";
      break;
    }
  if (!msg.str().empty()) throw InputError(msg.str());
}

std::vector<int> region_faces(const Domain& d, const RegionSpec& spec) {
  if (!spec.center) return spec.faces;
  double longest2 = 0;  // D's longest edge, squared (the Domain keeps each face's lengths)
  for (int f = 0; f < d.num_faces(); ++f)
    for (double l2 : d.squared_edge_lengths(f)) longest2 = std::max(longest2, l2);
  const double longest = std::sqrt(longest2);
  std::vector<int> out;
  for (int f = 0; f < d.num_faces(); ++f)
    for (int v : d.corners(f))
      if ((d.point(v) - *spec.center).norm() <= spec.radius + longest) {
        out.push_back(f);
        break;
      }
  return out;
}

RegionGuard::RegionGuard(const Mesh& m, const Domain& d, LinkProperty link, const RegionSpec& spec)
    : m_(m), link_(link) {
  set_spec(d, spec);
}

void RegionGuard::set_spec(const Domain& d, const RegionSpec& spec) {
  spec.validate(d);
  spec_ = spec;
  face_in_.clear();
  if (!spec.faces.empty()) {
    face_in_.assign(d.num_faces(), 0);
    for (int f : spec.faces) face_in_[f] = 1;
  }
}

bool RegionGuard::contains(const LinkPoint& lp, const Vec3& p) const {
  if (spec_.empty()) return true;
  if (spec_.center) return (p - *spec_.center).norm() <= spec_.radius;
  return face_in_[lp.face] != 0;
}

bool RegionGuard::inside(VertexHandle v) const {
  return v.is_valid() && contains(m_.property(link_, v), m_.point(v));
}

bool RegionGuard::is_free(VertexHandle v) const {
  if (spec_.empty()) return true;
  if (!inside(v)) return false;
  for (auto n : m_.vv_range(v))
    if (!inside(n)) return false;
  return true;
}

bool RegionGuard::quad_inside(const OpData& d) const {
  for (auto v : d.quad)
    if (v.is_valid() && !inside(v)) return false;
  return true;
}

bool RegionGuard::pre_flip(const OpData& d) { return quad_inside(d); }

bool RegionGuard::pre_split(const OpData& d) { return quad_inside(d); }

bool RegionGuard::pre_collapse(const OpData& d) { return is_free(d.quad[0]) && inside(d.quad[1]); }

bool RegionGuard::pre_face_split(const OpData& d) {
  for (auto v : m_.fv_range(d.face))
    if (!inside(v)) return false;
  return true;
}

bool RegionGuard::pre_move(const OpData& d) {
  return is_free(d.vertex) && contains(d.link, d.position);
}

}  // namespace dynremesh
