#include "core/active_set.h"

#include <cmath>
#include <string>

#include "core/errors.h"
#include "core/skeleton.h"

namespace dynremesh {

void ActiveSetParams::validate() const {
  if (!std::isfinite(tau) || tau < 0)
    throw InputError("active set: tau must be finite and >= 0 (got " + std::to_string(tau) + ")");
  if (full_iterations < 0)
    throw InputError("active set: full_iterations must be >= 0 (got " +
                     std::to_string(full_iterations) + ")");
  if (full_sweep_every < 0)
    throw InputError("active set: full_sweep_every must be >= 0 (got " +
                     std::to_string(full_sweep_every) + ")");
  if (rings < 0)
    throw InputError("active set: rings must be >= 0 (got " + std::to_string(rings) + ")");
  if (check_slices < 1)
    throw InputError("active set: check_slices must be >= 1 (got " + std::to_string(check_slices) +
                     ")");
}

ActiveSet::ActiveSet(const Mesh& mesh, const ActiveSetParams& params,
                     std::function<double(VertexHandle)> length)
    : mesh_(mesh), params_(params), length_(std::move(length)) {
  params_.validate();
  anchor_.resize(mesh_.n_vertices());
  is_seed_.assign(mesh_.n_vertices(), 0);
  for (auto v : mesh_.vertices()) anchor_[v.idx()] = mesh_.point(v);
}

void ActiveSet::seed(VertexHandle v, SeedKind kind) {
  if (!v.is_valid() || mesh_.status(v).deleted()) return;
  const auto i = static_cast<std::size_t>(v.idx());
  if (i >= anchor_.size()) {
    anchor_.resize(mesh_.n_vertices());
    is_seed_.resize(mesh_.n_vertices(), 0);
  }
  anchor_[i] = mesh_.point(v);
  if (is_seed_[i] == kNoSeed) seeds_.push_back(v);
  if (is_seed_[i] != kSeed) is_seed_[i] = kind;
}

void ActiveSet::forget_ring(VertexHandle v) {
  if (!params_.probe || !v.is_valid() || mesh_.status(v).deleted()) return;
  auto forget = [this](VertexHandle u) {
    const auto i = static_cast<std::size_t>(u.idx());
    if (i < probed_.size()) probed_[i] = 0;
  };
  // Two rings, not one: a vertex's umbrella weighs each neighbour by the area around that
  // neighbour (RelaxationWeights), so a change at v reaches the answers of vertices two edges
  // away.
  forget(v);
  for (auto n : mesh_.vv_range(v)) {
    forget(n);
    for (auto nn : mesh_.vv_range(n)) forget(nn);
  }
}

void ActiveSet::note_dcm_change(VertexHandle v) {
  if (!params_.probe || dcm_all_ || !v.is_valid() || mesh_.status(v).deleted()) return;
  const auto i = static_cast<std::size_t>(v.idx());
  if (i >= dcm_changed_.size()) dcm_changed_.resize(mesh_.n_vertices(), 0);
  if (dcm_changed_[i]) return;
  dcm_changed_[i] = 1;
  dcm_changes_.push_back(v);
}

bool ActiveSet::take_dcm_changes(int rings, std::vector<char>& visit) {
  if (dcm_all_ || !params_.probe_passes_where_changed) return false;
  std::vector<VertexHandle> front;
  front.reserve(dcm_changes_.size());
  visit.assign(mesh_.n_vertices(), 0);
  for (auto v : dcm_changes_) {
    if (mesh_.status(v).deleted()) continue;
    visit[v.idx()] = 1;
    front.push_back(v);
  }
  forget_dcm_changes();
  mark_rings(mesh_, std::move(front), rings, visit);
  return true;
}

void ActiveSet::forget_dcm_changes() {
  for (auto v : dcm_changes_) dcm_changed_[v.idx()] = 0;
  dcm_changes_.clear();
  dcm_all_ = false;
}

void ActiveSet::seed_quad(const OpData& d) {
  for (auto v : d.quad) activate(v);
}

void ActiveSet::post_flip(const OpData& d) { seed_quad(d); }

void ActiveSet::post_split(const OpData& d) {
  activate(d.new_vertex);
  seed_quad(d);
}

void ActiveSet::post_collapse(const OpData& d) {
  // quad[0] is the removed vertex (seed skips it); the kept one and the two opposite vertices
  // changed valence.
  seed_quad(d);
}

void ActiveSet::post_face_split(const OpData& d) {
  activate(d.new_vertex);
  for (auto n : mesh_.vv_range(d.new_vertex)) activate(n);
}

void ActiveSet::post_move(const OpData& d) {
  changed(d.vertex);  // its position and link are in its own ring and its neighbours'
  const auto i = static_cast<std::size_t>(d.vertex.idx());
  if (i >= anchor_.size()) return seed(d.vertex);
  // Against the anchor, not the last position: many small moves add up to a seed.
  const double limit = params_.tau * length_(d.vertex);
  if ((d.position - anchor_[i]).sqrnorm() > limit * limit) seed(d.vertex);
}

void ActiveSet::domain_moved(const DomainChange& change) {
  // D carried them: not a move of the relaxation's. The anchors move along, so that only what
  // the relaxation does after this counts towards tau L (a vertex over a face that kept its
  // shape would otherwise seed at its next small move, and its ring with it).
  for (std::size_t k = 0; k < change.relifted.size(); ++k) {
    const auto i = static_cast<std::size_t>(change.relifted[k].idx());
    if (i < anchor_.size()) anchor_[i] += change.shifts[k];
  }
  for (auto v : params_.in_focus ? change.strained_relifted : change.relifted) seed(v, kStrainSeed);
  probed_.assign(probed_.size(), 0);  // D under the rings, and their maps, may have changed
  dcm_all_ = true;
}

bool ActiveSet::needs_probe(VertexHandle v) const {
  const auto i = static_cast<std::size_t>(v.idx());
  if (mesh_.status(v).deleted() || (i < is_seed_.size() && is_seed_[i])) return false;
  return !params_.probe_reuse || i >= probed_.size() || !probed_[i];
}

bool ActiveSet::would_seed(VertexHandle v, const Vec3& p) const {
  const auto i = static_cast<std::size_t>(v.idx());
  if (i >= anchor_.size()) return true;
  const double limit = params_.tau * length_(v);
  return (p - anchor_[i]).sqrnorm() > limit * limit;
}

void ActiveSet::mark_probed(VertexHandle v) {
  const auto i = static_cast<std::size_t>(v.idx());
  if (i >= probed_.size()) probed_.resize(mesh_.n_vertices(), 0);
  probed_[i] = 1;
}

ActiveSet::Step ActiveSet::take_probe_seeds(std::vector<char>& active) {
  std::vector<VertexHandle> front = live_seeds();
  clear_seeds();
  if (front.empty()) {
    probe_quiet_ = true;
    return Step::Full;
  }
  mark_active(std::move(front), active);
  return Step::Restricted;
}

ActiveSet::Step ActiveSet::next_step(int iteration, std::vector<char>& active) {
  const int every = params_.full_sweep_every;
  bool full =
      all_ || iteration < params_.full_iterations || (every > 0 && (iteration + 1) % every == 0);
  std::vector<VertexHandle> front;
  bool slice = false;
  if (!full) {
    front = live_seeds();
    if (slice_ >= 0 && !front.empty()) quiet_ = false;  // the check's last step seeded
    if (!front.empty()) settled_ = probe_quiet_ = false;
    if (slice_ == params_.check_slices) {  // the check's last slice was the previous step
      slice_ = -1;
      // A whole check in which nothing moved by tau L or changed connectivity may still have
      // moved vertices by more than the convergence tolerance, and the drift of relaxation in
      // slices need not die out as it does in whole sweeps: from here on until something is
      // seeded again, checks are full steps, as without slices.
      settled_ = quiet_ && front.empty();
    }
    // Nothing moved and nothing changed: check M whole, which tells whether it has converged.
    if (!full && front.empty() && slice_ < 0) {
      if (params_.probe && params_.check_slices <= 1 && !probe_quiet_) {
        all_ = false;
        return Step::Probe;  // no seeds to use up: the set is empty
      } else if (params_.check_slices <= 1 || settled_) {
        full = true;
      } else {
        slice_ = 0;
        slice_vertices_ = mesh_.n_vertices();
        quiet_ = true;
      }
    }
    // A check under way goes on at one slice a step, whatever else is active.
    if (!full && slice_ >= 0) {
      add_slice(front);
      slice = true;
    }
  }
  clear_seeds();
  all_ = false;
  if (full) {
    slice_ = -1;  // a full step is a whole check by itself
    return Step::Full;
  }
  mark_active(std::move(front), active);
  return slice ? Step::Slice : Step::Restricted;
}

std::vector<VertexHandle> ActiveSet::live_seeds() const {
  std::vector<VertexHandle> out;
  for (auto v : seeds_)
    if (!mesh_.status(v).deleted()) out.push_back(v);
  return out;
}

void ActiveSet::clear_seeds() {
  ringless_.clear();
  if (!params_.strain_seeds_with_rings)
    for (auto v : seeds_)
      if (is_seed_[v.idx()] == kStrainSeed && !mesh_.status(v).deleted()) ringless_.push_back(v);
  for (auto v : seeds_) is_seed_[v.idx()] = kNoSeed;
  seeds_.clear();
}

void ActiveSet::mark_active(std::vector<VertexHandle> front, std::vector<char>& active) const {
  active.assign(mesh_.n_vertices(), 0);
  for (auto v : front) active[v.idx()] = 1;
  if (!ringless_.empty()) {
    std::vector<char> ringless(mesh_.n_vertices(), 0);
    for (auto v : ringless_) ringless[v.idx()] = 1;
    std::erase_if(front, [&](VertexHandle v) { return ringless[v.idx()] != 0; });
  }
  mark_rings(mesh_, std::move(front), params_.rings, active);
}

void ActiveSet::add_slice(std::vector<VertexHandle>& front) {
  const auto k = static_cast<std::size_t>(params_.check_slices);
  const auto s = static_cast<std::size_t>(slice_);
  const std::size_t begin = slice_vertices_ * s / k, end = slice_vertices_ * (s + 1) / k;
  for (std::size_t i = begin; i < end; ++i) {
    const VertexHandle v(static_cast<int>(i));
    if (!mesh_.status(v).deleted() && (i >= is_seed_.size() || !is_seed_[i])) front.push_back(v);
  }
  ++slice_;  // check_slices: all given out
}

bool ActiveSet::check_passed(Step step, bool clean) {
  if (step == Step::Full) {
    clean_slices_ = 0;
    return clean;
  }
  clean_slices_ = step == Step::Slice && clean ? clean_slices_ + 1 : 0;
  return clean_slices_ >= params_.check_slices;
}

void mark_rings(const Mesh& mesh, std::vector<VertexHandle> front, int rings,
                std::vector<char>& marked) {
  for (int ring = 0; ring < rings && !front.empty(); ++ring) {
    std::vector<VertexHandle> next;
    for (auto v : front)
      for (auto n : mesh.vv_range(v))
        if (!marked[n.idx()]) {
          marked[n.idx()] = 1;
          next.push_back(n);
        }
    front = std::move(next);
  }
}

SkeletonRoles::SkeletonRoles(const Mesh& mesh, const Skeleton& skeleton)
    : roles_(mesh.n_vertices()), bones_(mesh.n_edges()) {
  for (auto v : mesh.vertices()) roles_[v.idx()] = static_cast<int>(skeleton.role(v));
  for (auto e : mesh.edges()) bones_[e.idx()] = skeleton.is_bone(e);
}

void SkeletonRoles::activate_changes(const Mesh& mesh, const Skeleton& now,
                                     ActiveSet& active) const {
  for (auto v : mesh.vertices())
    if (static_cast<std::size_t>(v.idx()) >= roles_.size() ||
        roles_[v.idx()] != static_cast<int>(now.role(v)))
      active.activate(v);
  for (auto e : mesh.edges())
    if (static_cast<std::size_t>(e.idx()) >= bones_.size() ||
        bones_[e.idx()] != static_cast<char>(now.is_bone(e)))
      for (int k = 0; k < 2; ++k)
        active.activate(mesh.to_vertex_handle(mesh.halfedge_handle(e, k)));
}

}  // namespace dynremesh
