#pragma once
// The picture (MeshState) a session publishes after each step, kept between frames: a step's
// picture is the previous one brought up to date from the step's ChangeSet (update_capture),
// a copy of the arrays plus the change instead of a walk over every vertex and face by id
// (10-20 ms per frame at 110k faces). Published pictures are shared with subscribers and never
// change, so each new one starts as a copy.
#include <memory>

#include "core/change_set.h"
#include "core/mesh.h"
#include "core/skeleton.h"
#include "server/delta.h"

namespace dynremesh::service {

class SessionPicture {
 public:
  // M changed outside a step (an edit, snapping, a failed step): the next take() captures M
  // whole.
  void invalidate() { last_.reset(); }
  // The picture of `mesh` (with its skeleton). `step`: what the one step since the last take()
  // changed; null (or after invalidate()): a full capture.
  std::shared_ptr<const MeshState> take(const Mesh& mesh, const wire::Quantization& quant,
                                        const Skeleton& skeleton, const ChangeSet* step);

 private:
  std::shared_ptr<const MeshState> last_;
};

}  // namespace dynremesh::service
