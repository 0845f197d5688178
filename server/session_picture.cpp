#include "server/session_picture.h"

namespace dynremesh::service {

std::shared_ptr<const MeshState> SessionPicture::take(const Mesh& mesh,
                                                      const wire::Quantization& quant,
                                                      const Skeleton& skeleton,
                                                      const ChangeSet* step) {
  if (step && last_) {
    auto next = std::make_shared<MeshState>(*last_);
    update_capture(*next, mesh, quant, *step, &skeleton);
    last_ = std::move(next);
  } else {
    last_ = std::make_shared<MeshState>(capture(mesh, quant, &skeleton));
  }
  return last_;
}

}  // namespace dynremesh::service
