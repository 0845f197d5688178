#include "core/local_param.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "core/shape_preserving.h"

namespace dynremesh {

namespace {
constexpr double kInsideTol = 1e-12;

// A set of D faces or vertices with O(1) insert and lookup and no allocation per use: one stamp
// per element, and a new stamp for every use. An element may carry a value (its local index).
// Per thread, so that vertices may later be relaxed in parallel.
class StampedIndex {
 public:
  void reset(int size) {
    if (static_cast<int>(stamps_.size()) < size) {
      stamps_.resize(size, 0);
      values_.resize(size, -1);
    }
    if (++current_ == 0) {  // wrapped around: forget every old stamp
      std::fill(stamps_.begin(), stamps_.end(), 0);
      current_ = 1;
    }
  }
  bool contains(int k) const { return stamps_[k] == current_; }
  // True when k was not in the set yet.
  bool insert(int k) {
    if (stamps_[k] == current_) return false;
    stamps_[k] = current_;
    return true;
  }
  void set(int k, int value) {
    stamps_[k] = current_;
    values_[k] = value;
  }
  int get(int k) const { return contains(k) ? values_[k] : -1; }

 private:
  std::vector<unsigned> stamps_;
  std::vector<int> values_;
  unsigned current_ = 0;
};

// The distinct per-thread indices: a local domain's growth holds two of them (faces queued and
// faces taken, vertices taken) while the builder fills its own two (local face and vertex
// numbers).
enum class Marks { Queued, Taken, TakenVertices, LocalFaces, LocalVertices };

StampedIndex& marks(Marks which, int size) {
  thread_local std::array<StampedIndex, 5> all;
  StampedIndex& m = all[static_cast<int>(which)];
  m.reset(size);
  return m;
}

// Sorts distinct non-negative ids ascending: LSD radix sort, one pass per 8 bits of the largest
// id. A local domain of a coarse ring has thousands of faces and vertices, sorted on every
// build: comparison sorts were 6 % of a semi-regular level. (Distinct keys: any correct sort
// gives the same order.)
void sort_ids(std::vector<int>& ids) {
  if (ids.size() < 64) {
    std::sort(ids.begin(), ids.end());
    return;
  }
  const int largest = *std::max_element(ids.begin(), ids.end());
  thread_local std::vector<int> buffer;
  buffer.resize(ids.size());
  for (int shift = 0; shift == 0 || (largest >> shift) > 0; shift += 8) {
    std::array<int, 257> start{};
    for (int id : ids) ++start[((id >> shift) & 255) + 1];
    for (int b = 0; b < 256; ++b) start[b + 1] += start[b];
    for (int id : ids) buffer[start[(id >> shift) & 255]++] = id;
    ids.swap(buffer);
  }
}

// The index of `key` in ascending distinct `sorted`, or -1. Branch-free halving (the step is a
// conditional move): every relaxation move maps its ring's link points through local_face, and
// a comparison branch on a random key mispredicts every other step.
int sorted_index(const std::vector<int>& sorted, int key) {
  if (sorted.empty()) return -1;
  const int* base = sorted.data();
  for (std::size_t n = sorted.size(); n > 1; n -= n / 2)
    base = base[n / 2] <= key ? base + n / 2 : base;  // the last element <= key stays in range
  return *base == key ? static_cast<int>(base - sorted.data()) : -1;
}
}  // namespace

int LocalParam::local_face(int d_face) const {
  if (!dense_face_.empty())
    return static_cast<std::size_t>(d_face) < dense_face_.size() ? dense_face_[d_face] : -1;
  return sorted_index(faces_, d_face);
}
int LocalParam::local_vertex(int d_vertex) const { return sorted_index(vertices_, d_vertex); }

void LocalParam::triangle(int i, Vec2 (&t)[3]) const {
  for (int k = 0; k < 3; ++k) t[k] = uv_[local_corners_[i][k]];
}

std::array<double, 4> LocalParam::box(int i) const {
  Vec2 t[3];
  triangle(i, t);
  return box_of(t);
}

std::optional<Vec2> LocalParam::map(const Domain& d, const LinkPoint& lp) const {
  const int lf = local_face(lp.face);
  const auto& c = d.corners(lp.face);
  if (lf >= 0) {
    const auto& lc = local_corners_[lf];
    return uv_[lc[0]] * lp.bary[0] + uv_[lc[1]] * lp.bary[1] + uv_[lc[2]] * lp.bary[2];
  }
  // The point may lie on an edge or vertex of D shared with a face of the domain: then the map is
  // the same through any face containing that edge or vertex.
  int used[3], n = 0;
  for (int k = 0; k < 3; ++k)
    if (lp.bary[k] > 0) used[n++] = k;
  if (n == 3) return std::nullopt;
  int local[3];
  for (int i = 0; i < n; ++i)
    if ((local[i] = local_vertex(c[used[i]])) < 0) return std::nullopt;
  if (n == 2) {
    // The edge must be an edge of the domain, not just two domain vertices.
    bool found = false;
    for (const auto& lc : local_corners_)
      for (int k = 0; k < 3 && !found; ++k)
        if ((lc[k] == local[0] && lc[(k + 1) % 3] == local[1]) ||
            (lc[k] == local[1] && lc[(k + 1) % 3] == local[0]))
          found = true;
    if (!found) return std::nullopt;
  }
  Vec2 p(0, 0);
  for (int i = 0; i < n; ++i) p += uv_[local[i]] * lp.bary[used[i]];
  return p;
}

void LocalParam::faces_near(const std::array<double, 4>& box, std::vector<int>& out) const {
  out.clear();
  if (cell_start_.empty()) {
    scan_faces_near(
        box, [&](int i, const Vec2(&)[3], const std::array<double, 4>&) { out.push_back(i); });
    return;
  }
  auto cell = [&](double x, double x0, int n) {
    return std::clamp(static_cast<int>(std::floor((x - x0) / grid_cell_)), 0, n - 1);
  };
  const int i0 = cell(box[0], grid_x0_, grid_nx_), i1 = cell(box[2], grid_x0_, grid_nx_);
  const int j0 = cell(box[1], grid_y0_, grid_ny_), j1 = cell(box[3], grid_y0_, grid_ny_);
  // A face listed in several cells of the query is reported in one of them only: the first
  // (lowest i and j) of the cells that both its range and the query's cover. Sorting the list
  // with its duplicates and dropping them was 4.5 % of a semi-regular hierarchy's instructions.
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (int k = cell_start_[j * grid_nx_ + i]; k < cell_start_[j * grid_nx_ + i + 1]; ++k) {
        const int f = cell_faces_[k];
        const auto [fi, fj] = first_cell_[f];
        if (std::max(fi, i0) != i || std::max(fj, j0) != j) continue;
        if (boxes_overlap(grid_boxes_[f], box)) out.push_back(f);
      }
  sort_ids(out);
}

std::optional<LinkPoint> LocalParam::locate(const Domain& d, const Vec2& p) const {
  // Pick the triangle in which p is "most inside" (largest minimum barycentric coordinate): robust
  // for points on shared edges and vertices. A face containing p (within the tolerance) has p in
  // its box grown by the tolerance's reach, so faces_near finds every candidate, in the order of
  // a full scan.
  thread_local std::vector<int> candidates;  // the hot path of relaxation: no allocation per call
  if (!cell_start_.empty()) {
    const double e = 1e-9 * grid_cell_;
    faces_near({p[0] - e, p[1] - e, p[0] + e, p[1] + e}, candidates);
  }
  int best = -1;
  double best_min = -kInsideTol;
  Eigen::Vector3d best_b = Eigen::Vector3d::Zero();
  const bool all = cell_start_.empty();
  const int n = all ? num_faces() : static_cast<int>(candidates.size());
  for (int k = 0; k < n; ++k) {
    const int i = all ? k : candidates[k];
    Vec2 t[3];
    triangle(i, t);
    if (orient2d(t[0], t[1], t[2]) <= 0) continue;
    const Eigen::Vector3d b = barycentric2d(p, t[0], t[1], t[2]);
    const double m = b.minCoeff();
    if (m > best_min) {
      best_min = m;
      best = i;
      best_b = b;
    }
  }
  if (best < 0) return std::nullopt;
  (void)d;
  return normalized(LinkPoint{faces_[best], Vec3(best_b[0], best_b[1], best_b[2])});
}

FaceList faces_containing(const Domain& d, const LinkPoint& lp) {
  int nonzero = 0, last = -1, zero = -1;
  for (int k = 0; k < 3; ++k) {
    if (lp.bary[k] > 0) {
      ++nonzero;
      last = k;
    } else {
      zero = k;
    }
  }
  const auto& c = d.corners(lp.face);
  if (nonzero == 1) {
    const auto& ring = d.vertex_faces(c[last]);
    return FaceList(ring.begin(), ring.end());
  }
  if (nonzero == 2) {
    // The edge opposite the zero corner is (zero+1, zero+2), i.e. edge index zero+1.
    const int across = d.neighbor(lp.face, (zero + 1) % 3);
    if (across >= 0) return {lp.face, across};
  }
  return {lp.face};
}

// Assembles a LocalParam from a set of D faces (friend of LocalParam).
class LocalParamBuilder {
 public:
  LocalParamBuilder(const Domain& d, const LocalParamOptions& opt) : d_(d), opt_(opt) {}

