#pragma once
// Automatic skeleton selection by thresholding dihedral angles (thesis 3.3.3, Fig. 3.14): an edge
// of D is a bone when the normals of its two triangles differ by more than the feature angle.
#include <string>

#include "core/domain_skeleton.h"
#include "core/mesh.h"

namespace dynremesh {

// The documented default of `--feature-angle`: creases sharper than this are features. 40 degrees
// keeps the designed creases of CAD parts (fandisk's are 45-90) and leaves scanned surfaces with
// fine noise (bunny, igea) almost free of bones.
constexpr double kDefaultFeatureAngle = 40.0;

// The angle between the normals of the two faces of interior edge e, in degrees (0 for a boundary
// edge or a degenerate face).
double dihedral_angle_degrees(const Mesh& m, EdgeHandle e);

// Dangling feature chains shorter than this many edges are dropped by default (noise, see below).
constexpr int kDefaultMinSpurEdges = 4;

// The edges of D with a dihedral angle above `angle_degrees`, as vertex pairs (no corners: those
// follow from the bone count at each vertex). Chains that end freely after fewer than
// `min_spur_edges` edges are dropped, repeatedly (1 keeps everything): on scanned surfaces a few
// noisy edges exceed any angle, and each would pin two corners and freeze the mesh around them.
// With `min_length` > 0, dangling chains (up to their first junction) and whole connected groups
// of bones shorter than it go too: a result whose edges are about L long cannot represent a
// crease shorter than L, and on a scan simplified to a few hundred faces the noise chains that
// outlive the edge-count rule pin corners and bones that no collapse may remove (see
// FeatureOptions::min_length).
SkeletonSpec detect_features(const Mesh& d, double angle_degrees,
                             int min_spur_edges = kDefaultMinSpurEdges, double min_length = 0);

// How the skeleton of a remesh is chosen (`--features auto|none|FILE`).
struct FeatureOptions {
  enum class Mode { Auto, None, File } mode = Mode::Auto;
  double angle_degrees = kDefaultFeatureAngle;  // for Auto
  int min_spur_edges = kDefaultMinSpurEdges;    // for Auto
  // For Auto: features shorter than this (absolute length; 0: no limit) are dropped. Coarse
  // results set it to their target edge (`dynremesh simplify`).
  double min_length = 0;
  std::string file;  // for File: a skeleton sidecar (skeleton_file.h)
  // Parses the option's value: "auto", "none", or anything else as a file name.
  static FeatureOptions parse(const std::string& value, double angle_degrees);
};

// The skeleton spec for D under these options. Throws InputError for a bad angle or file.
SkeletonSpec select_features(const Mesh& d, const FeatureOptions& options);

}  // namespace dynremesh
