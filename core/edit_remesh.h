#pragma once
// Modeling with changing connectivity, approach 1 of thesis 4.4.5: the mesh coming out of the
// multiresolution edit becomes the domain D and is remeshed, so triangles stretched or squeezed
// by the edit get a fresh, well-shaped connectivity. Here the remesh starts from M0 = the edited
// D (one edit, as the CLI does); the thesis' interactive loop, which keeps one M and only
// re-relaxes where D changed, needs a Remesher that accepts new D positions (not built).
#include <string>

#include "core/mesh.h"

namespace dynremesh {

struct EditRemeshOptions {
  double target_edge = 0;  // absolute L (the band 4/5 L .. 4/3 L); must be > 0
  int iterations = 5;
  std::string features = "auto";
  double feature_angle = 40;  // kDefaultFeatureAngle
};

Mesh remesh_edited(const Mesh& edited, const EditRemeshOptions& options);

}  // namespace dynremesh