  LocalParamResult build(std::vector<int> faces, const UvPlacer* place = nullptr) {
    auto p = std::make_shared<LocalParam>();
    sort_ids(faces);
    p->faces_ = std::move(faces);
    // Local numbers through per-thread indices over D instead of binary searches in the sorted
    // lists: the maps of a coarse M's rings hold thousands of faces (same numbers either way).
    StampedIndex& local_vertex = marks(Marks::LocalVertices, d_.mesh().n_vertices());
    for (int f : p->faces_)
      for (int v : d_.corners(f))
        if (local_vertex.insert(v)) p->vertices_.push_back(v);
    sort_ids(p->vertices_);
    for (std::size_t i = 0; i < p->vertices_.size(); ++i)
      local_vertex.set(p->vertices_[i], static_cast<int>(i));
    p->local_corners_.reserve(p->faces_.size());
    for (int f : p->faces_) {
      const auto& c = d_.corners(f);
      p->local_corners_.push_back(
          {local_vertex.get(c[0]), local_vertex.get(c[1]), local_vertex.get(c[2])});
    }
    StampedIndex& local_face = marks(Marks::LocalFaces, d_.num_faces());
    for (int f : p->faces_) local_face.insert(f);
    std::vector<int> loop;
    if (!boundary_loop(*p, local_face, loop)) return {nullptr, LocalParamStatus::NotDisk};
    bool circle_after_fold = false;
    p->uv_.assign(p->vertices_.size(), Vec2(0, 0));
    if (place) {
      p->kind_ = LocalParam::Kind::Region;
      if (!(*place)(p->vertices_, p->local_corners_, loop, p->uv_) || !is_valid(*p))
        return {nullptr, LocalParamStatus::Folded};
    } else if (!parameterize(*p, loop, circle_after_fold)) {
      return {nullptr, LocalParamStatus::Folded, circle_after_fold};
    }
    build_grid(*p);
    if (opt_.dense_index) {
      p->dense_face_.assign(d_.num_faces(), -1);
      for (int i = 0; i < p->num_faces(); ++i) p->dense_face_[p->faces_[i]] = i;
    }
    if (d_.moved()) {
      p->built_lengths_.reserve(p->faces_.size());
      for (int f : p->faces_) p->built_lengths_.push_back(d_.squared_edge_lengths(f));
    }
    return {std::move(p), LocalParamStatus::Ok, circle_after_fold};
  }

