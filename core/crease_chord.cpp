#include "core/crease_chord.h"

#include "core/bone_slide.h"
#include "core/sizing_field.h"
#include "core/skeleton.h"

namespace dynremesh {

double crease_chord_tolerance(const RemeshContext& ctx, const LinkPoint& a, const LinkPoint& b) {
  double scale = 1.0;
  if (ctx.params.sizing)
    scale = 0.5 * (band_scale(ctx.params, ctx.domain, a) + band_scale(ctx.params, ctx.domain, b));
  return ctx.params.crease_chord_tolerance * ctx.params.targets.target() * scale;
}

std::optional<double> crease_chord_excess(const RemeshContext& ctx, const LinkPoint& a,
                                          const LinkPoint& b) {
  if (!(ctx.params.crease_chord_tolerance > 0)) return std::nullopt;
  const auto dev = bone_chord_deviation(ctx.domain, ctx.skeleton->domain_skeleton(), a, b);
  if (!dev) return std::nullopt;
  return *dev - crease_chord_tolerance(ctx, a, b);
}

}  // namespace dynremesh
