#pragma once
// The structural edits of `dynremesh-client edit`: skeleton (--add-bone A,B, --remove-bone A,B,
// --add-corner V, --remove-corner V), region (--region-ball X,Y,Z,R, --region-faces FILE,
// --clear-region) and handle (--roi FILE --handle FILE --transform m00,...,m33 [--energy]).
// Indices are D vertex (or face) indices in the uploaded file's order; the server checks them
// against D and names the offending entry.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "client/client.h"

namespace dynremesh::client {

struct StructuralEditFlags {
  std::vector<std::string> add_bones, remove_bones;
  std::vector<std::uint32_t> add_corners, remove_corners;
  std::string region_ball, region_faces;
  bool clear_region = false;
  std::string roi, handle, transform, energy = "thin-plate";

  bool skeleton() const {
    return !add_bones.empty() || !remove_bones.empty() || !add_corners.empty() ||
           !remove_corners.empty();
  }
  bool region() const { return !region_ball.empty() || !region_faces.empty() || clear_region; }
  bool handle_edit() const { return !roi.empty() || !handle.empty() || !transform.empty(); }
};

void add_structural_edit_flags(CLI::App* edit, StructuralEditFlags& f);

// Sends the one structural edit the flags describe (the caller checked that exactly one group is
// given). Throws InputError for malformed flags or files, RpcError when refused.
v1::EditResponse send_structural_edit(RemeshClient& client, const StructuralEditFlags& f);

}  // namespace dynremesh::client
