#include "core/remesher.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/container/small_vector.hpp>
#include <chrono>
#include <cmath>
#include <mutex>
#include <sstream>
#include <string>
#include <utility>

#include "core/active_elements.h"
#include "core/dcm.h"
#include "core/errors.h"
#include "core/fold_split.h"
#include "core/region_param.h"
#include "core/relaxation.h"
#include "core/relaxation_classes.h"
#include "core/relaxation_parts.h"
#include "core/sizing_field.h"
#include "core/skeleton_recovery.h"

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
      recorder_(mesh_),
      counts_(mesh_),
      focus_members_(mesh_, link_),
      split_origins_base_(mesh_.n_vertices()) {
  params_.targets.validate();
  params_.active_set.validate();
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
  reserve_for_region();  // before the coverage is filled in: moving empty sets is cheap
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
  reserve_for_region();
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
  nearest_ = std::make_unique<DomainNearest>(domain_);
  // The link comes first (the skeleton reads a split vertex's link in post_split), then the
  // skeleton, whose vetoes stop an operation before any client that records state for it
  // (LinkUpkeep records nothing in pre). Otherwise order does not matter.
  hub_.register_callee(&link_upkeep_);
  hub_.register_callee(&focus_members_);  // reads the link LinkUpkeep has just set
  hub_.register_callee(skeleton_.get());
  // The region's vetoes, like the skeleton's, come before any client that records state. It is
  // registered even without a region so that set_region() can add one later in this place.
  region_ = std::make_unique<RegionGuard>(mesh_, domain_, link_, params_.region);
  hub_.register_callee(region_.get());
  hub_.register_callee(valence_.get());
  hub_.register_callee(coverage_.get());
  hub_.register_callee(cache_.get());
  hub_.register_callee(&recorder_);
  hub_.register_callee(&counts_);
  if (params_.active_set.enabled) {
    active_set_ = std::make_unique<ActiveSet>(mesh_, params_.active_set, [this](VertexHandle v) {
      const double l = params_.targets.target();
      return params_.sizing ? l * band_scale(params_, domain_, link(v)) : l;
    });
    hub_.register_callee(active_set_.get());
  }
}

void Remesher::reserve_for_region() {
  // A region's steps grow M by a few faces at a time, and the first of them past the capacity of
  // M's arrays moves every element of every property (OpenMesh grows them as std::vectors): on
  // igea with a 1717-face ball that was one step of 0.2-0.3 s among steps of 5 ms, a stall in an
  // interactive session. So M gets room for the region to be remeshed twice over at its target
  // (more faces where the target is finer than D) when the region is chosen, not mid-step.
  if (params_.region.empty()) return;
  const double ratio = domain_.mean_edge_length() / params_.targets.target();
  const double grow = 2.0 * static_cast<double>(region_faces(domain_, params_.region).size()) *
                      std::max(1.0, ratio * ratio);
  const auto faces = mesh_.n_faces() + static_cast<std::size_t>(grow) + 64;
  mesh_.reserve(mesh_.n_vertices() + (faces - mesh_.n_faces()) / 2 + 1,
                mesh_.n_edges() + 3 * (faces - mesh_.n_faces()) / 2 + 1, faces);
}

void Remesher::init_identity_coverage() {
  // M = D: each M triangle covers exactly its own D triangle.
  for (auto f : mesh_.faces()) coverage_->set(f, Coverage{{f.idx()}, domain_.area(f.idx()), {1.0}});
}

void Remesher::init_coverage_from_link() {
  // For a given M0, measure every triangle in a local parameterization around its corners.
  for (auto f : mesh_.faces()) measure_face_coverage(f);
}

