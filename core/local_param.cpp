#include "core/local_param.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "core/shape_preserving.h"

namespace dynremesh {

namespace {
constexpr double kInsideTol = 1e-12;

int sorted_index(const std::vector<int>& sorted, int key) {
  auto it = std::lower_bound(sorted.begin(), sorted.end(), key);
  return (it != sorted.end() && *it == key) ? static_cast<int>(it - sorted.begin()) : -1;
}
}  // namespace

int LocalParam::local_face(int d_face) const { return sorted_index(faces_, d_face); }
int LocalParam::local_vertex(int d_vertex) const { return sorted_index(vertices_, d_vertex); }

void LocalParam::triangle(int i, Vec2 (&t)[3]) const {
  for (int k = 0; k < 3; ++k) t[k] = uv_[local_corners_[i][k]];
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

std::optional<LinkPoint> LocalParam::locate(const Domain& d, const Vec2& p) const {
  // Pick the triangle in which p is "most inside" (largest minimum barycentric coordinate): robust
  // for points on shared edges and vertices.
  int best = -1;
  double best_min = -kInsideTol;
  Eigen::Vector3d best_b = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_faces(); ++i) {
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

std::vector<int> faces_containing(const Domain& d, const LinkPoint& lp) {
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
  if (nonzero == 1) return d.vertex_faces(c[last]);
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
    std::sort(faces.begin(), faces.end());
    p->faces_ = std::move(faces);
    for (int f : p->faces_)
      for (int v : d_.corners(f)) p->vertices_.push_back(v);
    std::sort(p->vertices_.begin(), p->vertices_.end());
    p->vertices_.erase(std::unique(p->vertices_.begin(), p->vertices_.end()), p->vertices_.end());
    p->local_corners_.reserve(p->faces_.size());
    for (int f : p->faces_) {
      const auto& c = d_.corners(f);
      p->local_corners_.push_back(
          {p->local_vertex(c[0]), p->local_vertex(c[1]), p->local_vertex(c[2])});
    }
    std::vector<int> loop;
    if (!boundary_loop(*p, loop)) return {nullptr, LocalParamStatus::NotDisk};
    p->uv_.assign(p->vertices_.size(), Vec2(0, 0));
    if (place) {
      p->kind_ = LocalParam::Kind::Region;
      if (!(*place)(p->vertices_, p->local_corners_, loop, p->uv_) || !is_valid(*p))
        return {nullptr, LocalParamStatus::Folded};
    } else if (!parameterize(*p, loop)) {
      return {nullptr, LocalParamStatus::Folded};
    }
    compute_boxes(*p);
    return {std::move(p), LocalParamStatus::Ok};
  }

 private:
  // The single boundary loop of a disk, counter-clockwise (faces on its left). Returns false when
  // the face set is not a topological disk (several loops, pinched vertices, or chi != 1).
  bool boundary_loop(const LocalParam& p, std::vector<int>& loop) const {
    const int nv = static_cast<int>(p.vertices_.size());
    std::vector<int> next(nv, -1);
    int boundary_edges = 0, interior_halfedges = 0;
    for (std::size_t i = 0; i < p.faces_.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int across = d_.neighbor(p.faces_[i], k);
        if (across >= 0 && p.contains_face(across)) {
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

  bool parameterize(LocalParam& p, const std::vector<int>& loop) const {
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
      return is_valid(p);
    }
    std::vector<char> boundary(p.vertices_.size(), 0);
    for (int v : loop) boundary[v] = 1;
    if (opt_.circle_boundary) {
      p.kind_ = LocalParam::Kind::Circle;
      place_on_circle(p, loop);
    } else {
      p.kind_ = LocalParam::Kind::ShapePreserving;
      for (int v : loop) p.uv_[v] = project(v);
    }
    std::vector<Vec3> positions;
    positions.reserve(p.vertices_.size());
    for (int v : p.vertices_) positions.push_back(d_.point(v));
    if (shape_preserving_parameterization(positions, p.local_corners_, boundary, p.uv_) &&
        is_valid(p))
      return true;
    if (opt_.circle_boundary) return false;
    // Beyond the thesis: a projected boundary that is far from convex can make Floater's map
    // fold, while the plain projection is still one-to-one whenever every domain normal is
    // within 90 degrees of the fitting normal. Trying it costs little and saves the vertex an
    // iteration of standing still (the thesis would skip it).
    if (min_cos <= 0) return false;
    p.kind_ = LocalParam::Kind::Projection;
    for (std::size_t i = 0; i < p.vertices_.size(); ++i) p.uv_[i] = project(static_cast<int>(i));
    return is_valid(p);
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

  // Per-face boxes: coverage measurement tests every local face against each moved triangle.
  static void compute_boxes(LocalParam& p) {
    p.boxes_.resize(p.faces_.size());
    for (int i = 0; i < p.num_faces(); ++i) {
      Vec2 t[3];
      p.triangle(i, t);
      p.boxes_[i] = {
          std::min({t[0].x(), t[1].x(), t[2].x()}), std::min({t[0].y(), t[1].y(), t[2].y()}),
          std::max({t[0].x(), t[1].x(), t[2].x()}), std::max({t[0].y(), t[1].y(), t[2].y()})};
    }
  }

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

LocalParamResult build_param_with(const Domain& d, std::vector<int> faces, const UvPlacer& place) {
  const LocalParamOptions opt;
  return LocalParamBuilder(d, opt).build(std::move(faces), &place);
}

LocalParamResult build_local_param(const Domain& d, const Vec3& center, std::span<const int> start,
                                   std::span<const int> required, std::span<const LinkPoint> points,
                                   const LocalParamOptions& opt) {
  // Requirements: each is a set of alternative faces, met when one of them is in the domain.
  // A required face is its own single alternative.
  std::vector<std::vector<int>> alternatives;
  for (int f : required) alternatives.push_back({f});
  for (const auto& lp : points) alternatives.push_back(faces_containing(d, lp));
  std::unordered_map<int, std::vector<int>> meets;  // face -> requirements it meets
  for (std::size_t r = 0; r < alternatives.size(); ++r)
    for (int f : alternatives[r]) meets[f].push_back(static_cast<int>(r));
  std::vector<char> met(alternatives.size(), 0);
  std::size_t missing = alternatives.size();

  using Entry = std::pair<double, int>;  // (squared distance of centroid to center, face)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> front;
  std::unordered_set<int> queued;  // membership only: iteration order never depends on it
  for (int f : start)
    if (queued.insert(f).second) front.push({-1.0, f});  // start faces first

  std::vector<int> faces;
  LocalParamBuilder builder(d, opt);

  int extra = 0;
  bool tried_last = false;
  while (!front.empty()) {
    const int f = front.top().second;
    front.pop();
    faces.push_back(f);
    if (auto it = meets.find(f); it != meets.end())
      for (int r : it->second)
        if (!met[r]) {
          met[r] = 1;
          --missing;
        }
    for (int k = 0; k < 3; ++k) {
      const int g = d.neighbor(f, k);
      if (g >= 0 && queued.insert(g).second) front.push({(d.centroid(g) - center).sqrnorm(), g});
    }
    if (static_cast<int>(faces.size()) > opt.max_faces)
      return {nullptr, LocalParamStatus::TooLarge};
    tried_last = false;
    if (missing > 0) continue;

    // All requirements are met: accept the first disk. Growing a little further closes holes
    // and removes pinches, so try again every few faces before giving up.
    if (extra % 4 == 0) {
      auto result = builder.build(faces);
      if (result.status != LocalParamStatus::NotDisk) return result;
      tried_last = true;
    }
    if (++extra > 48) break;
  }
  if (missing == 0 && !tried_last) {
    auto result = builder.build(faces);  // the front ran out: D itself is small
    if (result.status != LocalParamStatus::NotDisk) return result;
  }
  return {nullptr, LocalParamStatus::NotDisk};
}

}  // namespace dynremesh
