#pragma once
// The geometry wire codec of dynremesh.v1 (see remesh.proto): the session's fixed quantization,
// the canonical face order, and Draco encoding/decoding of id-carrying meshes and point clouds.
// Shared by the server (dynremesh_service) and the client (dynremesh_client) so that both sides
// agree by construction.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dynremesh::wire {

// A Draco payload that does not decode, or decodes to something the protocol does not allow.
class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using QPos = std::array<std::uint16_t, 3>;
using Float3 = std::array<float, 3>;
using Tri = std::array<std::uint32_t, 3>;

// Fixed quantization in a cube: value = origin + q * step, q in [0, 2^bits - 1]; the same
// arithmetic as Draco's explicit quantization, so that a dequantized position survives a Draco
// round trip unchanged.
struct Quantization {
  Float3 origin{0, 0, 0};
  float range = 1;
  int bits = 16;

  float step() const { return range / static_cast<float>((1u << bits) - 1u); }
  QPos quantize(double x, double y, double z) const;  // clamped to the box
  Float3 dequantize(const QPos& q) const;
  // The box of [lo, hi] grown by `grow` (a fraction of the largest extent) on every side.
  static Quantization for_box(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                              double grow = 0.05, int bits = 16);
};

// Rotates a face's corner ids (keeping orientation) so that the smallest comes first.
Tri canonical(const Tri& t);

// A decoded (or to-be-encoded) geometry: points with positions and optional ids, and triangles
// as indices into the points (empty for a point cloud).
struct Geometry {
  std::vector<Float3> positions;
  std::vector<std::uint32_t> ids;  // one per point, or empty
  std::vector<Tri> faces;
};

// Encodes `g` with Draco; positions are quantized with `q` (explicitly, so every payload of a
// session uses the same grid). A geometry without faces is encoded as a point cloud.
// Throws CodecError if Draco refuses.
std::string encode(const Geometry& g, const Quantization& q);

// Moved vertices as displacements on the quantization grid: a Draco point cloud, sequentially
// encoded (point order kept), with a GENERIC INT32x3 attribute (the displacement in steps) and the
// GENERIC UINT32 id attribute; ids ascending. Throws CodecError.
using Displacement = std::array<std::int32_t, 3>;
std::string encode_displacements(const std::vector<std::uint32_t>& ids,
                                 const std::vector<Displacement>& d);
void decode_displacements(std::string_view bytes, std::vector<std::uint32_t>* ids,
                          std::vector<Displacement>* d);

// Decodes a Draco mesh or point cloud. With `require_ids`, a UINT32 generic attribute with one
// component per point must be present. Throws CodecError.
Geometry decode(std::string_view bytes, bool require_ids);

}  // namespace dynremesh::wire
