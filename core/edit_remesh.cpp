#include "core/edit_remesh.h"

#include <algorithm>

#include "core/errors.h"
#include "core/feature_detection.h"

namespace dynremesh {

bool parse_edit_remesh_approach(const std::string& text, EditRemeshApproach& out) {
  if (text == "none") return false;
  if (text == "approach1") {
    out = EditRemeshApproach::Approach1;
    return true;
  }
  if (text == "approach2") {
    out = EditRemeshApproach::Approach2;
    return true;
  }
  throw InputError("--remesh: '" + text + "' is not one of none, approach1, approach2");
}

namespace {
// The faces an edit of the region can move: every face with a corner in it.
std::vector<int> faces_touching(const Mesh& mesh, const std::vector<int>& roi) {
  std::vector<int> faces;
  for (int v : roi)
    for (auto f : mesh.vf_range(VertexHandle(v))) faces.push_back(f.idx());
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  return faces;
}

// The faces with every corner in the region: approach 2 remeshes only over these, so a vertex
// free to move (it and its neighbours over such faces) has its whole ring inside the region map,
// which spans the faces touching the region (one face more all around).
std::vector<int> faces_inside(const Mesh& mesh, const std::vector<int>& roi) {
  std::vector<char> in(mesh.n_vertices(), 0);
  for (int v : roi) in[v] = 1;
  std::vector<int> faces;
  for (int f : faces_touching(mesh, roi)) {
    bool all = true;
    for (auto v : mesh.fv_range(FaceHandle(f))) all = all && in[v.idx()];
    if (all) faces.push_back(f);
  }
  return faces;
}
}  // namespace

EditRemesher::EditRemesher(const Mesh& original, const EditRegion& region,
                           const EditRemeshOptions& options)
    : options_(options), roi_(region.roi) {
  if (!(options.target_edge > 0)) throw InputError("the remesh target edge must be positive");
  if (options.iterations < 0) throw InputError("the remesh iterations must not be negative");
  validate_region(original, region);
  region_faces_ = faces_touching(original, roi_);
  RemeshParams params;
  params.targets = EdgeTargets::from_length(options.target_edge);
  params.local_param.keep_strain = options.keep_strain;
  params.focus_strain = options.focus_strain;
  params.relax_parts = options.relax_parts;
  params.threads = options.threads;
  if (options.approach == EditRemeshApproach::Approach1 && params.focus_tolerance() >= 0) {
    // Within the focus, steps after the first work only where something happens: vertices over
    // faces strained beyond the focus tolerance, vertices that moved more than tau L, and the quads
    // of DCM's operations, one ring around them (active_set.h). The first step (the first edit's)
    // still relaxes the whole region, which is D's own triangulation until then.
    params.active_set.enabled = true;
    params.active_set.in_focus = true;
    params.active_set.full_iterations = 1;
    // A strained vertex relaxes alone; its rings follow where it moved by more than tau L.
    // Benchmark (igea, 20k-vertex region, converged start): the step 0.047 -> 0.028 s, the
    // region's min angle during the drag 23.9 -> 25.3 deg, after it 33.4 -> 30.8 deg.
    params.active_set.strain_seeds_with_rings = false;
  }
  params.skeleton =
      select_features(original, FeatureOptions::parse(options.features, options.feature_angle));
  if (options.approach == EditRemeshApproach::Approach2) {
    params.region.faces = faces_inside(original, roi_);
    if (params.region.faces.empty())
      throw InputError("approach 2: the region of influence holds no whole face");
  }
  remesher_ = std::make_unique<Remesher>(original, params);
  // No step before the first edit: M is the unedited mesh and stays so until D moves.
  remesher_->focus_on({});
  if (options.approach == EditRemeshApproach::Approach2)
    remesher_->use_region_parameterization(region_faces_);
  else if (options.prepare_maps)
    // Maps now survive moves within keep_strain, so building them while the user sets up the
    // edit saves the first update from building all of them (it was as slow as the rebuilds).
    prepared_maps_ = remesher_->prepare_maps(region_faces_);
}

EditRemesher::Update EditRemesher::update(const std::vector<Vec3>& positions, int steps) {
  if (positions.size() != remesher_->domain().mesh().n_vertices())
    throw InputError("edit update: " + std::to_string(positions.size()) +
                     " positions for a mesh of " +
                     std::to_string(remesher_->domain().mesh().n_vertices()) + " vertices");
  std::vector<Vec3> moved;
  moved.reserve(roi_.size());
  for (int v : roi_) moved.push_back(positions[v]);
  Update u;
  u.move = remesher_->move_domain(roi_, moved);
  if (!remeshed_ && u.move.changed_faces > 0) {
    // M over the region is still D's own triangulation, never remeshed: the first edit puts all
    // of it in focus whatever it strained (the strain tolerance says when a remesh is still good
    // for the moved D, and there is none yet). The focus then stays until reset_focus.
    remesher_->focus_on(region_faces_);
    remeshed_ = true;
  }
  const int n = steps < 0 ? options_.iterations : steps;
  for (int k = 0; k < n; ++k) u.steps.push_back(remesher_->step());
  return u;
}

}  // namespace dynremesh