 private:
  // The single boundary loop of a disk, counter-clockwise (faces on its left). Returns false when
  // the face set is not a topological disk (several loops, pinched vertices, or chi != 1).
  bool boundary_loop(const LocalParam& p, const StampedIndex& in_domain,
                     std::vector<int>& loop) const {
    const int nv = static_cast<int>(p.vertices_.size());
    std::vector<int> next(nv, -1);
    int boundary_edges = 0, interior_halfedges = 0;
    for (std::size_t i = 0; i < p.faces_.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int across = d_.neighbor(p.faces_[i], k);
        if (across >= 0 && in_domain.contains(across)) {
          ++interior_halfedges;
          continue;
        }
        const int a = p.local_corners_[i][k], b = p.local_corners_[i][(k + 1) % 3];
        if (next[a] >= 0) return false;  // pinched: two boundary edges leave a
        next[a] = b;
        ++boundary_edges;
      }
    if (boundary_edges < 3) return false;
    const int edges = boundary_edges + interior_halfedges / 2;
    if (nv - edges + static_cast<int>(p.faces_.size()) != 1) return false;
    int start = -1;
    for (int v = 0; v < nv && start < 0; ++v)
      if (next[v] >= 0) start = v;
    for (int v = start; loop.size() <= static_cast<std::size_t>(boundary_edges);) {
      loop.push_back(v);
      v = next[v];
      if (v < 0) return false;
      if (v == start) break;
    }
    return static_cast<int>(loop.size()) == boundary_edges;
  }

