#include "core/remesher.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <sstream>

#include "core/dcm.h"
#include "core/errors.h"
#include "core/relaxation.h"
#include "core/sizing_field.h"

namespace dynremesh {

Mesh compact_copy(const Mesh& m) {
  Mesh out;
  std::vector<VertexHandle> map(m.n_vertices());
  for (auto v : m.vertices()) map[v.idx()] = out.add_vertex(m.point(v));
  for (auto f : m.faces()) {
    std::vector<VertexHandle> corners;
    for (auto v : f.vertices()) corners.push_back(map[v.idx()]);
    out.add_face(corners);
  }
  return out;
}

namespace {
LinkProperty add_link_property(Mesh& mesh) {
  LinkProperty link;
  mesh.add_property(link, "link");
  return link;
}
}  // namespace

Remesher::Remesher(Domain domain, Mesh m, RemeshParams params, Private)
    : domain_(std::move(domain)),
      mesh_(compact_copy(m)),
      params_(std::move(params)),
      link_(add_link_property(mesh_)),
      dynamic_(mesh_, hub_),
      link_upkeep_(mesh_, link_),
      recorder_(mesh_) {
  params_.targets.validate();
  if (params_.sizing && params_.sizing->size() != domain_.mesh().n_vertices()) {
    std::ostringstream msg;
    msg << "the sizing field has " << params_.sizing->size() << " values but D has "
        << domain_.mesh().n_vertices() << " vertices";
    throw InputError(msg.str());
  }
}

Remesher::Remesher(Mesh domain, RemeshParams params)
    : Remesher(Domain(domain), domain, std::move(params), Private{}) {
  for (auto v : mesh_.vertices())
    mesh_.property(link_, v) = link_of_domain_vertex(domain_, v.idx());
  register_clients();
  skeleton_->init_identity();
  init_identity_coverage();
}

Remesher::Remesher(Mesh domain, Mesh m0, const std::vector<LinkPoint>& link, RemeshParams params)
    : Remesher(Domain(std::move(domain)), std::move(m0), std::move(params), Private{}) {
  if (link.size() != mesh_.n_vertices()) {
    std::ostringstream msg;
    msg << "link has " << link.size() << " points but M0 has " << mesh_.n_vertices() << " vertices";
    throw InputError(msg.str());
  }
  for (auto v : mesh_.vertices()) {
    const LinkPoint& lp = link[v.idx()];
    if (!is_valid_link(domain_, lp, 1e-9)) {
      std::ostringstream msg;
      msg << "link point of M0 vertex " << v.idx() << " is invalid (face " << lp.face
          << ", barycentrics " << lp.bary << ")";
      throw InputError(msg.str());
    }
    mesh_.property(link_, v) = normalized(lp);
    mesh_.set_point(v, lift(domain_, mesh_.property(link_, v)));
  }
  register_clients();
  skeleton_->classify_from_link();
  init_coverage_from_link();
}

Remesher::~Remesher() = default;

void Remesher::register_clients() {
  domain_skeleton_ = std::make_unique<DomainSkeleton>(domain_, params_.skeleton);
  skeleton_ = std::make_unique<Skeleton>(mesh_, domain_, *domain_skeleton_, link_);
  valence_ = std::make_unique<ValenceStore>(mesh_);
  coverage_ = std::make_unique<CoverageStore>(mesh_);
  cache_ = std::make_unique<LocalParamCache>(mesh_, domain_, params_.local_param);
  // The link comes first (the skeleton reads a split vertex's link in post_split), then the
  // skeleton, whose vetoes stop an operation before any client that records state for it
  // (LinkUpkeep records nothing in pre). Otherwise order does not matter.
  hub_.register_callee(&link_upkeep_);
  hub_.register_callee(skeleton_.get());
  // The region's vetoes, like the skeleton's, come before any client that records state.
  if (!params_.region.empty()) {
    region_ = std::make_unique<RegionGuard>(mesh_, domain_, link_, params_.region);
    hub_.register_callee(region_.get());
  }
  hub_.register_callee(valence_.get());
  hub_.register_callee(coverage_.get());
  hub_.register_callee(cache_.get());
  hub_.register_callee(&recorder_);
}

void Remesher::init_identity_coverage() {
  // M = D: each M triangle covers exactly its own D triangle.
  for (auto f : mesh_.faces()) coverage_->set(f, Coverage{{f.idx()}, domain_.area(f.idx())});
}

void Remesher::init_coverage_from_link() {
  // For a given M0, measure every triangle in a local parameterization around its corners.
  for (auto f : mesh_.faces()) {
    std::vector<VertexHandle> corners(f.vertices().begin(), f.vertices().end());
    std::vector<LinkPoint> points;
    Vec3 center(0, 0, 0);
    for (auto v : corners) {
      points.push_back(mesh_.property(link_, v));
      center += mesh_.point(v) / 3.0;
    }
    const int start[1] = {points[0].face};
    auto built = build_local_param(domain_, center, start, {}, points, params_.local_param);
    Coverage c;
    if (built.param) {
      Vec2 tri[3];
      bool mapped = true;
      for (int k = 0; k < 3; ++k) {
        auto p = built.param->map(domain_, mesh_.property(link_, corners[k]));
        if (!p)
          mapped = false;
        else
          tri[k] = *p;
      }
      if (mapped) measure_coverage(domain_, *built.param, tri, c);
    }
    if (c.faces.empty()) c.area = mesh_.calc_face_area(f);  // fallback: M's own area
    coverage_->set(f, std::move(c));
  }
}

RemeshContext Remesher::context() {
  RemeshContext ctx{domain_, mesh_,     link_,   dynamic_, *coverage_,
                    *cache_, *valence_, params_, {},       0.0};
  ctx.skeleton = skeleton_.get();
  return ctx;
}

void Remesher::edit_skeleton(const SkeletonSpec& add, const SkeletonSpec& remove) {
  // Validate both lists before changing anything.
  const DomainSkeleton added(domain_, add), removed(domain_, remove);
  const Mesh& dm = domain_.mesh();
  auto edge_of = [&](const std::pair<int, int>& ab) {
    return dm.edge_handle(dm.find_halfedge(VertexHandle(ab.first), VertexHandle(ab.second)));
  };
  for (const auto& ab : remove.bone_edges)
    if (!dm.is_boundary(edge_of(ab))) domain_skeleton_->set_bone(edge_of(ab), false);
  for (int v : remove.corners) domain_skeleton_->set_user_corner(v, false);
  for (const auto& ab : add.bone_edges) domain_skeleton_->set_bone(edge_of(ab), true);
  for (int v : add.corners) domain_skeleton_->set_user_corner(v, true);
  params_.skeleton = domain_skeleton_->feature_spec();
  skeleton_->classify_from_link();
  converged_ = false;
}

void Remesher::set_targets(const EdgeTargets& targets) {
  targets.validate();
  params_.targets = targets;
  converged_ = false;
}

ChangeSet Remesher::step() {
  recorder_.begin();
  cache_->reset_stats();
  RemeshContext ctx = context();
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  split_long_edges(ctx);
  const auto t1 = Clock::now();
  collapse_short_edges(ctx);
  const auto t2 = Clock::now();
  flip_edges(ctx);
  const auto t3 = Clock::now();
  for (std::size_t i = 0; i < mesh_.n_vertices(); ++i) relax_vertex(ctx, VertexHandle(int(i)));
  dynamic_.end(Op::Move);
  if (params_.sliver_angle > 0) remove_slivers(ctx, params_.sliver_angle);
  const auto t4 = Clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  spdlog::debug(
      "iteration {} timing: split {:.0f} ms, collapse {:.0f} ms, flip {:.0f} ms, relax {:.0f} ms",
      iteration_ + 1, ms(t0, t1), ms(t1, t2), ms(t2, t3), ms(t3, t4));

  ChangeSet cs = recorder_.finish();
  cs.iteration = ++iteration_;
  cs.counts = ctx.counts;
  cs.counts.cache_hits = cache_->stats().hits;
  cs.counts.cache_misses = cache_->stats().misses;
  cs.counts.param_failures = cache_->stats().failures;
  cs.max_relaxation = ctx.max_relaxation;
  cs.num_vertices = num_vertices();
  cs.num_faces = num_faces();
  converged_ = !cs.topology_changed() &&
               cs.max_relaxation <= params_.convergence_tolerance * params_.targets.target();
  spdlog::debug(
      "iteration {}: {} faces, {} splits, {} collapses, {} flips, {} moves ({} vetoed, {} "
      "skipped), cache {} hits {} misses {} failures, max move {:.3g}",
      cs.iteration, cs.num_faces, cs.counts.splits, cs.counts.collapses, cs.counts.flips,
      cs.counts.moves, cs.counts.vetoed_moves, cs.counts.skipped_vertices, cs.counts.cache_hits,
      cs.counts.cache_misses, cs.counts.param_failures, cs.max_relaxation);
  return cs;
}

RelaxOutcome Remesher::relax(VertexHandle v) {
  RemeshContext ctx = context();
  return relax_vertex(ctx, v);
}

RelaxOutcome Remesher::move(VertexHandle v, const MoveChooser& choose) {
  RemeshContext ctx = context();
  return move_vertex(ctx, v, choose);
}

RelaxOutcome Remesher::relax(VertexHandle v, const LocalParam& param) {
  RemeshContext ctx = context();
  return relax_vertex_in(ctx, v, param);
}

RelaxOutcome Remesher::move(VertexHandle v, const MoveChooser& choose, const LocalParam& param,
                            bool strict_fold_test) {
  RemeshContext ctx = context();
  ctx.strict_fold_test = strict_fold_test;
  return move_vertex_in(ctx, v, param, choose);
}

int Remesher::run(const RunOptions& options) {
  int done = 0;
  while (done < options.max_iterations) {
    if (options.cancel && options.cancel->load()) break;
    ChangeSet cs = step();
    ++done;
    if (options.progress) options.progress(cs);
    if (options.until_converged && converged_) break;
  }
  return done;
}

std::size_t Remesher::num_vertices() const {
  std::size_t n = 0;
  for (auto v : mesh_.vertices()) (void)v, ++n;
  return n;
}

std::size_t Remesher::num_faces() const {
  std::size_t n = 0;
  for (auto f : mesh_.faces()) (void)f, ++n;
  return n;
}

Mesh Remesher::result() const { return compact_copy(mesh_); }

}  // namespace dynremesh
