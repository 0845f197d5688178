#pragma once
// Relaxation of a bone vertex (thesis 3.3.3): it moves on D's bone edges only.
//
// Departure from the thesis, which projects the 2D umbrella vector U(p) onto the bone edge of D
// with the smallest enclosing angle: that moves a bone vertex within one edge of D per step and
// stalls it at D's vertices where the polyline bends. We run the umbrella in 1D instead, along the
// arc length of D's bone polyline between the vertex's two bone neighbours, so a bone vertex
// crosses D's vertices freely and the skeleton's vertices converge to even spacing along the
// crease. The corner-parent rule of Fig. 3.15 falls out of the walk: a vertex just split off a
// corner sits on the corner, and only the bone path that reaches the other end of the split edge
// (the smallest enclosing angle breaks ties) is taken.
#include <optional>
#include <vector>

#include "core/domain_skeleton.h"

namespace dynremesh {

// Where to slide: along `path` (a walk from the vertex) by `distance` (> 0) of arc length.
struct BoneSlide {
  std::vector<BoneSegment> path;
  double distance = 0;
};

// The 1D umbrella step of a bone vertex at link point `at` between its bone neighbours at `a`
// and `b` (with umbrella weights wa, wb): the move towards the weighted mean of the arc-length
// positions of a and b. nullopt when a neighbour cannot be reached along D's bones or there is
// nothing to do.
std::optional<BoneSlide> bone_slide(const Domain& d, const DomainSkeleton& s, const LinkPoint& at,
                                    const LinkPoint& a, const LinkPoint& b, double wa, double wb);

// How far an M bone edge between link points a and b cuts its crease: the largest distance of
// the D vertices on the bone path from a to b (walked as bone_slide walks it) from the segment
// between the lifted points. nullopt when b cannot be reached from a along D's bones.
std::optional<double> bone_chord_deviation(const Domain& d, const DomainSkeleton& s,
                                           const LinkPoint& a, const LinkPoint& b);

// The point at arc length `distance` along a walk.
BonePoint point_along(const Domain& d, const std::vector<BoneSegment>& path, double distance);

}  // namespace dynremesh