  // Sets circle_after_fold when the projected boundary folded and the circle was tried.
  bool parameterize(LocalParam& p, const std::vector<int>& loop, bool& circle_after_fold) const {
    // Fitting plane: area-weighted mean normal of the domain triangles.
    Vec3 n(0, 0, 0), center(0, 0, 0);
    double area = 0;
    for (int f : p.faces_) {
      n += d_.normal(f) * d_.area(f);
      center += d_.centroid(f) * d_.area(f);
      area += d_.area(f);
    }
    if (n.norm() <= 0 || area <= 0) return false;
    n.normalize();
    center /= area;
    double min_cos = 1.0;
    for (int f : p.faces_)
      if (d_.area(f) > 0) min_cos = std::min(min_cos, OpenMesh::dot(n, d_.normal(f)));
    Vec3 e1 = OpenMesh::cross(n, std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0));
    e1.normalize();
    const Vec3 e2 = OpenMesh::cross(n, e1);
    auto project = [&](int local) {
      const Vec3 x = d_.point(p.vertices_[local]) - center;
      return Vec2(OpenMesh::dot(x, e1), OpenMesh::dot(x, e2));
    };

    const bool narrow_cone = min_cos >= std::cos(opt_.projection_cone_degrees * M_PI / 180.0);
    if (narrow_cone && !opt_.circle_boundary) {
      p.kind_ = LocalParam::Kind::Projection;
      for (std::size_t i = 0; i < p.vertices_.size(); ++i) p.uv_[i] = project(static_cast<int>(i));
      if (is_valid(p)) return true;
      if (!opt_.circle_on_first_fold) return false;
    }
    std::vector<char> boundary(p.vertices_.size(), 0);
    for (int v : loop) boundary[v] = 1;
    std::vector<Vec3> positions;
    positions.reserve(p.vertices_.size());
    for (int v : p.vertices_) positions.push_back(d_.point(v));
    thread_local FloaterWeightCache weights;
    weights.bind(d_.revision());
    // One system per thread, reused (its arrays keep their capacity between maps).
    thread_local FloaterSystem system;
    const bool built = system.build(positions, p.local_corners_, boundary, &p.vertices_, &weights);
    if (!narrow_cone && !opt_.circle_boundary) {
      p.kind_ = LocalParam::Kind::ShapePreserving;
      for (int v : loop) p.uv_[v] = project(v);
      if (built && system.solve(p.uv_) && is_valid(p)) return true;
      // Beyond the thesis: a projected boundary that is far from convex can make Floater's map
      // fold, while the plain projection is still one-to-one whenever every domain normal is
      // within 90 degrees of the fitting normal. Trying it costs little and saves the vertex an
      // iteration of standing still (the thesis would skip it).
      if (min_cos > 0) {
        p.kind_ = LocalParam::Kind::Projection;
        for (std::size_t i = 0; i < p.vertices_.size(); ++i)
          p.uv_[i] = project(static_cast<int>(i));
        if (is_valid(p)) return true;
      }
      if (!opt_.circle_on_first_fold) return false;
    }
    // The circle boundary (requested, or the retry after a fold): always one-to-one in exact
    // arithmetic (Tutte). A retry reuses the factored system: only the boundary changed.
    circle_after_fold = !opt_.circle_boundary;
    p.kind_ = LocalParam::Kind::Circle;
    place_on_circle(p, loop);
    return built && system.solve(p.uv_) && is_valid(p);
  }