Coverage Remesher::face_coverage(FaceHandle f) const {
  std::vector<LinkPoint> points;
  Vec3 center(0, 0, 0);
  for (auto v : mesh_.fv_range(f)) {
    points.push_back(mesh_.property(link_, v));
    center += mesh_.point(v) / 3.0;
  }
  auto measure_in = [&](const LocalParam& param, Coverage& c) {
    Vec2 tri[3];
    for (int k = 0; k < 3; ++k) {
      auto p = param.map(domain_, points[k]);
      if (!p) return false;
      tri[k] = *p;
    }
    measure_coverage(domain_, param, tri, c);
    return true;
  };
  Coverage c;
  bool measured = cache_->fixed() && measure_in(*cache_->fixed(), c);
  if (!measured) {
    const int start[1] = {points[0].face};
    // No circle after a fold here: a face whose map folds keeps the fallback below.
    LocalParamOptions options = params_.local_param;
    options.circle_on_first_fold = false;
    auto built = build_local_param(domain_, center, start, {}, points, options);
    if (built.param) measured = measure_in(*built.param, c);
  }
  if (c.faces.empty()) c.area = mesh_.calc_face_area(f);  // fallback: M's own area
  return c;
}

void Remesher::measure_face_coverage(FaceHandle f) { coverage_->set(f, face_coverage(f)); }

void Remesher::pause_coverage() { coverage_->pause(); }

void Remesher::measure_all_coverage(int threads) {
  coverage_->resume();
  // Each face is measured in a map of its own: concurrently, then stored in face order.
  const std::vector<FaceHandle> faces(mesh_.faces().begin(), mesh_.faces().end());
  std::vector<Coverage> measured(faces.size());
  for_each_concurrently(faces.size(), threads,
                        [&](std::size_t k) { measured[k] = face_coverage(faces[k]); });
  for (std::size_t k = 0; k < faces.size(); ++k) coverage_->set(faces[k], std::move(measured[k]));
}

void Remesher::measure_merged_coverage() {
  std::vector<FaceHandle> faces = coverage_->take_merged();
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  for (auto f : faces)
    if (!mesh_.status(f).deleted()) measure_face_coverage(f);
}

Remesher::DomainMoveReport Remesher::move_domain(std::span<const int> vertices,
                                                 std::span<const Vec3> positions) {
  DomainMoveReport report;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < vertices.size() && i < positions.size(); ++i)
    if (vertices[i] >= 0 && std::size_t(vertices[i]) < domain_.mesh().n_vertices() &&
        domain_.point(vertices[i]) != positions[i])
      ++moved;
  if (focus_reference_.empty()) {  // the first move: D as it was is every face's reference
    focus_reference_.resize(domain_.num_faces());
    for (int f = 0; f < domain_.num_faces(); ++f)
      focus_reference_[f] = domain_.squared_edge_lengths(f);
  }
  DomainChange change;
  change.threads = default_threads(params_.threads);
  change.changed_faces = domain_.move_vertices(vertices, positions);  // validates first
  if (!change.changed_faces.empty()) nearest_->domain_moved();        // its tree holds D as it was
  focus_on({});  // an edit always puts the steps in focus mode, even an identity edit
  recorder_.begin();
  if (!change.changed_faces.empty()) {
    change.face_changed.assign(domain_.num_faces(), 0);
    for (int f : change.changed_faces) change.face_changed[f] = 1;
    if (change.changed_faces != last_moved_faces_) {
      last_moved_faces_ = change.changed_faces;
      ++moved_set_;
    }
    change.moved_set = moved_set_;
    // The link is kept: the M vertices over moved faces follow D.
    for (auto v : mesh_.vertices()) {
      const LinkPoint& lp = mesh_.property(link_, v);
      if (!change.changed(lp.face)) continue;
      const Vec3 p = lift(domain_, lp);
      change.shifts.push_back(p - mesh_.point(v));
      mesh_.set_point(v, p);
      change.relifted.push_back(v);
    }
    std::vector<int> strained = strained_faces(change.changed_faces);
    report.strained_faces = strained.size();
    add_folded_faces(change.relifted, strained);
    {
      std::vector<char> is_strained(domain_.num_faces(), 0);
      for (int f : strained) is_strained[f] = 1;
      for (auto v : change.relifted)
        if (is_strained[mesh_.property(link_, v).face]) change.strained_relifted.push_back(v);
    }
    const ParamCacheStats before = cache_->stats();
    dynamic_.domain_moved(change);
    report.dropped_maps = cache_->stats().dropped_maps - before.dropped_maps;
    report.kept_maps = cache_->stats().kept_maps - before.kept_maps;
    // Covered areas follow D's areas through their shares, which is what measuring them again in
    // the maps they were measured in would give (those maps' 2D positions did not change); the
    // faces the steps work on are measured again by the relaxation anyway.
    for (auto f : coverage_->take_stale()) {
      if (coverage_->rescale(f, domain_)) {
        ++report.rescaled_faces;
      } else {
        measure_face_coverage(f);
        ++report.remeasured_faces;
      }
    }
    focus_on(strained);
    converged_ = false;
  }
  report.changes = recorder_.finish();
  report.changes.iteration = iteration_;
  report.changes.num_vertices = num_vertices();
  report.changes.num_faces = num_faces();
  report.moved_vertices = moved;
  report.changed_faces = change.changed_faces.size();
  spdlog::debug(
      "D moved: {} vertices, {} faces ({} strained into focus); {} M vertices re-lifted, {} maps "
      "kept, {} dropped; {} covered areas rescaled, {} measured again",
      moved, report.changed_faces, report.strained_faces, report.changes.vertices_moved.size(),
      report.kept_maps, report.dropped_maps, report.rescaled_faces, report.remeasured_faces);
  return report;
}

