#pragma once
// The callback framework of thesis Appendix A. Every change of M goes through Dynamic, the only
// door for connectivity changes and vertex moves. Dynamic fills one OpData record per operation and
// calls pre (which may veto), post and end on its InfoBase; a Hub forwards these calls to any
// number of registered clients. Modules that must follow connectivity changes (link upkeep,
// valences, parameterization caches, coverage sets, statistics, the service's delta recorder) are
// Hub clients that own their data, never special cases inside the operators.
#include <array>
#include <cstdint>
#include <vector>

#include "core/link.h"
#include "core/mesh.h"

namespace dynremesh {

class LocalParam;

enum class Op { Flip, Split, Collapse, FaceSplit, Move };

// What an operation is about to do (in pre) or just did (in post). One record is owned by
// Dynamic and reused, as in the thesis (A.2), so no copies are made per call.
struct OpData {
  OpData() {}  // not an aggregate: OpenMesh handles have explicit default constructors
  Op op = Op::Move;
  // Flip: the edge; quad = (a, b, c, d) with edge a-b, opposite vertices c (left of a->b) and d.
  // Split: the edge; quad as for flip (d invalid on the boundary); new_vertex after the split.
  // Collapse: halfedge from -> to; `from` is removed; quad = (from, to, left, right opposite).
  // FaceSplit: the face; new_vertex after the split.
  // Move: the vertex, its new link point and position, and the local parameterization used.
  EdgeHandle edge;
  HalfedgeHandle halfedge;
  FaceHandle face;
  VertexHandle vertex;
  VertexHandle new_vertex;
  std::array<VertexHandle, 4> quad;
  LinkPoint link;
  Vec3 position;
  const LocalParam* param = nullptr;
  // Faces removed by the operation (collapse), valid in pre and post (as handles; deleted in post).
  std::array<FaceHandle, 2> removed_faces;
};

// D's geometry changed under M (thesis 4.4.5, approach 1: an edit moved D's vertices; D's
// connectivity is the same). M keeps its link, so every M vertex whose link face has a moved
// corner was re-lifted to its link point before the call. Clients drop or mark what they derived
// from D's old geometry (the parameterization cache its maps, the coverage store its areas).
struct DomainChange {
  std::vector<int> changed_faces;      // D faces with a moved corner, sorted
  std::vector<char> face_changed;      // by D face: 1 when in changed_faces
  std::vector<VertexHandle> relifted;  // M vertices whose position was re-lifted
  std::vector<Vec3> shifts;            // parallel to relifted: new position minus old
  // The re-lifted vertices whose link face strained beyond RemeshParams::focus_strain since it
  // was last focused (Remesher::move_domain); the rest moved with a D that kept its shape.
  std::vector<VertexHandle> strained_relifted;
  int threads = 1;  // the clients' upkeep may use this many threads (parallel_for.h)
  // A number (>= 1) kept while moves move the same faces (a drag moves its region every time):
  // clients may remember, per item, whether it lies over the moved faces of this set.
  std::uint64_t moved_set = 0;
  bool changed(int d_face) const { return face_changed[d_face] != 0; }
};

// The client interface. Defaults accept every operation and ignore it.
class InfoBase {
 public:
  virtual ~InfoBase() = default;
  virtual bool pre_flip(const OpData&) { return true; }
  virtual void post_flip(const OpData&) {}
  virtual bool pre_split(const OpData&) { return true; }
  virtual void post_split(const OpData&) {}
  virtual bool pre_collapse(const OpData&) { return true; }
  virtual void post_collapse(const OpData&) {}
  virtual bool pre_face_split(const OpData&) { return true; }
  virtual void post_face_split(const OpData&) {}
  virtual bool pre_move(const OpData&) { return true; }
  virtual void post_move(const OpData&) {}
  // Called after a batch of operations of one kind (thesis A.5: the iterator concept).
  virtual void end(Op) {}
  // Called after D's vertices moved and M was re-lifted (see DomainChange).
  virtual void domain_moved(const DomainChange&) {}
};

// Forwards every call to its callees in registration order. A pre call is vetoed as soon as one
// callee returns false; the callees after it are not asked (a veto is final, and asking them
// would let them record state for an operation that will not happen).
class Hub : public InfoBase {
 public:
  void register_callee(InfoBase* callee) { callees_.push_back(callee); }
  void unregister_callee(InfoBase* callee);

  bool pre_flip(const OpData& d) override { return all(&InfoBase::pre_flip, d); }
  void post_flip(const OpData& d) override { each(&InfoBase::post_flip, d); }
  bool pre_split(const OpData& d) override { return all(&InfoBase::pre_split, d); }
  void post_split(const OpData& d) override { each(&InfoBase::post_split, d); }
  bool pre_collapse(const OpData& d) override { return all(&InfoBase::pre_collapse, d); }
  void post_collapse(const OpData& d) override { each(&InfoBase::post_collapse, d); }
  bool pre_face_split(const OpData& d) override { return all(&InfoBase::pre_face_split, d); }
  void post_face_split(const OpData& d) override { each(&InfoBase::post_face_split, d); }
  bool pre_move(const OpData& d) override { return all(&InfoBase::pre_move, d); }
  void post_move(const OpData& d) override { each(&InfoBase::post_move, d); }
  void end(Op op) override {
    for (auto* c : callees_) c->end(op);
  }
  void domain_moved(const DomainChange& change) override {
    for (auto* c : callees_) c->domain_moved(change);
  }

 private:
  bool all(bool (InfoBase::*pre)(const OpData&), const OpData& d) {
    for (auto* c : callees_)
      if (!(c->*pre)(d)) return false;
    return true;
  }
  void each(void (InfoBase::*post)(const OpData&), const OpData& d) {
    for (auto* c : callees_) (c->*post)(d);
  }
  std::vector<InfoBase*> callees_;
};

// The operators on M. Each returns whether the operation took place (false: topologically
// impossible or vetoed by a client). M keeps deleted elements until compact() so that handles stay
// stable ids during a session.
class Dynamic {
 public:
  Dynamic(Mesh& mesh, InfoBase& info) : mesh_(mesh), info_(&info) {}

  bool flip(EdgeHandle e);
  // Splits e with the new vertex placed at `parent` (an endpoint of e); thesis 3.2.
  bool split(EdgeHandle e, VertexHandle parent);
  // Half-edge collapse: removes h.from(), keeps h.to().
  bool collapse(HalfedgeHandle h);
  // 1-to-3 split of face f with the new vertex at `at` (a corner of f, or a given link point).
  bool face_split(FaceHandle f, const LinkPoint& link, const Vec3& position);
  // 1-to-4 split: three edge splits and a flip (thesis 4.3). Returns the new vertices.
  std::vector<VertexHandle> split_1to4(FaceHandle f);
  bool move(VertexHandle v, const LinkPoint& link, const Vec3& position, const LocalParam* param);
  void end(Op op) { info_->end(op); }
  // Tells the clients that D moved under M (the caller moved D and re-lifted M first).
  void domain_moved(const DomainChange& change) { info_->domain_moved(change); }

  // The record of the operation in progress (for clients that need it outside the callbacks).
  const OpData& data() const { return data_; }
  Mesh& mesh() { return mesh_; }

 private:
  void fill_quad(HalfedgeHandle h);
  Mesh& mesh_;
  InfoBase* info_;
  OpData data_;
};

}  // namespace dynremesh
