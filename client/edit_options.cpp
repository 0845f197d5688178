#include "client/edit_options.h"

#include <cmath>
#include <limits>

#include "client/session_options.h"
#include "core/errors.h"
#include "core/vertex_set_file.h"

namespace dynremesh::client {

namespace {

// The client does not know D's size: the server checks the range and names the entry.
constexpr std::size_t kAnyIndex = std::numeric_limits<std::uint32_t>::max();

void add_pairs(const std::vector<std::string>& pairs, const std::string& option,
               v1::SkeletonElements* out) {
  for (const auto& text : pairs) {
    const auto v = parse_numbers(text, option, 2);
    for (double x : v)
      if (x < 0 || x != std::floor(x) || x > kAnyIndex)
        throw InputError(option + " " + text + ": expected two vertex indices A,B");
    auto* e = out->add_bone_edges();
    e->set_a(static_cast<std::uint32_t>(v[0]));
    e->set_b(static_cast<std::uint32_t>(v[1]));
  }
}

std::vector<std::uint32_t> read_indices(const std::string& path) {
  const VertexSet set = read_vertex_set(path, kAnyIndex);
  return {set.indices.begin(), set.indices.end()};
}

}  // namespace

void add_structural_edit_flags(CLI::App* edit, StructuralEditFlags& f) {
  edit->add_option("--add-bone", f.add_bones, "EditSkeleton: make D edge A,B a bone (repeatable)");
  edit->add_option("--remove-bone", f.remove_bones,
                   "EditSkeleton: D edge A,B no longer a bone (repeatable)");
  edit->add_option("--add-corner", f.add_corners, "EditSkeleton: tag D vertex V as a corner");
  edit->add_option("--remove-corner", f.remove_corners, "EditSkeleton: untag corner V");
  edit->add_option("--region-ball", f.region_ball, "SetRegion: remesh only inside ball X,Y,Z,R");
  edit->add_option("--region-faces", f.region_faces,
                   "SetRegion: remesh only on these D faces (file: one index a line, or JSON)");
  edit->add_flag("--clear-region", f.clear_region, "SetRegion: remesh all of D again");
  edit->add_option("--roi", f.roi,
                   "TransformHandle: region of influence, D vertex indices (one a line, or JSON)");
  edit->add_option("--handle", f.handle, "TransformHandle: handle vertices inside the roi");
  edit->add_option("--transform", f.transform,
                   "TransformHandle: 4x4 affine transform, 16 numbers row by row m00,...,m33");
  edit->add_option("--energy", f.energy, "TransformHandle: fairing energy")
      ->check(CLI::IsMember({"thin-plate", "membrane"}))
      ->capture_default_str();
}

v1::EditResponse send_structural_edit(RemeshClient& client, const StructuralEditFlags& f) {
  if (f.skeleton()) {
    v1::SkeletonElements add, remove;
    add_pairs(f.add_bones, "--add-bone", &add);
    add_pairs(f.remove_bones, "--remove-bone", &remove);
    add.mutable_corners()->Add(f.add_corners.begin(), f.add_corners.end());
    remove.mutable_corners()->Add(f.remove_corners.begin(), f.remove_corners.end());
    return client.edit_skeleton(add, remove);
  }
  if (f.region()) {
    if (!f.region_ball.empty() + !f.region_faces.empty() + f.clear_region != 1)
      throw InputError("give one of --region-ball, --region-faces, --clear-region");
    v1::Region region;
    if (!f.region_ball.empty()) {
      const auto v = parse_numbers(f.region_ball, "--region-ball", 4);
      auto* b = region.mutable_ball();
      b->set_x(v[0]);
      b->set_y(v[1]);
      b->set_z(v[2]);
      b->set_radius(v[3]);
    } else if (!f.region_faces.empty()) {
      const auto faces = read_indices(f.region_faces);
      if (faces.empty()) throw InputError(f.region_faces + ": no face indices");
      region.mutable_faces()->mutable_faces()->Add(faces.begin(), faces.end());
    }
    return client.set_region(region);
  }
  if (f.roi.empty() || f.handle.empty() || f.transform.empty())
    throw InputError("TransformHandle needs --roi, --handle and --transform");
  return client.transform_handle(
      read_indices(f.roi), read_indices(f.handle), parse_numbers(f.transform, "--transform", 16),
      f.energy == "membrane" ? v1::FAIRING_ENERGY_MEMBRANE : v1::FAIRING_ENERGY_THIN_PLATE);
}

}  // namespace dynremesh::client