std::vector<int> Remesher::strained_faces(const std::vector<int>& moved) {
  // Against the shape the face had when it was last focused, not before this move: many small
  // strains of a slow drag add up until the face is relaxed again.
  std::vector<int> out;
  const double tolerance = params_.focus_tolerance();
  for (int f : moved) {
    if (tolerance >= 0 &&
        strain_within(domain_.squared_edge_lengths(f), focus_reference_[f], tolerance))
      continue;
    out.push_back(f);
    focus_reference_[f] = domain_.squared_edge_lengths(f);
  }
  return out;
}

void Remesher::add_folded_faces(const std::vector<VertexHandle>& relifted,
                                std::vector<int>& focus) const {
  // The strain sees each D face alone, not how D bends between faces: an M triangle that now
  // faces against D under a corner (the fold test of every move) brings its corners' link faces
  // into focus whatever their strain, so the steps mend it.
  std::vector<char> seen(mesh_.n_faces(), 0);
  std::vector<FaceHandle> faces;
  for (auto v : relifted)
    for (auto f : mesh_.vf_range(v))
      if (!seen[f.idx()]) {
        seen[f.idx()] = 1;
        faces.push_back(f);
      }
  // The tests read only: concurrently, one slot per face; the focus grows in the order the faces
  // were met, as before.
  std::vector<char> folded(faces.size(), 0);
  for_each_chunk(faces.size(), 1024, default_threads(params_.threads),
                 [&](std::size_t, std::size_t begin, std::size_t end) {
                   for (std::size_t i = begin; i < end; ++i) {
                     auto it = mesh_.cfv_iter(faces[i]);
                     const VertexHandle a = *it, b = *++it, d = *++it;
                     folded[i] = !faces_like_domain(domain_, mesh_.point(a), mesh_.point(b),
                                                    mesh_.point(d), link(a), link(b), link(d));
                   }
                 });
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!folded[i]) continue;
    for (auto u : mesh_.fv_range(faces[i])) focus.push_back(link(u).face);
  }
}

void Remesher::focus_on(std::span<const int> d_faces) {
  focus_faces_.resize(domain_.num_faces(), 0);
  for (int f : d_faces) {
    if (f < 0 || f >= domain_.num_faces())
      throw InputError("focus: D face " + std::to_string(f) + " is out of range [0, " +
                       std::to_string(domain_.num_faces()) + ")");
    focus_faces_[f] = 1;
  }
  if (!d_faces.empty()) converged_ = false;
  focused_ = true;
  focus_members_.faces_changed(&focus_faces_);
}

void Remesher::reset_focus() {
  focused_ = false;
  focus_faces_.clear();
  focus_members_.faces_changed(nullptr);
  converged_ = false;
  if (!params_.region.empty()) focus_on(region_faces(domain_, params_.region));
}

void Remesher::set_focus_rings(int rings) {
  if (rings < 0) throw InputError("focus rings must not be negative");
  focus_rings_ = rings;
}

