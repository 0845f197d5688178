#include "core/feature_snapping.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/curvature_field.h"
#include "core/dcm.h"
#include "core/relaxation.h"
#include "core/remesher.h"
#include "core/ridge_closing.h"

namespace dynremesh {

namespace {

enum class SnapState : unsigned char { Free, OnEdge, OnCorner };

// Where a link point lies on D's edge graph: a D vertex, or a D edge (a, b) at parameter t.
struct EdgePlace {
  int vertex = -1;
  int a = -1, b = -1;
  double t = 0;
};

EdgePlace edge_place(const Domain& d, const LinkPoint& lp) {
  EdgePlace p;
  p.vertex = domain_vertex_of(d, lp);
  if (p.vertex >= 0) return p;
  const auto& c = d.corners(lp.face);
  for (int k = 0; k < 3; ++k)
    if (lp.bary[(k + 2) % 3] <= 1e-12) {
      p.a = c[k], p.b = c[(k + 1) % 3];
      p.t = lp.bary[(k + 1) % 3] / (lp.bary[k] + lp.bary[(k + 1) % 3]);
      return p;
    }
  return p;  // inside a face: not on the edge graph
}

LinkPoint link_on_domain_edge(const Domain& d, int a, int b, double t) {
  const Mesh& m = d.mesh();
  return link_on_edge(d, m.find_halfedge(VertexHandle(a), VertexHandle(b)), t);
}

// The neighbour of v whose direction from v is closest to `dir` (< 90 degrees), among those
// `allowed` accepts.
template <class Allowed>
int best_aligned(const Mesh& m, VertexHandle v, std::span<const VertexHandle> neighbors,
                 const Vec3& dir, Allowed allowed) {
  int best = -1;
  double best_cos = 0;
  const double len = dir.norm();
  if (!(len > 0)) return -1;
  for (std::size_t i = 0; i < neighbors.size(); ++i) {
    if (!allowed(neighbors[i])) continue;
    const Vec3 e = m.point(neighbors[i]) - m.point(v);
    const double c = OpenMesh::dot(e, dir) / (e.norm() * len);
    if (c > best_cos) best_cos = c, best = static_cast<int>(i);
  }
  return best;
}

struct Sample {
  double s;  // along the M edge, 0 at v, 1 at the neighbour
  double value;
  int a, b;
  double t;  // on D edge a-b
};

// The field sampled where the segment from v to neighbour j (in v's map) crosses D's edges.
std::vector<Sample> crossings(const Domain& d, const CurvatureField& field, const RingView& view,
                              int j) {
  std::vector<Sample> out;
  const Vec2 p = view.p, q = view.neighbor_uv[j];
  const Vec2 r = q - p;
  for (int i = 0; i < view.param.num_faces(); ++i) {
    Vec2 tri[3];
    view.param.triangle(i, tri);
    const auto& c = d.corners(view.param.domain_face(i));
    for (int k = 0; k < 3; ++k) {
      const Vec2 a = tri[k], e = tri[(k + 1) % 3] - tri[k];
      const double den = r.x() * e.y() - r.y() * e.x();
      if (std::abs(den) < 1e-300) continue;
      const Vec2 w = a - p;
      const double s = (w.x() * e.y() - w.y() * e.x()) / den;
      const double t = (w.x() * r.y() - w.y() * r.x()) / den;
      if (s <= 1e-9 || s > 1 || t < 0 || t > 1) continue;
      out.push_back({s, field.on_edge(c[k], c[(k + 1) % 3], t), c[k], c[(k + 1) % 3], t});
    }
  }
  std::sort(out.begin(), out.end(), [](const Sample& x, const Sample& y) { return x.s < y.s; });
  // Each crossing is seen from both faces of its D edge.
  out.erase(std::unique(out.begin(), out.end(),
                        [](const Sample& x, const Sample& y) { return y.s - x.s < 1e-12; }),
            out.end());
  return out;
}

// The first local maximum of the sequence start, samples..., end within the first half.
const Sample* first_maximum(const std::vector<Sample>& samples, double start, double end) {
  for (std::size_t k = 0; k < samples.size() && samples[k].s <= 0.5; ++k) {
    const double before = k ? samples[k - 1].value : start;
    const double after = k + 1 < samples.size() ? samples[k + 1].value : end;
    if (samples[k].value > before && samples[k].value >= after) return &samples[k];
  }
  return nullptr;
}

class Snapper {
 public:
  Snapper(RemeshContext& ctx, const CurvatureField& field)
      : ctx_(ctx), d_(ctx.domain), m_(ctx.mesh), field_(field), state_(m_.n_vertices()) {}

