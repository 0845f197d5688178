#include "core/dcm.h"

#include "core/relaxation.h"

namespace dynremesh {

namespace {

double edge_length(const Mesh& m, EdgeHandle e) { return m.calc_edge_length(e); }

int sqr(int x) { return x * x; }

// Relax the vertex an operation touched (unless done already) and flip-test the edges around
// it (thesis 3.2).
void settle(RemeshContext& ctx, VertexHandle v, bool relax = true) {
  if (ctx.mesh.status(v).deleted()) return;
  if (relax) relax_vertex(ctx, v);
  std::vector<EdgeHandle> around;
  for (auto e : ctx.mesh.ve_range(v)) around.push_back(e);
  for (auto e : around)
    if (!ctx.mesh.status(e).deleted()) try_flip(ctx, e);
}

}  // namespace

bool flip_improves_valence(const RemeshContext& ctx, EdgeHandle e) {
  const auto h = ctx.mesh.halfedge_handle(e, 0);
  const VertexHandle a = ctx.mesh.from_vertex_handle(h), b = ctx.mesh.to_vertex_handle(h);
  const VertexHandle c = ctx.mesh.to_vertex_handle(ctx.mesh.next_halfedge_handle(h));
  const VertexHandle d = ctx.mesh.to_vertex_handle(
      ctx.mesh.next_halfedge_handle(ctx.mesh.opposite_halfedge_handle(h)));
  auto excess = [&](VertexHandle v, int delta) {
    return sqr(ctx.valence.valence(v) + delta - ctx.valence.target(v));
  };
  const int before = excess(a, 0) + excess(b, 0) + excess(c, 0) + excess(d, 0);
  const int after = excess(a, -1) + excess(b, -1) + excess(c, 1) + excess(d, 1);
  return after < before;
}

bool flip_keeps_geometry(const RemeshContext& ctx, EdgeHandle e) {
  const auto h = ctx.mesh.halfedge_handle(e, 0);
  const VertexHandle a = ctx.mesh.from_vertex_handle(h), b = ctx.mesh.to_vertex_handle(h);
  const VertexHandle c = ctx.mesh.to_vertex_handle(ctx.mesh.next_halfedge_handle(h));
  const VertexHandle d = ctx.mesh.to_vertex_handle(
      ctx.mesh.next_halfedge_handle(ctx.mesh.opposite_halfedge_handle(h)));
  const Vec3 &pa = ctx.mesh.point(a), &pb = ctx.mesh.point(b), &pc = ctx.mesh.point(c),
             &pd = ctx.mesh.point(d);
  // (a, b, c) and (b, a, d) become (c, a, d) and (c, d, b).
  if (!faces_like_domain(ctx, pc, pa, pd, c, a, d)) return false;
  if (!faces_like_domain(ctx, pc, pd, pb, c, d, b)) return false;
  const Vec3 n1 = triangle_normal_unnormalized(pc, pa, pd);
  const Vec3 n2 = triangle_normal_unnormalized(pc, pd, pb);
  return OpenMesh::dot(n1, n2) > 0;
}

bool try_flip(RemeshContext& ctx, EdgeHandle e) {
  if (ctx.mesh.is_boundary(e) || !ctx.mesh.is_flip_ok(e)) return false;
  if (!flip_improves_valence(ctx, e) || !flip_keeps_geometry(ctx, e)) return false;
  if (!ctx.dynamic.flip(e)) return false;
  ++ctx.counts.flips;
  return true;
}

void split_long_edges(RemeshContext& ctx) {
  const double eps_max = ctx.params.targets.eps_max;
  // Only the edges that exist now: a new half whose vertex could not be relaxed yet would
  // otherwise be split again and again within one pass. Long halves wait for the next iteration.
  const std::size_t edges_before = ctx.mesh.n_edges();
  for (std::size_t i = 0; i < edges_before; ++i) {
    const EdgeHandle e(static_cast<int>(i));
    if (ctx.mesh.status(e).deleted() || edge_length(ctx.mesh, e) <= eps_max) continue;
    const auto h = ctx.mesh.halfedge_handle(e, 0);
    const VertexHandle parent = ctx.mesh.from_vertex_handle(h);
    if (!ctx.dynamic.split(e, parent)) continue;
    const VertexHandle created = ctx.dynamic.data().new_vertex;
    if (relax_vertex(ctx, created) != RelaxOutcome::Moved) {
      // The new vertex could not leave its parent (no valid local map this time): undo the split
      // rather than leave degenerate triangles for the next operations to trip over.
      const auto back = ctx.mesh.find_halfedge(created, parent);
      if (back.is_valid() && ctx.dynamic.collapse(back)) continue;
    }
    ++ctx.counts.splits;
    settle(ctx, created, /*relax=*/false);
  }
  ctx.dynamic.end(Op::Split);
}

bool collapse_allowed(RemeshContext& ctx, HalfedgeHandle h) {
  Mesh& m = ctx.mesh;  // is_collapse_ok is not const in OpenMesh
  const VertexHandle from = m.from_vertex_handle(h), to = m.to_vertex_handle(h);
  // D's boundary is kept: a boundary vertex may only slide into a boundary neighbour along the
  // boundary.
  if (m.is_boundary(from) && !m.is_boundary(m.edge_handle(h))) return false;
  if (!m.is_collapse_ok(h)) return false;
  const Vec3& pt = m.point(to);
  const double eps_max = ctx.params.targets.eps_max;
  // No edge may become longer than eps_max, unless it was already that long (a vertex that sits
  // on its parent after a split collapses back without changing any length).
  const Vec3& pf = m.point(from);
  for (auto n : m.vv_range(from)) {
    if (n == to) continue;
    const double now = (m.point(n) - pt).norm();
    if (now > eps_max && now > (m.point(n) - pf).norm()) return false;
  }
  // Every face that survives around `from` must keep facing like D with `to` in its place.
  for (auto hh : m.voh_range(from)) {
    if (m.is_boundary(hh)) continue;
    const VertexHandle a = m.to_vertex_handle(hh);
    const VertexHandle b = m.to_vertex_handle(m.next_halfedge_handle(hh));
    if (a == to || b == to) continue;
    if (!faces_like_domain(ctx, pt, m.point(a), m.point(b), to, a, b)) return false;
  }
  return true;
}

void collapse_short_edges(RemeshContext& ctx) {
  const double eps_min = ctx.params.targets.eps_min;
  const std::size_t edges_before = ctx.mesh.n_edges();
  for (std::size_t i = 0; i < edges_before; ++i) {
    const EdgeHandle e(static_cast<int>(i));
    if (ctx.mesh.status(e).deleted() || edge_length(ctx.mesh, e) >= eps_min) continue;
    // Remove the endpoint whose removal helps the valences most: the lower-valence one keeps the
    // fan balanced (its neighbours move to the other endpoint).
    HalfedgeHandle h0 = ctx.mesh.halfedge_handle(e, 0), h1 = ctx.mesh.halfedge_handle(e, 1);
    if (ctx.valence.valence(ctx.mesh.from_vertex_handle(h1)) <
        ctx.valence.valence(ctx.mesh.from_vertex_handle(h0)))
      std::swap(h0, h1);
    HalfedgeHandle chosen;
    if (collapse_allowed(ctx, h0)) {
      chosen = h0;
    } else if (collapse_allowed(ctx, h1)) {
      chosen = h1;
    } else {
      continue;
    }
    const VertexHandle kept = ctx.mesh.to_vertex_handle(chosen);
    if (!ctx.dynamic.collapse(chosen)) continue;
    ++ctx.counts.collapses;
    settle(ctx, kept);
  }
  ctx.dynamic.end(Op::Collapse);
}

void flip_edges(RemeshContext& ctx) {
  for (std::size_t i = 0; i < ctx.mesh.n_edges(); ++i) {
    const EdgeHandle e(static_cast<int>(i));
    if (!ctx.mesh.status(e).deleted()) try_flip(ctx, e);
  }
  ctx.dynamic.end(Op::Flip);
}

}  // namespace dynremesh
