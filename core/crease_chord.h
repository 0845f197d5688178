#pragma once
// Beyond the thesis, a chord tolerance on creases: an M bone edge may cut its curved crease of D
// by at most a fraction of the local target edge L (RemeshParams::crease_chord_tolerance, 3 %).
// DCM's band alone lets bone edges be as long on a tight curve (a hole's rim) as on a straight
// crease, and the chord then leaves the crease by L^2 / 8R. DCM splits bone edges that cut their
// crease by more (down to half of eps_min) and refuses the collapses that would make one, and a
// bone vertex's slide may not make one of its two bone edges cut it by more than it did: the
// skeleton stays within ~3 % of L of D's creases, a bone edge spanning at most ~14 degrees of a
// circular crease. Creases only: on D's boundary the extra splits cost beetle.off its 20-degree
// minimum angle (26.9 -> 18.2).

#include <optional>

#include "core/remesh_context.h"

namespace dynremesh {

// RemeshParams::crease_chord_tolerance x the local target edge (the sizing field's, if any)
// between a and b.
double crease_chord_tolerance(const RemeshContext& ctx, const LinkPoint& a, const LinkPoint& b);

// How far an M bone edge between link points a and b cuts its crease beyond the tolerance (the
// deviation minus the tolerance: <= 0 within it); nullopt when the tolerance is off or b is not
// reached from a along D's bones.
std::optional<double> crease_chord_excess(const RemeshContext& ctx, const LinkPoint& a,
                                          const LinkPoint& b);

}  // namespace dynremesh
