#pragma once
// The skeleton attached to the domain D (thesis 3.3.3): a set of D's edges (bone edges) selected
// by feature detection, by the user, or D's boundary, plus corner vertices. It stays fixed while
// M is remeshed; M's own skeleton (skeleton.h) follows it.
//
// A corner of D is a vertex with a number of bone edges other than 2 (the end of a ridge line or a
// node where several meet), or one the user tagged. Beyond the thesis, a vertex where the bone
// line bends sharply (its two bone edges enclose less than kCornerBendDegrees) is a corner too:
// a bone vertex sliding around such a bend would cut it off (the thesis leaves this to the user).
// Bone vertices of M slide along D's bone edges; the walk along them (walk_bones) stops at D's
// corners, which M always keeps a vertex on.
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "core/domain.h"
#include "core/link.h"

namespace dynremesh {

// A skeleton given by D vertex indices, as a user or a file states it.
struct SkeletonSpec {
  std::vector<std::pair<int, int>> bone_edges;  // D vertex pairs joined by an edge of D
  std::vector<int> corners;                     // D vertices tagged as corners by the user
};

constexpr double kCornerBendDegrees = 120.0;

class DomainSkeleton {
 public:
  // Builds the skeleton of `spec` on D; D's boundary edges are always bones (boundaries are kept).
  // Throws InputError naming the first pair that is not an edge of D or an index out of range.
  DomainSkeleton(const Domain& d, const SkeletonSpec& spec);

  bool is_bone(EdgeHandle e) const { return bone_[e.idx()]; }
  bool is_bone(HalfedgeHandle h) const { return bone_[h.idx() / 2]; }
  int bone_degree(int v) const { return static_cast<int>(out_[v].size()); }
  bool is_corner(int v) const;
  bool on_skeleton(int v) const { return !out_[v].empty() || user_corner_[v]; }
  // Outgoing halfedges of D vertex v along bone edges.
  const std::vector<HalfedgeHandle>& bone_halfedges(int v) const { return out_[v]; }
  std::size_t num_bone_edges() const { return num_bones_; }
  // The skeleton in file form (bone edges as ordered vertex pairs, user corners), boundary edges
  // included.
  SkeletonSpec spec() const;
  // The spec without D's boundary edges (what a user or a detector chose).
  SkeletonSpec feature_spec() const;

  // Edits between iterations (thesis 3.3.3: the user may change the skeleton at any time).
  void set_bone(EdgeHandle e, bool bone);
  void set_user_corner(int v, bool corner);

 private:
  const Domain* d_;
  std::vector<char> bone_;  // per D edge
  bool sharp_bend(int v) const;
  std::vector<char> user_corner_;
  std::vector<std::vector<HalfedgeHandle>> out_;
  std::size_t num_bones_ = 0;
};

// A point of D's skeleton: on the bone halfedge h at parameter t in [0, 1) from h's start
// (t = 0 is the vertex h.from()).
struct BonePoint {
  HalfedgeHandle h;
  double t = 0;
};

// The bone point of a link point lying on a bone edge or on a skeleton vertex of D; nullopt when
// the point is off the skeleton. A point on a skeleton vertex is expressed on one of its bone
// halfedges (t = 0), or with an invalid h if the vertex is a corner with no bone edge.
std::optional<BonePoint> bone_point_of(const Domain& d, const DomainSkeleton& s,
                                       const LinkPoint& lp);
// The D vertex a link point sits on (two barycentrics zero), or -1.
int domain_vertex_of(const Domain& d, const LinkPoint& lp);
// A link point for a point on D edge h (in a face of that edge), exactly on the edge.
LinkPoint link_on_edge(const Domain& d, HalfedgeHandle h, double t);

// One straight piece of a walk along D's bones: from parameter t0 to t1 (t0 < t1) of halfedge h.
struct BoneSegment {
  HalfedgeHandle h;
  double t0 = 0, t1 = 1;
  double arc_start = 0;  // arc length of the walk before this segment
};

// Walks from `start` along D's bones in the direction of `first` (a bone halfedge leaving the
// start point: start.h itself, its opposite, or one leaving the start vertex), segment by
// segment, until `visit` returns true (found), a corner of D is reached, the walk closes on
// itself, or max_segments pass. Returns the segments visited, the last being the one where visit
// said true; empty optional when the walk ended without.
std::optional<std::vector<BoneSegment>> walk_bones(
    const Domain& d, const DomainSkeleton& s, const BonePoint& start, HalfedgeHandle first,
    const std::function<bool(const BoneSegment&)>& visit, int max_segments = 4096);

// The directions a walk can leave a bone point: both ways along its edge, or every bone halfedge
// of the vertex it sits on.
std::vector<HalfedgeHandle> walk_directions(const Domain& d, const DomainSkeleton& s,
                                            const BonePoint& p);

}  // namespace dynremesh
