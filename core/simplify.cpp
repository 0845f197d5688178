#include "core/simplify.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/errors.h"
#include "core/remesher.h"

namespace dynremesh {

double surface_area(const Mesh& m) {
  double a = 0;
  for (auto f : m.faces()) a += m.calc_face_area(f);
  return a;
}

double edge_for_faces(double area, std::size_t n) {
  return std::sqrt(4 * area / (std::sqrt(3.0) * static_cast<double>(n)));
}

SimplifyOrder parse_simplify_order(const std::string& name) {
  if (name == "quadric") return SimplifyOrder::Quadric;
  if (name == "coarse-eps") return SimplifyOrder::CoarseEps;
  throw InputError("unknown simplification order '" + name + "' (use quadric or coarse-eps)");
}

namespace {

void validate(const SimplifyOptions& o) {
  if (o.faces.has_value() == o.target_edge.has_value())
    throw InputError("give exactly one of a face count (--faces N) or --target-edge L");
  if (o.faces && *o.faces < 4) throw InputError("the face count must be at least 4");
  if (o.target_edge && !(*o.target_edge > 0 && std::isfinite(*o.target_edge)))
    throw InputError("--target-edge must be positive and finite");
  if (!(o.tolerance > 0)) throw InputError("the face-count tolerance must be positive");
}

// Steps until the face count settles (changes by less than 1 % over an iteration, after at
// least three) or `limit` iterations; returns the iterations done.
int settle(Remesher& r, int limit, int round, const SimplifyOptions& o) {
  std::size_t previous = r.num_faces();
  int done = 0;
  while (done < limit) {
    const ChangeSet cs = r.step();
    ++done;
    if (o.progress) o.progress(round, done, cs.num_faces, r.params().targets.target());
    const double change = std::abs(double(cs.num_faces) - double(previous));
    previous = cs.num_faces;
    if (r.converged() || (done >= 3 && change < 0.01 * double(cs.num_faces))) break;
  }
  return done;
}

// The progressive coarsening: one step at each target L0 g, L0 g^2, ... below `final_edge`, L0
// the current mean edge of M. Returns the steps done and sets `density` to the last step's face
// count over the count of equilateral triangles of its L on `area` (the remesher settles at a
// fairly constant multiple of that, ~1.2, so the first round can aim at the count directly).
int coarsen(Remesher& r, double final_edge, double area, const SimplifyOptions& o,
            double& density) {
  density = 1.0;
  if (!(o.coarsening_factor > 1)) return 0;
  int steps = 0;
  for (double l = mean_edge_length(r.mesh()) * o.coarsening_factor; l < final_edge;
       l *= o.coarsening_factor) {
    r.set_targets(EdgeTargets::from_length(l));
    const ChangeSet cs = r.step();
    ++steps;
    density = double(cs.num_faces) / (area / (std::sqrt(3.0) / 4 * l * l));
    if (o.progress) o.progress(-1, steps, cs.num_faces, l);
    spdlog::debug("simplify coarsening step {}: L = {:.4g}, {} faces ({:.3f} x equilateral)", steps,
                  l, cs.num_faces, density);
  }
  return steps;
}

// The quadric order: collapses straight to the count, then the angle polish.
SimplifyResult simplify_quadric(Remesher& r, const SimplifyOptions& o) {
  SimplifyResult out;
  const double area = surface_area(r.domain().mesh());
  QuadricCoarsenOptions qo = o.quadric;
  qo.faces = o.faces ? *o.faces
                     : std::max<std::size_t>(
                           4, std::size_t(std::lround(
                                  area / (std::sqrt(3.0) / 4 * *o.target_edge * *o.target_edge))));
  // The collapses and the polish's flips read no C(Delta), and the polish measures every face
  // before its relaxation: the upkeep in between would be thrown away.
  r.pause_coverage();
  const QuadricCoarsenReport report = quadric_coarsen(r, qo);
  polish_angles(r, o.polish);
  out.mesh = r.result();
  out.faces = r.num_faces();
  out.target_edge = o.target_edge ? *o.target_edge : edge_for_faces(area, qo.faces);
  out.rounds = 1;
  out.iterations = o.polish.relax_sweeps;
  const double n = double(qo.faces), f = double(out.faces);
  out.reached = o.target_edge || (report.reached && std::abs(f - n) <= o.tolerance * n);
  return out;
}

}  // namespace

double simplify_target_edge(const Mesh& d, const SimplifyOptions& o) {
  validate(o);
  return o.target_edge ? *o.target_edge : edge_for_faces(surface_area(d), *o.faces);
}

SimplifyResult simplify(const Mesh& d, const SimplifyOptions& o) {
  RemeshParams params;
  params.targets = EdgeTargets::from_length(simplify_target_edge(d, o));
  params.skeleton = o.skeleton;
  Remesher r(d, params);
  return simplify(r, o);
}

namespace {
SimplifyResult simplify_with(Remesher& r, const SimplifyOptions& o);
}  // namespace

SimplifyResult simplify(Remesher& r, const SimplifyOptions& o) {
  validate(o);
  // No chord tolerance on creases while coarsening (RemeshParams::crease_chord_tolerance): at a
  // few hundred faces it would spend them on splitting round creases (fandisk at 2 %: Hausdorff
  // 0.12x -> 0.41x the quadric decimater's, min angle 10.3 -> 5.5 degrees).
  // Nor the refinement of parts thinner than L (RemeshParams::follow_thin_parts): a coarse mesh
  // cannot follow them, and must reach its count.
  const double chord = r.params().crease_chord_tolerance;
  const bool follow = r.params().follow_thin_parts;
  r.set_crease_chord_tolerance(0);
  r.set_follow_thin_parts(false);
  SimplifyResult out = simplify_with(r, o);
  r.set_crease_chord_tolerance(chord);
  r.set_follow_thin_parts(follow);
  return out;
}

namespace {
SimplifyResult simplify_with(Remesher& r, const SimplifyOptions& o) {
  if (o.order == SimplifyOrder::Quadric) return simplify_quadric(r, o);
  SimplifyResult out;
  const double area = surface_area(r.domain().mesh());
  out.target_edge = o.target_edge ? *o.target_edge : edge_for_faces(area, *o.faces);
  const bool relax_after_collapse = r.params().relax_after_collapse;
  r.set_relax_after_collapse(o.relax_after_collapse);
  double density = 1.0;
  out.coarsening_steps = coarsen(r, out.target_edge, area, o, density);
  if (o.faces) out.target_edge *= std::sqrt(density);  // faces ~ density / L^2
  r.set_targets(EdgeTargets::from_length(out.target_edge));
  if (o.target_edge) {
    out.iterations = settle(r, 4 * o.round_iterations, 0, o);
    out.rounds = 1;
  } else {
    const double n = static_cast<double>(*o.faces);
    out.reached = false;
    for (int round = 0; round < o.max_rounds; ++round) {
      // The first round coarsens from the last coarsening step (or from D's resolution) and
      // needs the most iterations.
      out.iterations += settle(r, (round == 0 ? 3 : 1) * o.round_iterations, round, o);
      ++out.rounds;
      const double f = static_cast<double>(r.num_faces());
      spdlog::debug("simplify round {}: L = {:.4g}, {} faces (want {})", round, out.target_edge, f,
                    n);
      if (std::abs(f - n) <= o.tolerance * n) {
        out.reached = true;
        break;
      }
      out.target_edge *= std::sqrt(f / n);
      r.set_targets(EdgeTargets::from_length(out.target_edge));
    }
  }
  r.set_relax_after_collapse(relax_after_collapse);
  out.mesh = r.result();
  out.faces = r.num_faces();
  return out;
}
}  // namespace

}  // namespace dynremesh
