#pragma once
// Modeling with changing connectivity (thesis 4.4.5): a remesh M kept across the edits of a
// multiresolution modeling session, its connectivity adapting to what the edits stretch or
// squeeze. Both of the thesis' approaches start from M = a copy of the unedited mesh D with the
// one-to-one link and feed every edit to the same Remesher as new D positions
// (Remesher::move_domain): M follows D through its link and the incremental steps after the edit
// work only near the edited region (the rest of M stays as it was, bit for bit).
//   - Approach 1: relaxation in the usual small local parameterizations of the edited D. Even a
//     small edit re-relaxes its region, which can change its triangulation completely.
//   - Approach 2: one parameterization of the modeling region (the faces touching the region of
//     influence) made before the first edit (region_param.h) and kept; remeshing is restricted to
//     the faces with every corner in the region (RegionGuard), one face inside the map's border. M
//     sits at the relaxation's equilibrium in that map, so it does not move until an edit changes
//     D's areas or stretches its edges.
#include <optional>
#include <string>
#include <vector>

#include "core/fairing.h"
#include "core/remesher.h"

namespace dynremesh {

enum class EditRemeshApproach { Approach1, Approach2 };

struct EditRemeshOptions {
  EditRemeshApproach approach = EditRemeshApproach::Approach1;
  double target_edge = 0;  // absolute L (the band 4/5 L .. 4/3 L); must be > 0
  int iterations = 5;      // steps after each edit
  std::string features = "auto";
  double feature_angle = 40;  // kDefaultFeatureAngle
  // Approach 1's tolerances when D moves (negative: off, every map over a moved face rebuilt and
  // every moved face focused): LocalParamOptions::keep_strain, RemeshParams::focus_strain (unset:
  // keep_strain, remesh_params.h). With a focus tolerance >= 0 the steps after the first also use
  // active-set iterations within the focus (ActiveSetParams::in_focus).
  double keep_strain = LocalParamOptions{}.keep_strain;
  std::optional<double> focus_strain;
  // Approach 1: build the local maps of the region's M vertices at set-up (Remesher::
  // prepare_maps), so the first update finds them cached like the later ones do.
  bool prepare_maps = true;
  // The steps' relaxation sweep in this many parts at once (RemeshParams::relax_parts; 0: in
  // vertex order) on `threads` threads (0: the machine's). The result depends on the parts, not
  // on the threads.
  int relax_parts = 2;
  int threads = 0;
};

// "none", "approach1", "approach2" (none: no remesher; returns false and leaves `out` alone);
// throws InputError naming the value otherwise.
bool parse_edit_remesh_approach(const std::string& text, EditRemeshApproach& out);

class EditRemesher {
 public:
  // `original` is D before any edit; `region` the edit's region of influence and handle (D vertex
  // indices). Throws InputError for bad options or (approach 2) a region whose faces are no disk.
  EditRemesher(const Mesh& original, const EditRegion& region, const EditRemeshOptions& options);

  struct Update {
    Remesher::DomainMoveReport move;
    std::vector<ChangeSet> steps;
  };
  // Applies an edit: `positions` holds every D vertex's new position (what MultiresEdit::edit or
  // FreeformEdit::deform return); only the region's vertices can change. Then runs `steps`
  // incremental steps (default: the options' iterations).
  Update update(const std::vector<Vec3>& positions, int steps = -1);

  Remesher& remesher() { return *remesher_; }
  const Remesher& remesher() const { return *remesher_; }
  // D faces with a corner in the region of influence (approach 2's map spans them).
  const std::vector<int>& region_faces() const { return region_faces_; }
  // Local maps built at set-up (EditRemeshOptions::prepare_maps).
  std::size_t prepared_maps() const { return prepared_maps_; }

 private:
  EditRemeshOptions options_;
  std::vector<int> roi_;
  std::vector<int> region_faces_;  // D faces with a corner in the region of influence
  std::unique_ptr<Remesher> remesher_;
  std::size_t prepared_maps_ = 0;
  bool remeshed_ = false;  // an update moved D, so the region was put in focus
};

}  // namespace dynremesh