  // Boundary on a circle by chord length, counter-clockwise, with the loop's perimeter.
  void place_on_circle(LocalParam& p, const std::vector<int>& loop) const {
    std::vector<double> cumulative{0.0};
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Vec3& a = d_.point(p.vertices_[loop[i]]);
      const Vec3& b = d_.point(p.vertices_[loop[(i + 1) % loop.size()]]);
      cumulative.push_back(cumulative.back() + (b - a).norm());
    }
    const double total = std::max(cumulative.back(), 1e-300);
    const double radius = total / (2 * M_PI);
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const double phi = 2 * M_PI * cumulative[i] / total;
      p.uv_[loop[i]] = Vec2(radius * std::cos(phi), radius * std::sin(phi));
    }
  }

  // The grid of a large map (faces_near): about two faces per cell; face boxes grown slightly so
  // that a point on a cell's border finds the faces of both sides.
  static void build_grid(LocalParam& p) {
    if (p.num_faces() < kGridFaces) return;
    std::vector<std::array<double, 4>> boxes(p.faces_.size());
    for (int i = 0; i < p.num_faces(); ++i) boxes[i] = p.box(i);
    std::array<double, 4> all = boxes[0];
    for (const auto& b : boxes)
      all = {std::min(all[0], b[0]), std::min(all[1], b[1]), std::max(all[2], b[2]),
             std::max(all[3], b[3])};
    const double w = all[2] - all[0], h = all[3] - all[1];
    if (!(w > 0 && h > 0)) return;
    p.grid_cell_ = std::sqrt(2.0 * w * h / p.num_faces());
    p.grid_nx_ = std::max(1, static_cast<int>(std::ceil(w / p.grid_cell_)));
    p.grid_ny_ = std::max(1, static_cast<int>(std::ceil(h / p.grid_cell_)));
    p.grid_x0_ = all[0];
    p.grid_y0_ = all[1];
    const int cells = p.grid_nx_ * p.grid_ny_;
    const double e = 1e-6 * p.grid_cell_;
    auto cell = [&](double x, double x0, int n) {
      return std::clamp(static_cast<int>(std::floor((x - x0) / p.grid_cell_)), 0, n - 1);
    };
    // Each face's first cell (lowest i and j), which faces_near reports it in.
    p.first_cell_.resize(p.num_faces());
    for (int f = 0; f < p.num_faces(); ++f)
      p.first_cell_[f] = {cell(boxes[f][0] - e, p.grid_x0_, p.grid_nx_),
                          cell(boxes[f][1] - e, p.grid_y0_, p.grid_ny_)};
    // Two passes over the faces' cell ranges: count per cell, then fill in face order.
    auto for_cells = [&](int f, auto&& visit) {
      const auto& b = boxes[f];
      const auto [i0, j0] = p.first_cell_[f];
      for (int j = j0; j <= cell(b[3] + e, p.grid_y0_, p.grid_ny_); ++j)
        for (int i = i0; i <= cell(b[2] + e, p.grid_x0_, p.grid_nx_); ++i)
          visit(j * p.grid_nx_ + i);
    };
    p.cell_start_.assign(cells + 1, 0);
    for (int f = 0; f < p.num_faces(); ++f) for_cells(f, [&](int c) { ++p.cell_start_[c + 1]; });
    for (int c = 0; c < cells; ++c) p.cell_start_[c + 1] += p.cell_start_[c];
    p.cell_faces_.resize(p.cell_start_[cells]);
    std::vector<int> fill(p.cell_start_.begin(), p.cell_start_.end() - 1);
    for (int f = 0; f < p.num_faces(); ++f)
      for_cells(f, [&](int c) { p.cell_faces_[fill[c]++] = f; });
    p.grid_boxes_ = std::move(boxes);
  }
  static constexpr int kGridFaces = 256;

  // A parameterization is usable when no triangle folds over (all keep counter-clockwise order).
  bool is_valid(const LocalParam& p) const {
    for (int i = 0; i < p.num_faces(); ++i) {
      Vec2 t[3];
      p.triangle(i, t);
      if (!(orient2d(t[0], t[1], t[2]) > 0)) return false;
    }
    return true;
  }

  const Domain& d_;
  const LocalParamOptions& opt_;
};