  // Stage 2D for one free vertex.
  bool snap_to_edge(VertexHandle v) {
    const Vec3 g = field_.gradient(ctx_.link_of(v));
    if (!(g.norm() > 0)) return false;
    const auto outcome = move_vertex(ctx_, v, [&](const RingView& view) {
      std::optional<LinkPoint> target;
      const int j = best_aligned(m_, v, view.neighbors, g, [](VertexHandle) { return true; });
      if (j < 0) return target;
      const auto samples = crossings(d_, field_, view, j);
      const Sample* best = first_maximum(samples, field_.at(ctx_.link_of(v)),
                                         field_.at(ctx_.link_of(view.neighbors[j])));
      if (best) target = link_on_domain_edge(d_, best->a, best->b, best->t);
      return target;
    });
    return outcome == RelaxOutcome::Moved;
  }

  // Stage 1D for one snapped vertex: towards a corner along D's edges.
  bool snap_to_corner(VertexHandle v) {
    const EdgePlace here = edge_place(d_, ctx_.link_of(v));
    if (here.vertex >= 0 || here.a < 0) return false;  // on a D vertex already, or off the graph
    const int up = field_.at_vertex(here.a) >= field_.at_vertex(here.b) ? here.a : here.b;
    const Vec3& pv = m_.point(v);
    std::vector<VertexHandle> ring(m_.vv_range(v).begin(), m_.vv_range(v).end());
    const int j = best_aligned(m_, v, ring, d_.point(up) - pv,
                               [&](VertexHandle n) { return state(n) != SnapState::Free; });
    if (j < 0) return false;
    const Vec3& pj = m_.point(ring[j]);
    const double reach = (pj - pv).norm();
    // The D vertices on the way from v towards its snapped neighbour, and the field there.
    std::vector<int> path{up};
    while (path.size() < 64 && (d_.point(path.back()) - pv).norm() < reach) {
      const int next = step_towards(path.back(), pj);
      if (next < 0) break;
      path.push_back(next);
    }
    const double start = field_.at(ctx_.link_of(v)), end = field_.at(ctx_.link_of(ring[j]));
    for (std::size_t k = 0; k < path.size(); ++k) {
      const Vec3& pw = d_.point(path[k]);
      if ((pw - pv).norm() > 0.5 * reach) break;
      const double c = field_.at_vertex(path[k]);
      const double before = k ? field_.at_vertex(path[k - 1]) : start;
      const double after = k + 1 < path.size() ? field_.at_vertex(path[k + 1]) : end;
      if (!(c > before && c >= after)) continue;
      // A corner must stand out at every scale among the D vertices around it.
      std::vector<int> around;
      for (auto n : d_.mesh().vv_range(VertexHandle(path[k]))) around.push_back(n.idx());
      if (!field_.persistent_maximum(path[k], around)) continue;
      if (sampled(path[k], ring)) return false;  // another vertex holds this corner already
      const LinkPoint corner = link_of_domain_vertex(d_, path[k]);
      return move_vertex(ctx_, v, [&](const RingView&) { return std::optional(corner); }) ==
             RelaxOutcome::Moved;
    }
    return false;
  }

  SnapState state(VertexHandle v) const {
    return v.idx() < static_cast<int>(state_.size()) ? state_[v.idx()] : SnapState::Free;
  }
  void set_state(VertexHandle v, SnapState s) {
    if (v.idx() >= static_cast<int>(state_.size())) state_.resize(v.idx() + 1);
    state_[v.idx()] = s;
  }

