#pragma once
// The quality report: how good a remeshed surface is, and how close it stays to the original.
// Every later change to the remesher is judged by these figures, so they are deterministic (same
// meshes and options give the same report, bit for bit) and skip status-deleted elements.
//
// Element figures (angles, triangle quality, valence, edge lengths) are computed for both meshes
// so that a report shows before and after; distances, normals, fold-overs and topology compare
// the result against the original.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/feature_fidelity.h"
#include "core/mesh.h"

namespace dynremesh {

struct QualityOptions {
  // Area-sampling density per side: samples per bbox-diagonal² of surface area (a unit sphere
  // has about 1.05 diag² of area). The count is then raised to at least max(10·F, min_samples)
  // and capped at max_samples, so that small meshes are sampled densely and large ones stay fast.
  std::size_t samples_per_diag2 = 200'000;
  std::size_t min_samples = 100'000;
  std::size_t max_samples = 1'000'000;
  bool self_intersections = false;  // triangle-triangle tests of non-adjacent faces (slow)
  std::uint64_t seed = 1;           // of the sampling generator
  // With a feature angle (degrees), the report includes feature fidelity (feature_fidelity.h).
  std::optional<double> feature_angle;
};

// Per-mesh element statistics.
struct ElementQuality {
  std::size_t vertices = 0;  // non-deleted
  std::size_t faces = 0;
  std::size_t edges = 0;
  // Faces with zero (or below rounding) area or a zero-length edge. They are left out of the
  // angle statistics (their angles are undefined) and count as Q = 0.
  std::size_t degenerate_faces = 0;

  // Angles in degrees, over non-degenerate faces.
  double min_angle = 0.0;
  double max_angle = 0.0;
  double mean_min_angle = 0.0;              // mean over faces of the face's smallest angle
  double percent_min_angle_below_30 = 0.0;  // of non-degenerate faces

  // Q = (6/√3)·A/(s·h), s the semi-perimeter, h the longest edge: 1 equilateral, 0 degenerate.
  double min_triangle_quality = 0.0;
  double mean_triangle_quality = 0.0;

  std::size_t interior_vertices = 0;
  std::size_t boundary_vertices = 0;
  std::size_t isolated_vertices = 0;             // in no face; left out of valence figures
  double percent_interior_valence_6 = 0.0;       // of interior vertices
  double percent_boundary_valence_4 = 0.0;       // of boundary vertices
  double mean_interior_valence_deviation = 0.0;  // mean |valence − 6| over interior vertices

  double mean_edge_length = 0.0;
  double edge_length_cv = 0.0;  // coefficient of variation: population std. deviation / mean
  double min_edge_length = 0.0;
  double max_edge_length = 0.0;
  // Share of edges with length in [4/5·L, 4/3·L] (the remesher's split/collapse band); only with
  // a target L.
  std::optional<double> percent_edges_in_target_band;
};

struct TopologySummary {
  long euler_characteristic = 0;  // V − E + F over non-deleted, non-isolated elements
  std::size_t boundary_loops = 0;
  std::size_t components = 0;                     // face-connected through shared vertices
  std::optional<std::size_t> self_intersections;  // only if QualityOptions::self_intersections
};

// Metro-style one-sided distance from the points of one surface to the other.
struct DirectedDistance {
  double max = 0.0;
  double mean = 0.0;
  double rms = 0.0;
  std::size_t area_samples = 0;    // points sampled on the faces
  std::size_t vertex_samples = 0;  // plus every vertex
};

struct QualityReport {
  std::optional<double> target_edge;
  ElementQuality original;
  ElementQuality result;

  // Distances are absolute; divide by bbox_diagonal (the original's) for the relative figures,
  // which to_json() also writes.
  double bbox_diagonal = 0.0;
  DirectedDistance result_to_original;
  DirectedDistance original_to_result;
  double hausdorff = 0.0;  // max of the two directed maxima
  double rms = 0.0;        // RMS over the samples of both directions together

  // For each non-degenerate result face: the angle between its normal and the normal of the
  // original face nearest to its centroid. The mean is weighted by result face area (so that
  // splitting a face does not change it).
  double mean_normal_deviation = 0.0;  // degrees
  double max_normal_deviation = 0.0;   // degrees
  std::size_t fold_overs = 0;          // result faces whose normal opposes (dot < 0) that normal

  TopologySummary original_topology;
  TopologySummary result_topology;
  bool topology_matches = false;  // Euler characteristic, boundary loops and components all equal

  std::optional<FeatureFidelity> feature_fidelity;  // with QualityOptions::feature_angle

  nlohmann::json to_json() const;
};

// Element statistics of one mesh; `target_edge` enables the edge-length band figure.
ElementQuality element_quality(const Mesh& mesh, std::optional<double> target_edge);

// Euler characteristic, boundary loops and components of one mesh.
TopologySummary topology_summary(const Mesh& mesh);

// Diagonal of the bounding box of the mesh's non-isolated vertices: the scale of relative
// distances.
double bbox_diagonal(const Mesh& mesh);

// Triangle quality Q of (a, b, c); 0 for a degenerate triangle, never NaN.
double triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c);

// The per-element values element_quality sums up, computed the same way, for callers that keep
// them between changes of a mesh (the service's frame figures). A face: Q, and its smallest and
// largest angles in degrees (none when degenerate: the angle statistics leave it out).
struct FaceFigures {
  double quality = 0.0;
  std::optional<double> min_angle, max_angle;
};
FaceFigures face_figures(const Mesh& mesh, FaceHandle f);
// A vertex: its valence counting only edges that bound a face; none when it is in no face.
std::optional<int> valence_in_use(const Mesh& mesh, VertexHandle v);
// An edge: its length when it bounds a face, else none.
std::optional<double> edge_length_in_use(const Mesh& mesh, EdgeHandle e);

QualityReport quality(const Mesh& original, const Mesh& result, std::optional<double> target_edge,
                      const QualityOptions& options = {});

}  // namespace dynremesh
