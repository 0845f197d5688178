#include "client/session_options.h"

#include <cctype>
#include <cmath>
#include <sstream>

#include "core/domain.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/sizing_field.h"
#include "core/skeleton_file.h"

namespace dynremesh::client {

std::string format_of(const std::string& path) {
  const auto dot = path.rfind('.');
  if (dot == std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == "drc" ? "draco" : e;
}

void add_remesh_flags(CLI::App* sub, RemeshFlags& f) {
  sub->add_option("--target-edge", f.target_edge, "Target edge length L (band 4/5 L .. 4/3 L)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--target-edge-rel", f.target_edge_rel,
                  "Target edge length as a multiple of the input's mean edge length")
      ->check(CLI::PositiveNumber);
  sub->add_option("--eps-min", f.eps_min, "Collapse edges shorter than this");
  sub->add_option("--eps-max", f.eps_max, "Split edges longer than this (> 2 eps-min)");
  sub->add_option("--iterations", f.iterations, "Iteration cap")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("--repair", f.repair, "Repair input defects instead of refusing the file");
  sub->add_option("--features", f.features,
                  "Skeleton to preserve: auto (edges sharper than --feature-angle), snap "
                  "(threshold-free snapping after 3 features-off iterations), none (only the "
                  "boundary), or a skeleton JSON file")
      ->capture_default_str();
  sub->add_option("--feature-angle", f.feature_angle,
                  "Dihedral angle (degrees) above which an edge is a feature, for --features auto")
      ->capture_default_str();
  sub->add_option("--sizing", f.sizing, "Sizing field: uniform or curvature")
      ->check(CLI::IsMember({"uniform", "curvature"}));
  sub->add_option("--tolerance", f.tolerance, "Chord tolerance E of --sizing curvature")
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-edge", f.min_edge,
                  "Shortest target of --sizing curvature (default 0.5 x mean input edge)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-edge", f.max_edge,
                  "Longest target of --sizing curvature (default 5 x mean input edge)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--sizing-file", f.sizing_file,
                  "Target edge length per input vertex: text (one number per line) or JSON");
  sub->add_option("--region-ball", f.region_ball,
                  "Remesh only inside the ball X,Y,Z,R; the rest stays unchanged");
  sub->add_option("--active-set", f.active_set,
                  "Active-set iterations: default (on for remesh, off for job), on or off "
                  "(off: every iteration relaxes all of M, as dynremesh remesh)")
      ->check(CLI::IsMember({"default", "on", "off"}))
      ->capture_default_str();
}

namespace {

bool has_targets(const RemeshFlags& f) {
  return f.target_edge || f.target_edge_rel || f.eps_min || f.eps_max;
}

void set_targets(const RemeshFlags& f, v1::SessionParams& p) {
  const int given = f.target_edge.has_value() + f.target_edge_rel.has_value() +
                    (f.eps_min.has_value() || f.eps_max.has_value());
  if (given != 1)
    throw InputError(
        "give exactly one of --target-edge L, --target-edge-rel F, or --eps-min/--eps-max");
  if (f.target_edge) {
    p.mutable_targets()->set_target_edge(*f.target_edge);
  } else if (f.target_edge_rel) {
    p.mutable_targets()->set_target_edge_rel(*f.target_edge_rel);
  } else {
    if (!f.eps_min || !f.eps_max) throw InputError("--eps-min and --eps-max go together");
    p.mutable_targets()->mutable_band()->set_eps_min(*f.eps_min);
    p.mutable_targets()->mutable_band()->set_eps_max(*f.eps_max);
  }
}

// The input as the server will load it, for files given in its vertex order.
Mesh load_for_files(const std::string& input, const RemeshFlags& f, const std::string& flag) {
  if (format_of(input) == "draco")
    throw InputError(flag + " needs an obj, off, ply or stl input (its vertex order)");
  LoadOptions load;
  load.repair = f.repair;
  return load_mesh(input, load).mesh;
}

void set_features(const std::string& input, const RemeshFlags& f, v1::SessionParams& p) {
  auto* features = p.mutable_features();
  if (f.features == "auto") {
    features->set_mode(v1::FEATURES_MODE_AUTO);
    if (!(f.feature_angle > 0 && f.feature_angle < 180))
      throw InputError("--feature-angle must be between 0 and 180 degrees");
    features->set_feature_angle(f.feature_angle);
  } else if (f.features == "none") {
    features->set_mode(v1::FEATURES_MODE_NONE);
  } else if (f.features == "snap") {
    features->set_mode(v1::FEATURES_MODE_SNAP);
  } else {  // a sidecar: the user's skeleton only, checked against the input's vertex count
    const Mesh d = load_for_files(input, f, "--features FILE");
    const SkeletonSpec spec = read_skeleton_file(f.features, d.n_vertices());
    features->set_mode(v1::FEATURES_MODE_NONE);
    features->set_num_vertices(static_cast<std::uint32_t>(d.n_vertices()));
    for (const auto& [a, b] : spec.bone_edges) {
      auto* e = features->mutable_user()->add_bone_edges();
      e->set_a(static_cast<std::uint32_t>(a));
      e->set_b(static_cast<std::uint32_t>(b));
    }
    for (int c : spec.corners) features->mutable_user()->add_corners(static_cast<std::uint32_t>(c));
  }
}

void set_sizing(const std::string& input, const RemeshFlags& f, v1::SessionParams& p) {
  if (!f.sizing.empty() && !f.sizing_file.empty())
    throw InputError("give either --sizing or --sizing-file, not both");
  if (f.sizing.empty() && (f.tolerance || f.min_edge || f.max_edge))
    throw InputError("--tolerance, --min-edge and --max-edge need --sizing curvature");
  auto* s = p.mutable_sizing();
  if (!f.sizing_file.empty()) {
    const Domain d(load_for_files(input, f, "--sizing-file"));
    const SizingField field = SizingField::from_file(f.sizing_file, d);
    s->set_mode(v1::SIZING_MODE_VALUES);
    s->mutable_values()->Add(field.values().begin(), field.values().end());
  } else if (f.sizing == "uniform") {
    if (!has_targets(f)) throw InputError("--sizing uniform needs a target (--target-edge ...)");
    s->set_mode(v1::SIZING_MODE_UNIFORM);
  } else if (f.sizing == "curvature") {
    if (!f.tolerance) throw InputError("--sizing curvature needs --tolerance E");
    s->set_mode(v1::SIZING_MODE_CURVATURE);
    s->set_tolerance(*f.tolerance);
    s->set_min_edge(f.min_edge.value_or(0));
    s->set_max_edge(f.max_edge.value_or(0));
  } else {
    p.clear_sizing();
  }
}

}  // namespace

v1::SessionParams session_params(const std::string& input, const RemeshFlags& f) {
  v1::SessionParams p;
  p.set_format(format_of(input));
  p.set_name(input);
  p.set_iterations(f.iterations);
  p.set_repair(f.repair);
  // With a sizing field the global target is optional (the server takes the field's median).
  if (has_targets(f) || (f.sizing.empty() && f.sizing_file.empty())) set_targets(f, p);
  set_features(input, f, p);
  set_sizing(input, f, p);
  if (!f.region_ball.empty()) {
    const auto v = parse_numbers(f.region_ball, "--region-ball", 4);
    auto* b = p.mutable_region()->mutable_ball();
    b->set_x(v[0]);
    b->set_y(v[1]);
    b->set_z(v[2]);
    b->set_radius(v[3]);
  }
  if (f.active_set == "on") p.set_active_set(v1::ACTIVE_SET_MODE_ON);
  if (f.active_set == "off") p.set_active_set(v1::ACTIVE_SET_MODE_OFF);
  return p;
}

}  // namespace dynremesh::client