const char* status_name(LocalParamStatus status) {
  switch (status) {
    case LocalParamStatus::Ok:
      return "ok";
    case LocalParamStatus::NotDisk:
      return "the faces are no disk, even grown to close holes";
    case LocalParamStatus::TooLarge:
      return "too many faces";
    case LocalParamStatus::Folded:
      return "the map folds";
  }
  return "unknown";
}

LocalParamResult build_param_with(const Domain& d, std::vector<int> faces, const UvPlacer& place) {
  const LocalParamOptions opt;
  return LocalParamBuilder(d, opt).build(std::move(faces), &place);
}

LocalParamResult build_local_param(const Domain& d, const Vec3& center, std::span<const int> start,
                                   std::span<const int> required, std::span<const LinkPoint> points,
                                   const LocalParamOptions& opt) {
  // Requirements: each is a set of alternative faces, met when one of them is in the domain.
  // A required face is its own single alternative. (face, requirement) pairs sorted by face
  // stand in for a face -> requirements map: a few dozen entries, looked up by binary search.
  std::vector<std::pair<int, int>> meets;
  int requirements = 0;
  for (int f : required) meets.emplace_back(f, requirements++);
  for (const auto& lp : points) {
    for (int f : faces_containing(d, lp)) meets.emplace_back(f, requirements);
    ++requirements;
  }
  std::sort(meets.begin(), meets.end());
  std::vector<char> met(requirements, 0);
  std::size_t missing = requirements;

  using Entry = std::pair<double, int>;  // (squared distance of centroid to center, face)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> front;
  StampedIndex& queued = marks(Marks::Queued, d.num_faces());
  for (int f : start)
    if (queued.insert(f)) front.push({-1.0, f});  // start faces first

  std::vector<int> faces;
  LocalParamBuilder builder(d, opt);
  // The Euler characteristic V - E + F of the faces taken, kept as they are taken: a disk has 1,
  // so a build (sorting, numbering, tracing the boundary: most of a failed attempt's cost on the
  // large domains of a coarse M) is only tried when it can succeed. The builder's own disk test
  // stays the judge; this only skips attempts it would refuse.
  StampedIndex& taken = marks(Marks::Taken, d.num_faces());
  StampedIndex& taken_vertices = marks(Marks::TakenVertices, d.mesh().n_vertices());
  int euler = 0;
  auto take = [&](int f) {
    ++euler;
    for (int k = 0; k < 3; ++k) {
      const int g = d.neighbor(f, k);
      if (g < 0 || !taken.contains(g)) --euler;  // an edge not shared with a face taken before
    }
    for (int v : d.corners(f))
      if (taken_vertices.insert(v)) ++euler;
    taken.insert(f);
  };

  int extra = 0;
  bool tried_last = false;
  while (!front.empty()) {
    const int f = front.top().second;
    front.pop();
    faces.push_back(f);
    take(f);
    for (auto it = std::lower_bound(meets.begin(), meets.end(), std::pair{f, -1});
         it != meets.end() && it->first == f; ++it)
      if (!met[it->second]) {
        met[it->second] = 1;
        --missing;
      }
    for (int k = 0; k < 3; ++k) {
      const int g = d.neighbor(f, k);
      if (g >= 0 && queued.insert(g)) front.push({(d.centroid(g) - center).sqrnorm(), g});
    }
    if (static_cast<int>(faces.size()) > opt.max_faces)
      return {nullptr, LocalParamStatus::TooLarge};
    tried_last = false;
    if (missing > 0) continue;

    // All requirements are met: accept the first disk. Growing a little further closes holes
    // and removes pinches, so try again every few faces before giving up.
    if (extra % 4 == 0) {
      if (euler == 1) {
        auto result = builder.build(faces);
        if (result.status != LocalParamStatus::NotDisk) return result;
      }
      tried_last = true;
    }
    if (++extra > 48) break;
  }
  if (missing == 0 && !tried_last && euler == 1) {
    auto result = builder.build(faces);  // the front ran out: D itself is small
    if (result.status != LocalParamStatus::NotDisk) return result;
  }
  return {nullptr, LocalParamStatus::NotDisk};
}

}  // namespace dynremesh
