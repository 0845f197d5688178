#include "server/frame_quality.h"

#include <algorithm>
#include <functional>
#include <limits>

#include "core/parallel_for.h"
#include "core/quality.h"

namespace dynremesh::service {

namespace {
// The skip test of OpenMesh's skipping iterators (deleted or hidden), on an element's status.
constexpr unsigned kSkip = OpenMesh::Attributes::DELETED | OpenMesh::Attributes::HIDDEN;
bool live(const OpenMesh::Attributes::StatusInfo& status) { return !(status.bits() & kSkip); }

// Above 1 / kTouchedShare of the vertices moved, everything is measured again.
constexpr std::size_t kTouchedShare = 8;

template <class T>
void fit(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}
}  // namespace

void FrameQuality::measure_face(const Mesh& mesh, FaceHandle f) {
  const FaceFigures ff = face_figures(mesh, f);
  face_quality_[f.idx()] = ff.quality;
  face_min_angle_[f.idx()] = ff.min_angle;
}

void FrameQuality::measure_vertex(const Mesh& mesh, VertexHandle v) {
  const std::optional<int> valence = valence_in_use(mesh, v);
  vertex_class_[v.idx()] = !valence ? 0 : mesh.is_boundary(v) ? 1 : *valence == 6 ? 3 : 2;
}

void FrameQuality::measure_edge(const Mesh& mesh, EdgeHandle e) {
  edge_length_[e.idx()] = edge_length_in_use(mesh, e);
}

void FrameQuality::measure_all(const Mesh& mesh) {
  face_quality_.assign(mesh.n_faces(), 0.0);
  face_min_angle_.assign(mesh.n_faces(), std::nullopt);
  vertex_class_.assign(mesh.n_vertices(), 0);
  edge_length_.assign(mesh.n_edges(), std::nullopt);
  // Every element's figures go to a slot of its own, so chunks of ids are measured on the
  // machine's threads (the values are those of one element after another; the sums stay in id
  // order). The live test is that of OpenMesh's skipping iterators, as in sum().
  const int threads = default_threads(0);
  auto in_chunks = [&](std::size_t n, const std::function<void(std::size_t)>& measure) {
    for_each_chunk(n, 256, threads, [&](std::size_t, std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) measure(i);
    });
  };
  in_chunks(mesh.n_faces(), [&](std::size_t i) {
    const FaceHandle f(static_cast<int>(i));
    if (live(mesh.status(f))) measure_face(mesh, f);
  });
  in_chunks(mesh.n_vertices(), [&](std::size_t i) {
    const VertexHandle v(static_cast<int>(i));
    if (live(mesh.status(v))) measure_vertex(mesh, v);
  });
  in_chunks(mesh.n_edges(), [&](std::size_t i) {
    const EdgeHandle e(static_cast<int>(i));
    if (live(mesh.status(e))) measure_edge(mesh, e);
  });
  valid_ = true;
}

FrameFigures FrameQuality::figures(const Mesh& mesh, const ChangeSet* step) {
  // When the step moved much of M (a full iteration moves nearly every vertex), one pass over
  // everything is cheaper than collecting the touched elements (measured: 54 against 190 ms at
  // 110k faces when every vertex moved).
  const bool most_moved =
      step && (step->vertices_moved.size() + step->vertices_added.size()) * kTouchedShare >
                  mesh.n_vertices();
  if (!valid_ || !step || most_moved) {
    measure_all(mesh);
    return sum(mesh);
  }
  fit(face_quality_, mesh.n_faces());
  fit(face_min_angle_, mesh.n_faces());
  fit(vertex_class_, mesh.n_vertices());
  fit(edge_length_, mesh.n_edges());
  // Faces whose corners or corner positions changed.
  std::vector<FaceHandle> faces;
  for (int f : step->faces_added) faces.emplace_back(f);
  for (const auto* ids : {&step->vertices_moved, &step->vertices_added})
    for (int v : *ids)
      for (auto f : mesh.vf_range(VertexHandle(v))) faces.push_back(f);
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  // Valences change only at corners of changed faces; lengths only at edges of moved vertices,
  // which are corners of changed faces too.
  std::vector<VertexHandle> corners;
  for (auto f : faces) {
    if (mesh.status(f).deleted()) continue;
    measure_face(mesh, f);
    for (auto v : mesh.fv_range(f)) corners.push_back(v);
  }
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  for (auto v : corners) {
    measure_vertex(mesh, v);
    for (auto e : mesh.ve_range(v)) measure_edge(mesh, e);
  }
  return sum(mesh);
}

// The sums of element_quality, in its order (ids ascending, deleted elements skipped), over
// the kept values. Plain loops over M's status arrays with the skip test of OpenMesh's iterators
// (deleted or hidden): the same additions in the same order, without the iterators' per-element
// calls (which made the sums ~5 ms per frame at 110k faces, most of a frame's quality figures).
FrameFigures FrameQuality::sum(const Mesh& mesh) const {
  using OpenMesh::Attributes::StatusInfo;
  FrameFigures out;
  double sum_quality = 0.0;
  std::size_t regular = 0;
  out.min_angle = std::numeric_limits<double>::infinity();
  if (const std::size_t n = mesh.n_faces()) {
    const StatusInfo* status = &mesh.status(FaceHandle(0));
    for (std::size_t i = 0; i < n; ++i) {
      if (!live(status[i])) continue;
      ++out.faces;
      sum_quality += face_quality_[i];
      if (const auto& a = face_min_angle_[i]) {
        out.min_angle = std::min(out.min_angle, *a);
        ++regular;
      }
    }
  }
  if (regular == 0) out.min_angle = 0.0;
  out.mean_quality = out.faces ? sum_quality / static_cast<double>(out.faces) : 0.0;
  std::size_t interior = 0, interior_6 = 0;
  if (const std::size_t n = mesh.n_vertices()) {
    const StatusInfo* status = &mesh.status(VertexHandle(0));
    for (std::size_t i = 0; i < n; ++i) {
      if (!live(status[i])) continue;
      ++out.vertices;
      interior += vertex_class_[i] >= 2;
      interior_6 += vertex_class_[i] == 3;
    }
  }
  out.percent_valence_6 =
      interior ? 100.0 * static_cast<double>(interior_6) / static_cast<double>(interior) : 0.0;
  double sum_length = 0.0;
  std::size_t edges = 0;
  if (const std::size_t n = mesh.n_edges()) {
    const StatusInfo* status = &mesh.status(EdgeHandle(0));
    for (std::size_t i = 0; i < n; ++i)
      if (live(status[i]))
        if (const auto& l = edge_length_[i]) {
          sum_length += *l;
          ++edges;
        }
  }
  out.mean_edge_length = edges ? sum_length / static_cast<double>(edges) : 0.0;
  return out;
}

}  // namespace dynremesh::service