 private:
  // The D neighbour of w that heads most directly to `target` and comes closer to it.
  int step_towards(int w, const Vec3& target) const {
    const Mesh& dm = d_.mesh();
    const Vec3& pw = d_.point(w);
    const Vec3 dir = target - pw;
    int best = -1;
    double best_cos = 0.7;  // within ~45 degrees of the way, or the path wanders off
    for (auto n : dm.vv_range(VertexHandle(w))) {
      const Vec3 e = dm.point(n) - pw;
      const double c = OpenMesh::dot(e, dir) / (e.norm() * dir.norm());
      if (c > best_cos && (dm.point(n) - target).norm() < dir.norm()) best_cos = c, best = n.idx();
    }
    return best;
  }

  bool sampled(int d_vertex, const std::vector<VertexHandle>& ring) const {
    for (auto n : ring)
      if (domain_vertex_of(d_, ctx_.link_of(n)) == d_vertex) return true;
    return false;
  }

  RemeshContext& ctx_;
  const Domain& d_;
  Mesh& m_;
  const CurvatureField& field_;
  std::vector<SnapState> state_;
};

}  // namespace

SnapReport Remesher::snap_features(const SnapOptions& options) {
  SnapReport report;
  const CurvatureField field(domain_, options.filter_levels);
  RemeshContext ctx = context();
  Snapper snapper(ctx, field);
  auto live = [&](VertexHandle v) { return !mesh_.status(v).deleted() && !mesh_.is_isolated(v); };
  // A vertex on the skeleton already (D's boundary, or given features) counts as snapped.
  for (auto v : mesh_.vertices())
    if (skeleton_->role(v) != SkeletonRole::Free) snapper.set_state(v, SnapState::OnEdge);

  for (report.rounds_2d = 0; report.rounds_2d < options.max_rounds;) {
    ++report.rounds_2d;
    std::size_t snapped = 0;
    for (auto v : mesh_.vertices())
      if (live(v) && snapper.state(v) == SnapState::Free && snapper.snap_to_edge(v)) {
        snapper.set_state(v, SnapState::OnEdge);
        ++snapped;
      }
    for (auto v : mesh_.vertices())
      if (live(v) && snapper.state(v) == SnapState::Free) relax_vertex(ctx, v);
    dynamic_.end(Op::Move);
    report.snapped_to_edge += snapped;
    if (snapped == 0) break;
  }
  for (report.rounds_1d = 0; report.rounds_1d < options.max_rounds;) {
    ++report.rounds_1d;
    std::size_t cornered = 0;
    for (auto v : mesh_.vertices())
      if (live(v) && snapper.state(v) == SnapState::OnEdge && !mesh_.is_boundary(v) &&
          snapper.snap_to_corner(v)) {
        snapper.set_state(v, SnapState::OnCorner);
        ++cornered;
      }
    dynamic_.end(Op::Move);
    report.snapped_to_corner += cornered;
    if (cornered == 0) break;
  }

  // Seed the skeleton. D's bones: the persistent ridges of the field (edges whose midpoint
  // stands above the vertices beside it at every filter level: threshold-free); its corners: the
  // snapped corners. M's skeleton then follows from the link by reachability (3.3.3), so the
  // snapped vertices on a ridge become bone chains.
  SkeletonSpec ridges;
  {
    const Mesh& dm = domain_.mesh();
    for (auto e : dm.edges()) {
      const auto h = dm.halfedge_handle(e, 0);
      const int a = dm.from_vertex_handle(h).idx(), b = dm.to_vertex_handle(h).idx();
      if (field.persistent_ridge(a, b)) ridges.bone_edges.emplace_back(a, b);
    }
    report.gap_edges = close_ridge_gaps(dm, field, ridges.bone_edges);
  }
  // Seeding is a skeleton edit: its recovery (skeleton_recovery.h) places vertices on ridges M
  // does not follow yet and makes the alignment flips (edges crossing a ridge between two of its
  // vertices flipped onto it).
  SkeletonSpec add = ridges;
  for (auto v : mesh_.vertices())
    if (live(v) && snapper.state(v) == SnapState::OnCorner) {
      const int dv = domain_vertex_of(domain_, link(v));
      if (dv >= 0) add.corners.push_back(dv);
    }
  report.alignment_flips = edit_skeleton(add, {}).alignment_flips;
  report.bone_edges = domain_skeleton_->feature_spec().bone_edges.size();
  return report;
}

}  // namespace dynremesh