std::vector<char> Remesher::with_focus_rings(std::vector<VertexHandle> front) const {
  std::vector<char> marked(mesh_.n_vertices(), 0);
  for (auto v : front) marked[v.idx()] = 1;
  mark_rings(mesh_, std::move(front), focus_rings_, marked);
  return marked;
}

std::vector<char> Remesher::vertices_over(const std::vector<char>& d_faces) const {
  std::vector<VertexHandle> front;
  for (auto v : mesh_.vertices())
    if (d_faces[mesh_.property(link_, v).face]) front.push_back(v);
  return with_focus_rings(std::move(front));
}

std::vector<char> Remesher::active_vertices() const {
  std::vector<char> active = with_focus_rings(focus_members_.members());
  // With a region, a vertex outside it never changes (RegionGuard), so none is active. Otherwise
  // the steps plan moves, flips and mendings in the focus' rings outside for the guard to refuse,
  // every step and every pass: the input's own slivers there were retried by each sliver pass
  // (bunny, a ball of 0.05 x the diagonal, 10 steps: the mending was a third of the steps'
  // instructions; the steps took 0.35 s, now 0.08 s, and M is the same to the byte).
  if (!params_.region.empty())
    for (int v : marked_ids(active))
      if (!region_->inside(VertexHandle(v))) active[v] = 0;
  return active;
}

bool Remesher::in_focus(VertexHandle v) const {
  if (mesh_.status(v).deleted()) return false;
  if (!focused_) return true;  // as focus_vertices: all of M
  if (!params_.region.empty() && !region_->inside(v)) return false;
  auto over_focus = [&](VertexHandle u) {
    return focus_faces_[static_cast<std::size_t>(mesh_.property(link_, u).face)] != 0;
  };
  // Breadth first out to focus_rings_ edges, stopping at the first vertex over a focus face
  // (within a drag's focus, v itself nearly always is one).
  boost::container::small_vector<VertexHandle, 64> seen{v};
  std::size_t ring_begin = 0;
  for (int ring = 0;; ++ring) {
    const std::size_t ring_end = seen.size();
    for (std::size_t i = ring_begin; i < ring_end; ++i)
      if (over_focus(seen[i])) return true;
    if (ring == focus_rings_) return false;
    for (std::size_t i = ring_begin; i < ring_end; ++i)
      for (auto n : mesh_.vv_range(seen[i]))
        if (std::find(seen.begin(), seen.end(), n) == seen.end()) seen.push_back(n);
    ring_begin = ring_end;
  }
}

std::vector<VertexHandle> Remesher::focus_vertices() const {
  std::vector<VertexHandle> out;
  if (!focused_) {
    for (auto v : mesh_.vertices()) out.push_back(v);
    return out;
  }
  const std::vector<char> active = active_vertices();
  for (auto v : mesh_.vertices())
    if (active[v.idx()]) out.push_back(v);
  return out;
}

std::size_t Remesher::prepare_maps(std::span<const int> d_faces) {
  std::vector<char> faces(domain_.num_faces(), 0);
  for (int f : d_faces) {
    if (f < 0 || f >= domain_.num_faces())
      throw InputError("prepare_maps: D face " + std::to_string(f) + " is out of range");
    faces[f] = 1;
  }
  const std::vector<char> marked = vertices_over(faces);
  RemeshContext ctx = context();
  const std::size_t misses = cache_->stats().misses;
  for (auto v : mesh_.vertices())
    if (marked[v.idx()]) prepare_map(ctx, v);
  return cache_->stats().misses - misses;
}

double Remesher::weight_at_identity(int d_vertex) const {
  // relaxation.cpp's neighbour weight with M = D: the covered area of a 1-ring is D's 1-ring
  // area, and the area ratio is 1.
  double w = 1.0;
  if (params_.weights == RelaxationWeights::CoveredArea) {
    w = 0;
    for (int f : domain_.vertex_faces(d_vertex)) w += domain_.area(f);
  }
  const LinkPoint lp = link_of_domain_vertex(domain_, d_vertex);
  if (params_.density) w *= params_.density(lp);
  if (params_.sizing) {
    const double s = band_scale(params_, domain_, lp);
    w /= s * s;
  }
  return w;
}

