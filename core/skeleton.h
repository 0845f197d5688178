#pragma once
// The skeleton of the remesh M (thesis 3.3.3), a Hub client: bone edges of M lie on bone edges of
// D, bone vertices (exactly two bone edges) slide along D's bones, corner vertices (any other
// number, or tagged by the user) never move and are never removed. The restrictions on the
// operators are vetoes in the pre callbacks, so that every strategy (DCM, sliver mending, later
// the region and simplification tools) obeys them without knowing about them:
//   - bone edges never flip;
//   - a corner is never removed by a collapse; a bone vertex collapses only along a bone edge
//     (into the skeleton), a free vertex may collapse into anything and its edges join the
//     skeleton where they merge with bone edges;
//   - a corner never moves; a bone vertex moves only to points on D's bones;
//   - a split bone edge gives a bone vertex and two bone edges.
// Departure from the thesis: a collapse that would merge two bone edges into one (a triangle
// with two bone sides) is refused too, since it changes the skeleton's topology.
#include <vector>

#include "core/domain_skeleton.h"
#include "core/dynamic.h"

namespace dynremesh {

enum class SkeletonRole : unsigned char { Free, Bone, Corner };

class Skeleton : public InfoBase {
 public:
  Skeleton(Mesh& m, const Domain& d, DomainSkeleton& ds, LinkProperty link);

  // M = D (the identity link): M's bone edges are D's, its corners D's corners.
  void init_identity();
  // M0 != D with a link (thesis 3.3.3, last part): the vertices of M0 on D's skeleton are
  // candidates; an edge of M0 becomes a bone when its other end is reachable along D's bones with
  // no other vertex of M0 on the way; roles then follow the bone count. Also used after edits of
  // D's skeleton on a running remesh.
  void classify_from_link();

  SkeletonRole role(VertexHandle v) const { return role_[v.idx()]; }
  bool is_bone(EdgeHandle e) const { return bone_[e.idx()]; }
  int bone_degree(VertexHandle v) const;
  // The two M vertices joined to bone vertex v by bone edges (invalid handles otherwise).
  std::pair<VertexHandle, VertexHandle> bone_neighbors(VertexHandle v) const;
  const DomainSkeleton& domain_skeleton() const { return *ds_; }
  std::size_t num_bone_edges() const;
  std::size_t num_corners() const;

  // Edits of M's skeleton between iterations (the service's EditSkeleton): a user corner stays
  // fixed; a bone edge whose ends cannot slide along D's bones pins both ends as corners.
  void set_user_corner(VertexHandle v, bool corner);
  void set_bone(EdgeHandle e, bool bone);

  // The collapse rules above for halfedge from -> to (without the check on merging bone edges,
  // which needs the triangles' opposite vertices).
  bool collapse_ok(HalfedgeHandle h) const;

  bool pre_flip(const OpData& d) override;
  bool pre_collapse(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  bool pre_move(const OpData& d) override;
  bool pre_split(const OpData& d) override;
  void post_split(const OpData& d) override;
  void post_face_split(const OpData& d) override;

 private:
  void grow();  // sizes the per-element arrays to M (after operators add elements)
  void update_role(VertexHandle v);
  bool on_domain_skeleton(VertexHandle v) const;
  Mesh& m_;
  const Domain& d_;
  DomainSkeleton* ds_;
  LinkProperty link_;
  std::vector<char> bone_;  // per M edge
  std::vector<SkeletonRole> role_;
  std::vector<char> user_corner_;  // on a corner the user tagged on D (derived from the link)
  std::vector<char> pinned_;       // tagged as a corner on M (set_user_corner)
  // Set in pre_collapse, read in post_collapse: whether from-left / from-right were bones.
  std::array<bool, 2> merged_bone_{};
};

}  // namespace dynremesh
