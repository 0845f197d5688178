// `dynremesh edit IN OUT`: one multiresolution edit (thesis 4.4): the region of influence and the
// handle from vertex set files, the handle moved by a 4x4 affine transform, the smooth base
// re-faired and the multi-band Phong detail put back on it.
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/command.h"
#include "core/edit_pipeline.h"
#include "core/edit_remesh.h"
#include "core/errors.h"
#include "core/fairing.h"
#include "core/io.h"
#include "core/multires.h"
#include "core/number_list.h"
#include "core/quality.h"
#include "core/vertex_set_file.h"

namespace dynremesh::cli {
namespace {

struct EditOptions {
  std::string input, output, roi, handle, transform;
  int levels = MultiresOptions{}.levels;
  std::string energy = "thin-plate";
  std::string weights = "cotangent";
  bool freeform = false;
  bool repair = false;
  int repeat = 0;
  std::string remesh;     // none | approach1 | approach2 (empty: approach1 when remesh_rel is set)
  double remesh_rel = 0;  // the remesh target, x the unedited mean edge (default 1)
  int remesh_iterations = EditRemeshOptions{}.iterations;
};

// 16 comma-separated numbers, row by row (m00, m01, ..., m33); the last row must be 0 0 0 1.
Eigen::Matrix4d parse_transform(const std::string& text) {
  const std::vector<double> v = parse_numbers(text, "--transform", 16);
  Eigen::Matrix4d t;
  for (int k = 0; k < 16; ++k) t(k / 4, k % 4) = v[k];
  if (t(3, 0) != 0 || t(3, 1) != 0 || t(3, 2) != 0 || t(3, 3) != 1)
    throw InputError("--transform: the last row must be 0,0,0,1 (an affine transform)");
  return t;
}

// The handle must lie in the region: checked here so the message names the handle file's line.
void check_handle_in_roi(const VertexSet& roi, const VertexSet& handle, std::size_t n) {
  std::vector<char> in_roi(n, 0);
  for (int v : roi.indices) in_roi[v] = 1;
  for (std::size_t k = 0; k < handle.indices.size(); ++k)
    if (!in_roi[handle.indices[k]])
      throw InputError(handle.where[k] + ": handle vertex " + std::to_string(handle.indices[k]) +
                       " is not in the region of influence");
}

// --repeat N: N further edits on the same factorization, the transform blended from the
// identity to `t` as an interactive drag would send it. Returns updates per wall and per CPU
// second (the CPU figure is the fairer one on a shared machine).
// With a remesher, an update is the edit, D moved under M and one incremental step, the edit of
// the next update side by side with the remesh of this one (edit_pipeline.h: the same M as one
// after the other).
nlohmann::json time_updates(MultiresEdit& edit, const Eigen::Matrix4d& t, int n,
                            EditRemesher* remesher) {
  std::vector<Eigen::Matrix4d> transforms;
  for (int k = 1; k <= n; ++k) {
    const double s = double(k) / n;
    transforms.push_back((1 - s) * Eigen::Matrix4d::Identity() + s * t);
  }
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu = std::clock();
  if (remesher)
    run_edit_pipeline(
        transforms, [&](const Eigen::Matrix4d& m) { return edit.edit(m); }, *remesher, 1);
  else
    for (const auto& m : transforms) edit.edit(m);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_seconds = double(std::clock() - cpu) / CLOCKS_PER_SEC;
  return {{"wall", n / wall}, {"cpu", n / cpu_seconds}};
}

// The remeshing approach the options ask for; false: none.
bool remesh_approach(const EditOptions& o, EditRemeshApproach& approach) {
  if (o.remesh.empty()) return o.remesh_rel > 0;  // the older spelling: a target alone
  const bool on = parse_edit_remesh_approach(o.remesh, approach);
  if (!on && o.remesh_rel > 0)
    throw InputError("--remesh-target-edge-rel needs --remesh approach1 or approach2");
  return on;
}

void run_edit(const EditOptions& o) {
  if (o.freeform && o.repeat > 0)
    throw InputError("--repeat times multi-band edits, not --freeform");
  EditRemeshApproach approach = EditRemeshApproach::Approach1;
  const bool remesh = remesh_approach(o, approach);
  const Eigen::Matrix4d t = parse_transform(o.transform);
  LoadOptions load;
  load.repair = o.repair;
  LoadedMesh loaded = load_mesh(o.input, load);
  Mesh mesh = loaded.mesh;  // edited in place; loaded.mesh stays the original
  const VertexSet roi = read_vertex_set(o.roi, mesh.n_vertices());
  const VertexSet handle = read_vertex_set(o.handle, mesh.n_vertices());
  check_handle_in_roi(roi, handle, mesh.n_vertices());
  FairingOptions fairing;
  fairing.energy = o.energy == "membrane" ? FairingEnergy::Membrane : FairingEnergy::ThinPlate;
  fairing.weights = o.weights == "uniform" ? FairingWeights::Uniform : FairingWeights::Cotangent;
  const EditRegion region{roi.indices, handle.indices};

  // The remesher over the unedited mesh (thesis 4.4.5: M starts as a copy of D), kept while the
  // edits move D; the target follows the unedited resolution, so stretched parts get more
  // triangles.
  std::unique_ptr<EditRemesher> remesher;
  EditRemeshOptions ro;
  if (remesh) {
    ro.approach = approach;
    ro.target_edge =
        (o.remesh_rel > 0 ? o.remesh_rel : 1.0) * Domain(loaded.mesh).mean_edge_length();
    ro.iterations = o.remesh_iterations;
    remesher = std::make_unique<EditRemesher>(mesh, region, ro);
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Vec3> result;
  nlohmann::json levels;
  nlohmann::json updates_per_second;
  if (o.freeform) {
    result = FreeformEdit(mesh, region, fairing).deform(t);
  } else {
    MultiresOptions mo;
    mo.levels = o.levels;
    mo.base = fairing;
    MultiresEdit edit(mesh, region, mo);
    if (o.repeat > 0) updates_per_second = time_updates(edit, t, o.repeat, remesher.get());
    result = edit.edit(t);
    levels = {{"kept_per_level", edit.stats().kept_per_level},
              {"walked", edit.stats().walked},
              {"max_abs_h", edit.stats().max_abs_h}};
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  double max_move = 0;
  int moved = 0;
  for (auto v : mesh.vertices()) {
    const double d = (result[v.idx()] - mesh.point(v)).norm();
    max_move = std::max(max_move, d);
    moved += d > 0;
    mesh.set_point(v, result[v.idx()]);
  }
  nlohmann::json j = {{"edit",
                       {{"region_vertices", roi.indices.size()},
                        {"handle_vertices", handle.indices.size()},
                        {"moved_vertices", moved},
                        {"max_displacement", max_move},
                        {"energy", o.energy},
                        {"weights", o.weights},
                        {"detail", o.freeform ? "global" : "multi-band phong"},
                        {"levels", levels},
                        {"seconds", seconds},
                        {"updates_per_second", updates_per_second}}}};
  if (remesher) {
    const auto r0 = std::chrono::steady_clock::now();
    const EditRemesher::Update u = remesher->update(result);
    const double remesh_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    const Mesh remeshed = remesher->remesher().result();
    const QualityReport q = quality(mesh, remeshed, ro.target_edge);
    j["remesh"] = q.to_json();
    j["remesh"]["approach"] = approach == EditRemeshApproach::Approach1 ? "approach1" : "approach2";
    j["remesh"]["relifted_vertices"] = u.move.changes.vertices_moved.size();
    j["remesh"]["changed_domain_faces"] = u.move.changed_faces;
    j["remesh"]["steps"] = u.steps.size();
    j["remesh"]["focus_vertices"] = remesher->remesher().focus_vertices().size();
    j["remesh"]["seconds"] = remesh_seconds;
    write_mesh(remeshed, o.output);
  } else {
    write_mesh(mesh, o.output);
  }
  std::cout << j.dump(2) << "\n";
}

void setup_edit(CLI::App& app) {
  auto o = std::make_shared<EditOptions>();
  CLI::App* sub = app.add_subcommand(
      "edit", "Move a handle inside a region of IN by an affine transform, write OUT");
  sub->add_option("input", o->input, "Input mesh (obj, off, ply, stl)")->required();
  sub->add_option("output", o->output, "Output mesh (obj, off, ply)")->required();
  sub->add_option("--roi", o->roi, "Region of influence: vertex indices, one a line, or JSON")
      ->required();
  sub->add_option("--handle", o->handle, "Handle (inside the region): same format")->required();
  sub->add_option("--transform", o->transform,
                  "4x4 affine transform of the handle, 16 numbers row by row: m00,m01,...,m33")
      ->required();
  sub->add_option("--levels", o->levels,
                  "Meshes in the detail hierarchy, smooth base and original included (>= 2)")
      ->capture_default_str();
  sub->add_option("--energy", o->energy, "Fairing energy of the smooth base")
      ->check(CLI::IsMember({"membrane", "thin-plate"}))
      ->capture_default_str();
  sub->add_option("--weights", o->weights, "Laplacian weights")
      ->check(CLI::IsMember({"cotangent", "uniform"}))
      ->capture_default_str();
  sub->add_flag("--freeform", o->freeform,
                "Fair the handle's displacement only (detail kept in global coordinates)");
  sub->add_option("--repeat", o->repeat,
                  "Benchmark: N more edits on the same factorization, print updates per second "
                  "(multi-band edits only)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--remesh", o->remesh,
                  "Remesh after the edit (thesis 4.4.5): approach1 (local maps of the edited "
                  "mesh), approach2 (one map of the region, made before the edit) or none")
      ->check(CLI::IsMember({"none", "approach1", "approach2"}));
  sub->add_option("--remesh-target-edge-rel", o->remesh_rel,
                  "Remesh target: F x the input's mean edge (default 1; alone it means "
                  "--remesh approach1)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--remesh-iterations", o->remesh_iterations,
                  "Incremental steps after the edit (with --repeat: one per repeated edit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--repair", o->repair, "Repair input defects instead of refusing the file");
  sub->callback([o] { run_edit(*o); });
}

const CommandRegistrar registrar{"edit", setup_edit};

}  // namespace
}  // namespace dynremesh::cli