void Remesher::use_region_parameterization(std::span<const int> d_faces) {
  cache_->set_fixed(
      build_region_param(domain_, d_faces, [this](int v) { return weight_at_identity(v); }));
  region_map_wanted_ = false;                    // the fixed map is modeling's now
  if (active_set_) active_set_->activate_all();  // vertices in the region relax in a new map
}

bool Remesher::use_region_map(double max_anisotropy) {
  cache_->set_fixed(nullptr);
  region_map_wanted_ = true;
  region_map_max_anisotropy_ = max_anisotropy;
  if (params_.region.empty()) return false;
  LocalParamResult map = build_region_map(domain_, region_faces(domain_, params_.region));
  if (!map.param) {
    spdlog::info("region map: none ({}); the region relaxes in local maps",
                 status_name(map.status));
    return false;
  }
  if (std::isfinite(max_anisotropy)) {
    const double anisotropy = map_anisotropy(domain_, *map.param);
    if (!(anisotropy <= max_anisotropy)) {
      spdlog::info("region map: anisotropy {:.3f} above {:.3f}; the region relaxes in local maps",
                   anisotropy, max_anisotropy);
      return false;
    }
  }
  cache_->set_fixed(std::move(map.param));
  if (active_set_) active_set_->activate_all();  // vertices in the region relax in a new map
  return true;
}

bool Remesher::uses_region_map() const { return region_map_wanted_ && cache_->fixed(); }

RemeshContext Remesher::context() {
  RemeshContext ctx{domain_, mesh_,     link_,   dynamic_, *coverage_,
                    *cache_, *valence_, params_, {},       0.0};
  ctx.skeleton = skeleton_.get();
  ctx.nearest = nearest_.get();
  ctx.changes = &recorder_;
  ctx.split_origins = &split_origins_;
  ctx.split_origins_base = split_origins_base_;
  ctx.undone_splits = &undone_splits_;
  ctx.iteration = iteration_ + 1;
  ctx.region_map_first = uses_region_map();
  return ctx;
}

RecoveryReport Remesher::edit_skeleton(const SkeletonSpec& add, const SkeletonSpec& remove) {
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
  const SkeletonRoles before = active_set_ ? SkeletonRoles(mesh_, *skeleton_) : SkeletonRoles{};
  skeleton_->classify_from_link();
  if (active_set_) before.activate_changes(mesh_, *skeleton_, *active_set_);
  // Put vertices on the parts of the new skeleton M does not follow yet (skeleton_recovery.h).
  RemeshContext ctx = context();
  const RecoveryReport recovered = recover_skeleton(ctx, *skeleton_);
  spdlog::debug("skeleton edit: {} corners, {} bone vertices placed, {} alignment flips",
                recovered.corners_placed, recovered.bone_vertices_placed,
                recovered.alignment_flips);
  converged_ = false;
  return recovered;
}

void Remesher::set_region(const RegionSpec& region) {
  region_->set_spec(domain_, region);
  params_.region = region;
  converged_ = false;
  reserve_for_region();
  // The old region's map does not fit the new one.
  if (region_map_wanted_) use_region_map(region_map_max_anisotropy_);
  if (active_set_)  // the vertices the new region lets move (all of M when it is empty)
    for (auto v : mesh_.vertices())
      if (region_->inside(v)) active_set_->activate(v);
}

void Remesher::set_targets(const EdgeTargets& targets) {
  targets.validate();
  params_.targets = targets;
  converged_ = false;
  if (active_set_) active_set_->activate_all();  // the band changed everywhere
}

