#pragma once
// Discrete fairing for freeform modeling (thesis 4.4.1). A region of influence R (D vertices) is
// re-shaped by minimising a membrane (Laplacian) or thin-plate (bi-Laplacian) energy while the
// vertices outside R and the handle H (a subset of R moved by a 4x4 affine transform) are held.
// The energy at a free vertex reaches two rings out, so holding everything outside R fixes the
// two rings next to the region: the C1 boundary condition of Fig. 4.4 (C0 at the handle).
//
// The linear system depends only on the connectivity, the original geometry (for the weights)
// and which vertices are free, never on the handle transform: `FairingSystem` factors it once
// (sparse Cholesky, core/sparse_cholesky.h) and every new transform costs a sparse product and a
// back-substitution.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "core/fairing_energy.h"
#include "core/mesh.h"
#include "core/sparse_cholesky.h"

namespace dynremesh {

struct FairingOptions {
  FairingEnergy energy = FairingEnergy::ThinPlate;
  FairingWeights weights = FairingWeights::Cotangent;
  // The backend of the factorization; every backend gives the same minimiser up to round-off.
  CholeskySolver solver = CholeskySolver::Default;
};

// The user's edit: the region of influence and the handle inside it (D vertex indices).
struct EditRegion {
  std::vector<int> roi;
  std::vector<int> handle;
};

// Checks indices against the mesh, that the handle lies inside the region and that the region
// leaves at least one free vertex. Throws InputError naming the offending entry.
void validate_region(const Mesh& mesh, const EditRegion& region);

// The factored fairing problem for one set of free vertices.
class FairingSystem {
 public:
  // Weights are measured on `mesh`'s current geometry. Throws InputError when the system is
  // singular (a connected part of the free vertices touches no held vertex).
  FairingSystem(const Mesh& mesh, const std::vector<int>& free_vertices, FairingOptions options);
  // The same system cut from an energy assembled before (its rows must include every free
  // vertex): several free sets of one energy share the assembly. `mesh` is the one `energy` was
  // measured on.
  FairingSystem(const Mesh& mesh, const EnergyHessian& energy,
                const std::vector<int>& free_vertices,
                CholeskySolver solver = CholeskySolver::Default);

  // Overwrites the free vertices' entries of `field` (one value per mesh vertex: positions, or
  // displacements, the system is linear) with the energy minimiser given the other entries.
  void solve(std::vector<Vec3>& field) const;

  const std::vector<int>& free_vertices() const { return free_; }
  // The backend that factored the system (Default resolved; a failed supernodal LL^T falls
  // back to SimplicialLDLT).
  CholeskySolver solver() const { return factor_.used(); }

 private:
  std::vector<int> free_;
  std::vector<int> held_;  // held vertices the free rows reach (<= two rings out)
  Eigen::SparseMatrix<double, Eigen::RowMajor> A_fh_;  // free rows x held columns
  SparseCholesky factor_;                              // of the free rows x free columns
};

// Applies the 4x4 affine transform (column vectors, last row ignored) to a point.
Vec3 transform_point(const Eigen::Matrix4d& t, const Vec3& p);

// A freeform edit on one region + handle, factored once (thesis 4.4.1).
class FreeformEdit {
 public:
  FreeformEdit(const Mesh& mesh, EditRegion region, FairingOptions options = {});

  // The deformed mesh positions (every vertex): the handle's displacement T p - p is faired over
  // the region and added to the original. Identity leaves the mesh unchanged; detail inside the
  // region rides along in global coordinates (use MultiresEdit for detail in local frames).
  std::vector<Vec3> deform(const Eigen::Matrix4d& t) const;

  // The fair surface itself: region vertices at the energy minimiser with the handle at T p
  // (the smooth base of multiresolution modeling, Fig. 4.5 centre).
  std::vector<Vec3> fair(const Eigen::Matrix4d& t) const;

  const EditRegion& region() const { return region_; }
  const std::vector<Vec3>& original() const { return original_; }

 private:
  EditRegion region_;
  std::vector<Vec3> original_;
  FairingSystem system_;
};

}  // namespace dynremesh
