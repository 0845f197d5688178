#include "core/sizing_field.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/errors.h"
#include "core/remesh_params.h"

namespace dynremesh {

SizingField::SizingField(std::vector<double> per_vertex) : values_(std::move(per_vertex)) {
  for (std::size_t i = 0; i < values_.size(); ++i)
    if (!std::isfinite(values_[i]) || !(values_[i] > 0)) {
      std::ostringstream msg;
      msg << "sizing value of vertex " << i << " must be positive and finite (got " << values_[i]
          << ")";
      throw InputError(msg.str());
    }
}

SizingField SizingField::uniform(const Domain& d, double length) {
  return SizingField(std::vector<double>(d.mesh().n_vertices(), length));
}

double SizingField::at(const Domain& d, const LinkPoint& lp) const {
  const auto& c = d.corners(lp.face);
  const double a = values_[c[0]], b = values_[c[1]], e = values_[c[2]];
  if (a == b && b == e) return a;  // exact on uniform faces (bit-identical uniform remesh)
  return a * lp.bary[0] + b * lp.bary[1] + e * lp.bary[2];
}

double SizingField::median() const {
  std::vector<double> v(values_);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double band_scale(const RemeshParams& p, const Domain& d, const LinkPoint& lp) {
  if (!p.sizing) return 1.0;
  return p.sizing->at(d, lp) / p.targets.target();
}

namespace {

// The D vertices within two edges of v (v excluded).
std::vector<int> two_ring(const Mesh& m, int v) {
  std::vector<int> out;
  auto add = [&](int u) {
    if (u != v && std::find(out.begin(), out.end(), u) == out.end()) out.push_back(u);
  };
  for (auto n : m.vv_range(VertexHandle(v))) add(n.idx());
  const std::size_t first_ring = out.size();
  for (std::size_t i = 0; i < first_ring; ++i)
    for (auto n : m.vv_range(VertexHandle(out[i]))) add(n.idx());
  return out;
}

Vec3 area_weighted_normal(const Domain& d, int v) {
  Vec3 n(0, 0, 0);
  for (int f : d.vertex_faces(v)) n += d.normal(f) * d.area(f);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : n;
}

// Maximum |principal curvature| of the graph z = f(x, y) at the origin, given its first and
// second derivatives: the eigenvalues of the shape operator I^-1 II.
double max_abs_principal(double fx, double fy, double fxx, double fxy, double fyy) {
  const double w = std::sqrt(1 + fx * fx + fy * fy);
  Eigen::Matrix2d first, second;
  first << 1 + fx * fx, fx * fy, fx * fy, 1 + fy * fy;
  second << fxx / w, fxy / w, fxy / w, fyy / w;
  const Eigen::Matrix2d shape = first.inverse() * second;
  const Eigen::Vector2cd ev = shape.eigenvalues();
  return std::max(std::abs(ev[0].real()), std::abs(ev[1].real()));
}

double fit_vertex(const Domain& d, int v) {
  const Vec3 n = area_weighted_normal(d, v);
  const std::vector<int> ring = two_ring(d.mesh(), v);
  if (ring.size() < 3 || n.norm() == 0) return 0.0;
  // A tangent frame; coordinates scaled by the mean distance for a well-conditioned fit.
  const Vec3 helper = std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 t1 = OpenMesh::cross(n, helper).normalized();
  const Vec3 t2 = OpenMesh::cross(n, t1);
  const Vec3& p = d.point(v);
  double h = 0;
  for (int u : ring) h += (d.point(u) - p).norm();
  h /= ring.size();
  if (!(h > 0)) return 0.0;
  const bool linear = ring.size() >= 5;
  const int cols = linear ? 5 : 3;
  Eigen::MatrixXd a(ring.size(), cols);
  Eigen::VectorXd z(ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Vec3 q = (d.point(ring[i]) - p) / h;
    const double x = OpenMesh::dot(q, t1), y = OpenMesh::dot(q, t2);
    a(i, 0) = x * x, a(i, 1) = x * y, a(i, 2) = y * y;
    if (linear) a(i, 3) = x, a(i, 4) = y;
    z[i] = OpenMesh::dot(q, n);
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(z);
  if (!c.allFinite()) return 0.0;
  const double fx = linear ? c[3] : 0, fy = linear ? c[4] : 0;
  // Curvature scales inversely with length: undo the scaling by h.
  return max_abs_principal(fx, fy, 2 * c[0], c[1], 2 * c[2]) / h;
}

// One pass of 1-ring averaging (the vertex itself included).
std::vector<double> ring_average(const Mesh& m, const std::vector<double>& x) {
  std::vector<double> out(x.size());
  for (std::size_t v = 0; v < x.size(); ++v) {
    double sum = x[v];
    int n = 1;
    for (auto u : m.vv_range(VertexHandle(int(v)))) sum += x[u.idx()], ++n;
    out[v] = sum / n;
  }
  return out;
}

}  // namespace

std::vector<double> max_abs_curvature(const Domain& d, int smoothing) {
  std::vector<double> k(d.mesh().n_vertices(), 0.0);
  for (std::size_t v = 0; v < k.size(); ++v)
    if (!d.vertex_faces(int(v)).empty()) k[v] = fit_vertex(d, int(v));
  for (int pass = 0; pass < smoothing; ++pass) k = ring_average(d.mesh(), k);
  return k;
}

double curvature_target_length(double kappa, double tolerance, double min_edge, double max_edge) {
  if (!(kappa > 0)) return max_edge;
  // Beyond kappa = 1 / eps the formula falls to 0 (and below it is undefined); continue it with
  // its value at that point, sqrt(3) / kappa, so that L keeps decreasing with the curvature.
  const double l = tolerance * kappa <= 1
                       ? std::sqrt(6 * tolerance / kappa - 3 * tolerance * tolerance)
                       : std::sqrt(3.0) / kappa;
  return std::clamp(l, min_edge, max_edge);
}

SizingField SizingField::curvature(const Domain& d, double tolerance, double min_edge,
                                   double max_edge) {
  std::ostringstream msg;
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    msg << "sizing tolerance must be positive and finite (got " << tolerance << ")";
  else if (!(min_edge > 0) || !std::isfinite(max_edge) || !(max_edge >= min_edge))
    msg << "sizing needs 0 < min-edge <= max-edge (got " << min_edge << ", " << max_edge << ")";
  if (!msg.str().empty()) throw InputError(msg.str());
  std::vector<double> k = max_abs_curvature(d);
  for (double& x : k) x = curvature_target_length(x, tolerance, min_edge, max_edge);
  return SizingField(std::move(k));
}

namespace {

[[noreturn]] void file_error(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

std::vector<double> read_text(std::istream& in, const std::string& path) {
  std::vector<double> out;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream s(line);
    double x;
    std::string rest;
    if (!(s >> x) || (s >> rest))
      file_error(path + ":" + std::to_string(number), "expected one number, got '" + line + "'");
    if (!std::isfinite(x) || !(x > 0))
      file_error(path + ":" + std::to_string(number),
                 "sizing value must be positive and finite (got " + line + ")");
    out.push_back(x);
  }
  return out;
}

std::vector<double> read_json(std::istream& in, const std::string& path) {
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    file_error(path, std::string("not valid JSON: ") + e.what());
  }
  if (j.is_object()) {
    if (j.value("format", "") != "dynremesh-sizing")
      file_error(path, "expected \"format\": \"dynremesh-sizing\"");
    if (!j.contains("values")) file_error(path, "missing \"values\"");
    j = j["values"];
  }
  if (!j.is_array()) file_error(path, "expected an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& x = j[i];
    if (!x.is_number() || !(x.get<double>() > 0) || !std::isfinite(x.get<double>()))
      file_error(path + ": values[" + std::to_string(i) + "]",
                 "sizing value must be a positive finite number (got " + x.dump() + ")");
    out.push_back(x.get<double>());
  }
  return out;
}

}  // namespace

SizingField SizingField::from_file(const std::string& path, const Domain& d) {
  std::ifstream in(path);
  if (!in) file_error(path, "cannot open the sizing file");
  const int first = (in >> std::ws).peek();
  const std::vector<double> values =
      first == '{' || first == '[' ? read_json(in, path) : read_text(in, path);
  if (values.size() != d.mesh().n_vertices())
    file_error(path, std::to_string(values.size()) + " sizing values for a mesh of " +
                         std::to_string(d.mesh().n_vertices()) + " vertices");
  return SizingField(values);
}

}  // namespace dynremesh