ChangeSet Remesher::step() {
  recorder_.begin();
  cache_->reset_stats();
  coverage_->track_merged(!params_.relax_after_collapse);
  RemeshContext ctx = context();
  std::vector<char> active;
  ActiveSet::Step kind = ActiveSet::Step::Full;
  if (focused_) {
    // Modeling drags: the active set narrows the focus to its seeds and their rings.
    // A probe (nothing seeded) works on all of the focus, as a full step does.
    std::vector<char> seeded;
    const ActiveSet::Step narrowed = active_set_ && params_.active_set.in_focus
                                         ? active_set_->next_step(iteration_, seeded)
                                         : ActiveSet::Step::Full;
    if (narrowed == ActiveSet::Step::Restricted || narrowed == ActiveSet::Step::Slice) {
      // The few seeded vertices are asked whether they are in focus: marking all of the focus
      // and its rings first (a drag's region, 20k vertices) cost 5 % of an update.
      active = std::move(seeded);
      for (int v : marked_ids(active)) active[v] = in_focus(VertexHandle(v));
    } else {
      active = active_vertices();
    }
    ctx.active = &active;
  } else if (active_set_) {
    kind = active_set_->next_step(iteration_, active);
    if (kind == ActiveSet::Step::Restricted || kind == ActiveSet::Step::Slice) ctx.active = &active;
  }
  ctx.incremental = focused_ || kind != ActiveSet::Step::Full;
  // A probe's passes stand for passes over all of M but visit only where something changed
  // since the last whole pass (ActiveSet::take_dcm_changes); passes over all of M (no active
  // set to restrict them) see every change made so far.
  std::vector<char> changed;
  const bool passes_where_changed =
      kind == ActiveSet::Step::Probe && active_set_->take_dcm_changes(kDcmChangeRings, changed);
  if (passes_where_changed)
    ctx.active = &changed;
  else if (active_set_ && !ctx.active)
    active_set_->forget_dcm_changes();
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  dcm_passes(ctx);
  const auto t1 = Clock::now();
  // The probe (active_set.h): what relaxing would do decides whether this step relaxes all of M
  // (then it is a full step) or only the seeds.
  if (kind == ActiveSet::Step::Probe) {
    ctx.active = nullptr;
    kind = probe(ctx, active);
    // A full step's passes see all of M (its test declares convergence): where the probe's
    // passes did not, they run again over all of M.
    if (kind == ActiveSet::Step::Full && passes_where_changed) {
      active_set_->forget_dcm_changes();
      dcm_passes(ctx);
    }
  }
  const auto t3 = Clock::now();
  relax_sweep(ctx);
  dynamic_.end(Op::Move);
  // After the sweep, when C(Delta) of every relaxed ring is fresh; before the sliver mending,
  // which cleans up the angles the splits leave.
  split_unfollowing_triangles(ctx);
  if (params_.sliver_angle > 0) remove_slivers(ctx, params_.sliver_angle);
  if (!params_.relax_after_collapse) measure_merged_coverage();
  coverage_->track_merged(false);
  const auto t4 = Clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  spdlog::debug("iteration {} timing: DCM {:.0f} ms{}, probe {:.0f} ms, relax {:.0f} ms",
                iteration_ + 1, ms(t0, t1), passes_where_changed ? " (where M changed)" : "",
                ms(t1, t3), ms(t3, t4));

  ChangeSet cs = recorder_.finish();
  cs.iteration = ++iteration_;
  cs.counts = ctx.counts;
  cs.counts.cache_hits = cache_->stats().hits;
  cs.counts.cache_misses = cache_->stats().misses;
  cs.counts.param_failures = cache_->stats().failures;
  cs.counts.fixed_map_hits = cache_->stats().fixed_hits;
  cs.max_relaxation = ctx.max_relaxation;
  cs.num_vertices = num_vertices();
  cs.num_faces = num_faces();
  for (int v : pass_vertices(ctx, mesh_.n_vertices()))
    cs.counts.active_vertices +=
        !mesh_.status(VertexHandle(v)).deleted() && ctx.is_active(VertexHandle(v));
  const bool clean = !cs.topology_changed() &&
                     cs.max_relaxation <= params_.convergence_tolerance * params_.targets.target();
  // A step the active set restricted saw only part of M: only a complete check (a full step, or
  // a whole check in slices) can tell convergence (active_set.h).
  converged_ = active_set_ && !focused_ ? active_set_->check_passed(kind, clean) : clean;
  spdlog::debug(
      "iteration {}: {} faces, {} splits, {} collapses, {} flips, {} moves ({} vetoed, {} "
      "skipped), cache {} hits {} misses {} failures, max move {:.3g}",
      cs.iteration, cs.num_faces, cs.counts.splits, cs.counts.collapses, cs.counts.flips,
      cs.counts.moves, cs.counts.vetoed_moves, cs.counts.skipped_vertices, cs.counts.cache_hits,
      cs.counts.cache_misses, cs.counts.param_failures, cs.max_relaxation);
  return cs;
}

