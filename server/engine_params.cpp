#include "server/engine_params.h"

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "core/domain.h"
#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/region_param.h"

namespace dynremesh::service {

using grpc::Status;
using grpc::StatusCode;

namespace {

Status invalid(const std::string& msg) { return Status(StatusCode::INVALID_ARGUMENT, msg); }

// "<where>[i]: vertex v is out of range (D has n vertices)" when v is not a D vertex.
Status check_vertex(std::uint32_t v, const Mesh& d, const std::string& where, std::size_t i) {
  if (v < d.n_vertices()) return Status::OK;
  std::ostringstream msg;
  msg << where << "[" << i << "]: vertex " << v << " is out of range (D has " << d.n_vertices()
      << " vertices)";
  return invalid(msg.str());
}

// A list of D vertex indices, each in range and listed once.
Status to_vertex_list(const google::protobuf::RepeatedField<std::uint32_t>& in, const Mesh& d,
                      const std::string& where, std::vector<int>* out) {
  std::vector<char> seen(d.n_vertices(), 0);
  out->clear();
  for (int i = 0; i < in.size(); ++i) {
    if (Status st = check_vertex(in[i], d, where, i); !st.ok()) return st;
    if (seen[in[i]])
      return invalid(where + "[" + std::to_string(i) + "]: vertex " + std::to_string(in[i]) +
                     " is listed twice");
    seen[in[i]] = 1;
    out->push_back(static_cast<int>(in[i]));
  }
  return Status::OK;
}

// The fairing system of `free` is singular when a connected part of the free vertices reaches no
// held vertex (nothing pins its position); a breadth-first search per part finds that.
Status check_free_parts_held(const Mesh& d, const std::vector<char>& is_free) {
  std::vector<char> seen(d.n_vertices(), 0);
  for (auto start : d.vertices()) {
    if (!is_free[start.idx()] || seen[start.idx()]) continue;
    bool held = false;
    std::vector<VertexHandle> todo{start};
    seen[start.idx()] = 1;
    while (!todo.empty()) {
      const VertexHandle v = todo.back();
      todo.pop_back();
      for (auto n : d.vv_range(v)) {
        if (!is_free[n.idx()]) {
          held = true;
        } else if (!seen[n.idx()]) {
          seen[n.idx()] = 1;
          todo.push_back(n);
        }
      }
    }
    if (!held)
      return invalid("roi: the free vertices around vertex " + std::to_string(start.idx()) +
                     " touch no vertex outside the region or on the handle (the fairing system "
                     "would be singular)");
  }
  return Status::OK;
}

}  // namespace

Status to_skeleton_spec(const v1::SkeletonElements& in, const Mesh& d, const std::string& where,
                        SkeletonSpec* out) {
  *out = {};
  for (int i = 0; i < in.bone_edges_size(); ++i) {
    const auto& e = in.bone_edges(i);
    const std::string name = where + ".bone_edges";
    if (Status st = check_vertex(e.a(), d, name + ".a", i); !st.ok()) return st;
    if (Status st = check_vertex(e.b(), d, name + ".b", i); !st.ok()) return st;
    if (!d.find_halfedge(VertexHandle(e.a()), VertexHandle(e.b())).is_valid()) {
      std::ostringstream msg;
      msg << name << "[" << i << "]: (" << e.a() << ", " << e.b() << ") is not an edge of D";
      return invalid(msg.str());
    }
    out->bone_edges.emplace_back(e.a(), e.b());
  }
  for (int i = 0; i < in.corners_size(); ++i) {
    if (Status st = check_vertex(in.corners(i), d, where + ".corners", i); !st.ok()) return st;
    out->corners.push_back(static_cast<int>(in.corners(i)));
  }
  return Status::OK;
}

Status to_features(const v1::Features& in, const Mesh& d, SkeletonSpec* out, bool* snap) {
  *snap = in.mode() == v1::FEATURES_MODE_SNAP;
  if (in.num_vertices() && in.num_vertices() != d.n_vertices())
    return invalid("features.num_vertices: the selection is for " +
                   std::to_string(in.num_vertices()) + " vertices, D has " +
                   std::to_string(d.n_vertices()));
  SkeletonSpec user;
  if (Status st = to_skeleton_spec(in.user(), d, "features.user", &user); !st.ok()) return st;
  *out = {};
  if (in.mode() == v1::FEATURES_MODE_AUTO) {
    const double angle = in.feature_angle() == 0 ? kDefaultFeatureAngle : in.feature_angle();
    if (!(angle > 0 && angle < 180))
      return invalid("features.feature_angle must be between 0 and 180 degrees, got " +
                     std::to_string(angle));
    *out = detect_features(d, angle);
  } else if (in.mode() != v1::FEATURES_MODE_UNSPECIFIED && in.mode() != v1::FEATURES_MODE_NONE &&
             in.mode() != v1::FEATURES_MODE_SNAP) {
    return invalid("features.mode: unknown mode " + std::to_string(in.mode()));
  }
  out->bone_edges.insert(out->bone_edges.end(), user.bone_edges.begin(), user.bone_edges.end());
  out->corners.insert(out->corners.end(), user.corners.begin(), user.corners.end());
  return Status::OK;
}

Status to_region(const v1::Region& in, const Mesh& d, const std::string& where, RegionSpec* out) {
  *out = {};
  switch (in.shape_case()) {
    case v1::Region::kBall: {
      const auto& b = in.ball();
      if (!std::isfinite(b.x()) || !std::isfinite(b.y()) || !std::isfinite(b.z()))
        return invalid(where + ".ball: the centre must be finite");
      if (!(b.radius() > 0) || !std::isfinite(b.radius()))
        return invalid(where + ".ball.radius must be positive and finite (got " +
                       std::to_string(b.radius()) + ")");
      out->center = Vec3(b.x(), b.y(), b.z());
      out->radius = b.radius();
      break;
    }
    case v1::Region::kFaces: {
      const auto& f = in.faces().faces();
      if (f.empty()) return invalid(where + ".faces is empty (clear the region with no shape)");
      for (int i = 0; i < f.size(); ++i) {
        if (f[i] >= d.n_faces())
          return invalid(where + ".faces[" + std::to_string(i) + "]: face " + std::to_string(f[i]) +
                         " is out of range (D has " + std::to_string(d.n_faces()) + " faces)");
        out->faces.push_back(static_cast<int>(f[i]));
      }
      break;
    }
    default:
      break;
  }
  return Status::OK;
}

Status to_sizing(const v1::Sizing& in, const Mesh& d, const double* target,
                 std::shared_ptr<const SizingField>* out) {
  *out = nullptr;
  try {
    switch (in.mode()) {
      case v1::SIZING_MODE_UNSPECIFIED:
        return Status::OK;
      case v1::SIZING_MODE_UNIFORM:
        if (!target) return invalid("sizing: UNIFORM needs targets");
        *out = std::make_shared<SizingField>(SizingField::uniform(Domain(d), *target));
        return Status::OK;
      case v1::SIZING_MODE_CURVATURE: {
        if (!(in.tolerance() > 0) || !std::isfinite(in.tolerance()))
          return invalid("sizing.tolerance must be positive for CURVATURE");
        if (in.min_edge() < 0 || in.max_edge() < 0 || !std::isfinite(in.min_edge()) ||
            !std::isfinite(in.max_edge()))
          return invalid("sizing.min_edge and max_edge must be >= 0 (0: the default)");
        const Domain dom(d);
        const double mean = dom.mean_edge_length();
        const double lo = in.min_edge() > 0 ? in.min_edge() : 0.5 * mean;
        const double hi = in.max_edge() > 0 ? in.max_edge() : 5.0 * mean;
        if (lo > hi)
          return invalid("sizing.min_edge " + std::to_string(lo) + " exceeds max_edge " +
                         std::to_string(hi));
        *out = std::make_shared<SizingField>(SizingField::curvature(dom, in.tolerance(), lo, hi));
        return Status::OK;
      }
      case v1::SIZING_MODE_VALUES: {
        if (static_cast<std::size_t>(in.values_size()) != d.n_vertices())
          return invalid("sizing.values has " + std::to_string(in.values_size()) +
                         " values, D has " + std::to_string(d.n_vertices()) + " vertices");
        for (int i = 0; i < in.values_size(); ++i)
          if (!(in.values(i) > 0) || !std::isfinite(in.values(i)))
            return invalid("sizing.values[" + std::to_string(i) +
                           "] must be positive and finite (got " + std::to_string(in.values(i)) +
                           ")");
        *out = std::make_shared<SizingField>(
            std::vector<double>(in.values().begin(), in.values().end()));
        return Status::OK;
      }
      default:
        return invalid("sizing.mode: unknown mode " + std::to_string(in.mode()));
    }
  } catch (const InputError& e) {
    return invalid(std::string("sizing: ") + e.what());
  }
}

Status to_handle_edit(const v1::TransformHandleRequest& in, const Mesh& d, EditRegion* region,
                      Eigen::Matrix4d* transform, FairingOptions* options) {
  if (in.roi().empty()) return invalid("roi is empty");
  if (in.handle().empty()) return invalid("handle is empty");
  if (Status st = to_vertex_list(in.roi(), d, "roi", &region->roi); !st.ok()) return st;
  if (Status st = to_vertex_list(in.handle(), d, "handle", &region->handle); !st.ok()) return st;
  std::vector<char> is_free(d.n_vertices(), 0);
  for (int v : region->roi) is_free[v] = 1;
  for (int i = 0; i < in.handle_size(); ++i) {
    if (!is_free[in.handle(i)])
      return invalid("handle[" + std::to_string(i) + "]: vertex " + std::to_string(in.handle(i)) +
                     " is not inside the roi");
  }
  for (int v : region->handle) is_free[v] = 0;
  if (region->roi.size() == region->handle.size())
    return invalid("roi: every vertex is on the handle; no vertex is left to fair");
  if (Status st = check_free_parts_held(d, is_free); !st.ok()) return st;

  if (in.transform_size() != 16)
    return invalid("transform must have 16 values (4x4 row-major), got " +
                   std::to_string(in.transform_size()));
  for (int i = 0; i < 16; ++i) {
    if (!std::isfinite(in.transform(i)))
      return invalid("transform[" + std::to_string(i) + "] is not finite");
    (*transform)(i / 4, i % 4) = in.transform(i);
  }
  const Eigen::Vector4d last = transform->row(3);
  if ((last - Eigen::Vector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
    return invalid("transform: the last row must be 0 0 0 1 (an affine transform)");
  const Eigen::Matrix3d a = transform->topLeftCorner<3, 3>();
  // Relative to the matrix's scale, so that a uniformly tiny scale is not mistaken for singular.
  const double scale = std::max(a.cwiseAbs().maxCoeff(), 1e-300);
  if (!(std::abs(a.determinant()) > 1e-9 * scale * scale * scale))
    return invalid("transform: the 3x3 part is singular (determinant " +
                   std::to_string(a.determinant()) + ")");
  options->energy = in.energy() == v1::FAIRING_ENERGY_MEMBRANE ? FairingEnergy::Membrane
                                                               : FairingEnergy::ThinPlate;
  if (in.energy() != v1::FAIRING_ENERGY_MEMBRANE && in.energy() != v1::FAIRING_ENERGY_THIN_PLATE)
    return invalid("energy: unknown value " + std::to_string(in.energy()));
  return Status::OK;
}

ActiveSetParams session_active_set(bool enabled) {
  ActiveSetParams p;
  p.enabled = enabled;
  // Measured on bunny at ~100k faces (bench/service, server/README.md): tau = 0.1 L leaves
  // about 1 % of the vertices active from iteration 23 on.
  p.tau = 0.1;
  p.full_iterations = 3;
  p.full_sweep_every = 0;
  // The whole-mesh check when the set runs empty stays one full step: spread over 16 slices it
  // made the slowest frame half as slow but the mean step 30 % slower (bench/service, bunny at
  // 110k faces, iterations 14-60: 89 against 69 ms), since each slice's seeds spread while the
  // next slices are checked (server/README.md).
  p.check_slices = 1;
  // ... but a probe first (active_set.h): DCM over all of M and a look at where relaxing would
  // take each vertex whose ring changed since it was last asked; a full relaxation only when
  // that seeds nothing (bench/service, server/README.md).
  p.probe = true;
  return p;
}

Status check_region_map(v1::RegionMapMode mode) {
  if (v1::RegionMapMode_IsValid(mode)) return Status::OK;
  return invalid("region_map: unknown value " + std::to_string(mode));
}

void apply_region_map(Remesher& engine, v1::RegionMapMode mode) {
  if (mode == v1::REGION_MAP_MODE_AUTO) engine.use_region_map(kRegionMapMaxAnisotropy);
  if (mode == v1::REGION_MAP_MODE_WHOLE) engine.use_region_map();
}

Status to_active_set(v1::ActiveSetMode mode, bool batch, ActiveSetParams* out) {
  switch (mode) {
    case v1::ACTIVE_SET_MODE_UNSPECIFIED:
      *out = session_active_set(!batch);
      return Status::OK;
    case v1::ACTIVE_SET_MODE_ON:
      *out = session_active_set(true);
      return Status::OK;
    case v1::ACTIVE_SET_MODE_OFF:
      *out = session_active_set(false);
      return Status::OK;
    default:
      return invalid("active_set: unknown value " + std::to_string(mode));
  }
}

}  // namespace dynremesh::service
