#include "core/focus_members.h"

#include <algorithm>

namespace dynremesh {

bool FocusMembers::over_focus(VertexHandle v) const {
  return faces_ && !mesh_.status(v).deleted() && (*faces_)[mesh_.property(link_, v).face];
}

void FocusMembers::update(VertexHandle v) {
  if (stale_) return;  // members() walks M anyway
  if (member_.size() < mesh_.n_vertices()) member_.resize(mesh_.n_vertices(), 0);
  const bool now = over_focus(v);
  if (now && !member_[v.idx()]) listed_.push_back(v.idx());
  member_[v.idx()] = now;
}

std::vector<VertexHandle> FocusMembers::members() const {
  if (stale_) {
    member_.assign(mesh_.n_vertices(), 0);
    listed_.clear();
    for (auto v : mesh_.vertices())
      if (over_focus(v)) {
        member_[v.idx()] = 1;
        listed_.push_back(v.idx());
      }
    stale_ = false;
  }
  // Keep the list short: drop those that left and the repeats of those that left and came back.
  std::sort(listed_.begin(), listed_.end());
  listed_.erase(std::unique(listed_.begin(), listed_.end()), listed_.end());
  std::erase_if(listed_, [&](int v) { return !member_[v]; });
  std::vector<VertexHandle> out;
  out.reserve(listed_.size());
  for (int v : listed_) out.emplace_back(v);
  return out;
}

}  // namespace dynremesh