void Remesher::dcm_passes(RemeshContext& ctx) {
  split_long_edges(ctx);
  collapse_short_edges(ctx);
  flip_edges(ctx);
  if (!params_.relax_after_collapse) measure_merged_coverage();
}

void Remesher::relax_sweep(RemeshContext& ctx) {
  const std::vector<int> vertices = pass_vertices(ctx, mesh_.n_vertices());
  if (!params_.relax_in_classes && params_.relax_parts < 2) {
    for (int v : vertices) relax_vertex(ctx, VertexHandle(v));
    return;
  }
  // The vertices the sweep relaxes (live, in a face, active), in the pass's order.
  std::vector<VertexHandle> todo;
  todo.reserve(vertices.size());
  for (int i : vertices) {
    const VertexHandle v(i);
    if (!mesh_.status(v).deleted() && !mesh_.is_isolated(v) && ctx.is_active(v)) todo.push_back(v);
  }
  if (params_.relax_in_classes) return relax_in_classes(ctx, todo);
  relax_in_parts(ctx, todo);
}

void Remesher::relax_in_parts(RemeshContext& ctx, const std::vector<VertexHandle>& todo) {
  if (todo.size() < RemeshParams::kMinPartsSweep) {
    for (auto v : todo) relax_vertex(ctx, v);
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const RelaxationParts parts = split_into_parts(mesh_, todo, params_.relax_parts);
  const auto t1 = std::chrono::steady_clock::now();
  // Plans read only their own slab's inside and its band (relaxation_parts.h); the moves go
  // through Dynamic, whose Hub clients (and the step's counts) are shared: one move at a time.
  SpinLock making;
  run_tasks_concurrently(parts.inside.size(), default_threads(params_.threads), [&](std::size_t k) {
    for (auto v : parts.inside[k]) {
      ParamCacheStats stats;
      PlannedMove plan = dynremesh::plan_relax(ctx, v, stats);
      std::lock_guard lock(making);
      cache_->add_stats(stats);
      make_planned_move(ctx, plan);
    }
  });
  const auto t2 = std::chrono::steady_clock::now();
  for (auto v : parts.band) relax_vertex(ctx, v);
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  spdlog::debug(
      "iteration {}: {} vertices relaxed in {} parts ({} in the band): split {:.1f} ms, parts "
      "{:.0f} ms, band {:.0f} ms",
      iteration_ + 1, todo.size(), parts.inside.size(), parts.band.size(), ms(t0, t1), ms(t1, t2),
      ms(t2, std::chrono::steady_clock::now()));
}

void Remesher::relax_in_classes(RemeshContext& ctx, const std::vector<VertexHandle>& todo) {
  // A class smaller than this is planned on the caller's thread: its work would not pay for
  // handing it out (and the many small sessions of a server keep both cores busy anyway).
  constexpr std::size_t kMinClassForThreads = 64;
  const auto t0 = std::chrono::steady_clock::now();
  const auto classes = distance2_classes(mesh_, todo);
  const auto t1 = std::chrono::steady_clock::now();
  const int threads = default_threads(params_.threads);
  std::vector<PlannedMove> plans;
  std::vector<ParamCacheStats> stats;
  double plan_ms = 0, make_ms = 0;
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  for (const auto& members : classes) {
    plans.clear();
    plans.resize(members.size());
    stats.assign(members.size(), ParamCacheStats{});
    // Class mates read nothing another one's plan writes (its own cache entry), and nothing
    // changes M until every plan of the class is made: the order of planning leaves no trace.
    const auto p0 = std::chrono::steady_clock::now();
    for_each_concurrently(
        members.size(), members.size() >= kMinClassForThreads ? threads : 1,
        [&](std::size_t k) { plans[k] = dynremesh::plan_relax(ctx, members[k], stats[k]); });
    const auto p1 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < members.size(); ++k) {
      cache_->add_stats(stats[k]);
      make_planned_move(ctx, plans[k]);
    }
    plan_ms += ms(p0, p1);
    make_ms += ms(p1, std::chrono::steady_clock::now());
  }
  spdlog::debug(
      "iteration {}: {} vertices relaxed in {} classes: colouring {:.1f} ms, plans {:.0f} ms, "
      "moves {:.0f} ms",
      iteration_ + 1, todo.size(), classes.size(), ms(t0, t1), plan_ms, make_ms);
}

