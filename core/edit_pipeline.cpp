#include "core/edit_pipeline.h"

#include <future>

namespace dynremesh {

void run_edit_pipeline(std::span<const Eigen::Matrix4d> transforms, const EditPositions& edit,
                       EditRemesher& remesher, int steps, const EditUpdated& on_update) {
  if (transforms.empty()) return;
  auto modeling = [&](std::size_t k) {
    return std::async(std::launch::async, [&edit, &transforms, k] { return edit(transforms[k]); });
  };
  std::future<std::vector<Vec3>> next = modeling(0);
  for (std::size_t k = 0; k < transforms.size(); ++k) {
    const std::vector<Vec3> positions = next.get();
    if (k + 1 < transforms.size()) next = modeling(k + 1);
    // If the update throws, `next`'s destructor waits for the edit under way (std::async), so
    // no modeling thread outlives the call.
    const EditRemesher::Update u = remesher.update(positions, steps);
    if (on_update) on_update(k, u);
  }
}

}  // namespace dynremesh