std::optional<Vec3> Remesher::probe_answer(const RemeshContext& ctx, VertexHandle v,
                                           ParamCacheStats& stats) const {
  auto target = relaxation_target(ctx, v, stats);
  // A would-be seed is asked again with the checks the relaxation makes after finding its move:
  // seeding a vertex whose move is then vetoed makes a step that moves nothing, and the next
  // probe, asking the same vertex the same question, seeds it again, step after step.
  if (target && active_set_->would_seed(v, *target))
    target = checked_relaxation_target(ctx, v, stats);
  return target;
}

ActiveSet::Step Remesher::probe(RemeshContext& ctx, std::vector<char>& active) {
  // The probe moves nothing, so every answer is a function of M as the DCM passes left it (and
  // of the vertex's own map): the vertices that need asking now are asked concurrently first.
  // The loop below then goes in id order as before; a vertex a seed before it made to be asked
  // again (forget_ring) is asked there.
  std::vector<VertexHandle> first;
  for (auto v : mesh_.vertices())
    if (active_set_->needs_probe(v)) first.push_back(v);
  std::vector<std::optional<Vec3>> answers(first.size());
  std::vector<ParamCacheStats> stats(first.size());
  // In chunks of consecutive ids, each asked in id order on one thread: neighbouring vertices
  // read the same rings, which stay in that core's cache.
  for_each_chunk(first.size(), 32, default_threads(params_.threads),
                 [&](std::size_t, std::size_t begin, std::size_t end) {
                   for (std::size_t k = begin; k < end; ++k)
                     answers[k] = probe_answer(ctx, first[k], stats[k]);
                 });
  for (const auto& s : stats) cache_->add_stats(s);
  std::size_t asked = 0, seeded = 0, next = 0, late = 0;
  for (auto v : mesh_.vertices()) {
    if (!active_set_->needs_probe(v)) continue;
    ++asked;
    std::optional<Vec3> target;
    if (next < first.size() && first[next] == v) {
      target = answers[next++];
    } else {
      ParamCacheStats late_stats;
      target = probe_answer(ctx, v, late_stats);
      cache_->add_stats(late_stats);
      ++late;
    }
    if (!target) continue;  // asked again next time (a failed map build is not a pure answer)
    if (active_set_->would_seed(v, *target)) {
      active_set_->activate(v);
      ++seeded;
    } else {
      active_set_->mark_probed(v);
    }
  }
  ctx.counts.probed_vertices = asked;
  const ActiveSet::Step kind = active_set_->take_probe_seeds(active);
  ctx.active = kind == ActiveSet::Step::Full ? nullptr : &active;
  spdlog::debug("iteration {} probe: {} vertices asked ({} after a seed), {} seeded; {}",
                iteration_ + 1, asked, late, seeded,
                kind == ActiveSet::Step::Full ? "full step" : "restricted");
  return kind;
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

PlannedMove Remesher::plan_relax(VertexHandle v, const LocalParam& param) {
  return plan_relax_in(context(), v, param);
}

PlannedMove Remesher::plan_move(VertexHandle v, const MoveChooser& choose,
                                const LocalParam& param) {
  return plan_move_in(context(), v, param, choose);
}

RelaxOutcome Remesher::make_move(PlannedMove& plan) {
  RemeshContext ctx = context();
  return make_planned_move(ctx, plan);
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

std::size_t Remesher::num_vertices() const { return counts_.vertices(); }

std::size_t Remesher::num_faces() const { return counts_.faces(); }

Mesh Remesher::result() const { return compact_copy(mesh_); }

}  // namespace dynremesh
