#include "codec/codec.h"

#include <draco/attributes/geometry_attribute.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <draco/point_cloud/point_cloud.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace dynremesh::wire {

QPos Quantization::quantize(double x, double y, double z) const {
  const double max_q = static_cast<double>((1u << bits) - 1u);
  const double inv = max_q / static_cast<double>(range);
  const double v[3] = {x, y, z};
  QPos out;
  for (int i = 0; i < 3; ++i) {
    double t = std::floor((v[i] - origin[i]) * inv + 0.5);
    if (!(t >= 0)) t = 0;  // also NaN
    if (t > max_q) t = max_q;
    out[i] = static_cast<std::uint16_t>(t);
  }
  return out;
}

Float3 Quantization::dequantize(const QPos& q) const {
  // Draco's Dequantizer: delta = range / max_quantized_value; value = q * delta + origin.
  const float delta = step();
  return {static_cast<float>(q[0]) * delta + origin[0],
          static_cast<float>(q[1]) * delta + origin[1],
          static_cast<float>(q[2]) * delta + origin[2]};
}

Quantization Quantization::for_box(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                                   double grow, int bits) {
  double extent = 0;
  for (int i = 0; i < 3; ++i) extent = std::max(extent, hi[i] - lo[i]);
  if (!(extent > 0)) extent = 1;
  const double margin = grow * extent;
  Quantization q;
  q.bits = bits;
  for (int i = 0; i < 3; ++i) q.origin[i] = static_cast<float>(lo[i] - margin);
  q.range = static_cast<float>(extent + 2 * margin);
  return q;
}

Tri canonical(const Tri& t) {
  if (t[1] < t[0] && t[1] < t[2]) return {t[1], t[2], t[0]};
  if (t[2] < t[0] && t[2] < t[1]) return {t[2], t[0], t[1]};
  return t;
}

namespace {

void fill_attributes(draco::PointCloud& pc, const Geometry& g) {
  const auto n = static_cast<draco::PointIndex::ValueType>(g.positions.size());
  pc.set_num_points(n);
  draco::GeometryAttribute pos;
  pos.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
           sizeof(float) * 3, 0);
  const int pos_id = pc.AddAttribute(pos, true, n);
  for (draco::PointIndex::ValueType i = 0; i < n; ++i)
    pc.attribute(pos_id)->SetAttributeValue(draco::AttributeValueIndex(i), g.positions[i].data());
  if (!g.ids.empty()) {
    if (g.ids.size() != g.positions.size()) throw CodecError("encode: one id per point needed");
    draco::GeometryAttribute ids;
    ids.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false,
             sizeof(std::uint32_t), 0);
    const int id_att = pc.AddAttribute(ids, true, n);
    for (draco::PointIndex::ValueType i = 0; i < n; ++i)
      pc.attribute(id_att)->SetAttributeValue(draco::AttributeValueIndex(i), &g.ids[i]);
  }
}

}  // namespace

std::string encode(const Geometry& g, const Quantization& q) {
  if (g.positions.empty()) throw CodecError("encode: no points");
  draco::Encoder encoder;
  encoder.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, q.bits, 3,
                                           q.origin.data(), q.range);
  encoder.SetSpeedOptions(5, 5);
  draco::EncoderBuffer buffer;
  draco::Status status;
  if (g.faces.empty()) {
    draco::PointCloud pc;
    fill_attributes(pc, g);
    status = encoder.EncodePointCloudToBuffer(pc, &buffer);
  } else {
    draco::Mesh mesh;
    fill_attributes(mesh, g);
    mesh.SetNumFaces(g.faces.size());
    for (std::size_t f = 0; f < g.faces.size(); ++f) {
      draco::Mesh::Face face;
      for (int k = 0; k < 3; ++k) {
        if (g.faces[f][k] >= g.positions.size()) throw CodecError("encode: corner out of range");
        face[k] = draco::PointIndex(g.faces[f][k]);
      }
      mesh.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)), face);
    }
    status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  }
  if (!status.ok()) throw CodecError("Draco encoder: " + status.error_msg_string());
  return std::string(buffer.data(), buffer.size());
}

std::string encode_displacements(const std::vector<std::uint32_t>& ids,
                                 const std::vector<Displacement>& d) {
  if (ids.empty() || ids.size() != d.size()) throw CodecError("encode: bad displacement list");
  const auto n = static_cast<draco::PointIndex::ValueType>(ids.size());
  draco::PointCloud pc;
  pc.set_num_points(n);
  draco::GeometryAttribute disp;
  disp.Init(draco::GeometryAttribute::GENERIC, nullptr, 3, draco::DT_INT32, false,
            sizeof(std::int32_t) * 3, 0);
  const int disp_id = pc.AddAttribute(disp, true, n);
  draco::GeometryAttribute id;
  id.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false,
          sizeof(std::uint32_t), 0);
  const int id_id = pc.AddAttribute(id, true, n);
  for (draco::PointIndex::ValueType i = 0; i < n; ++i) {
    pc.attribute(disp_id)->SetAttributeValue(draco::AttributeValueIndex(i), d[i].data());
    pc.attribute(id_id)->SetAttributeValue(draco::AttributeValueIndex(i), &ids[i]);
  }
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  encoder.SetSpeedOptions(5, 5);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodePointCloudToBuffer(pc, &buffer);
  if (!status.ok()) throw CodecError("Draco encoder: " + status.error_msg_string());
  return std::string(buffer.data(), buffer.size());
}

void decode_displacements(std::string_view bytes, std::vector<std::uint32_t>* ids,
                          std::vector<Displacement>* d) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  draco::Decoder decoder;
  auto r = decoder.DecodePointCloudFromBuffer(&buffer);
  if (!r.ok()) throw CodecError("Draco decoder: " + r.status().error_msg_string());
  std::unique_ptr<draco::PointCloud> pc = std::move(r).value();
  const draco::PointAttribute *disp = nullptr, *id = nullptr;
  for (int i = 0; i < pc->num_attributes(); ++i) {
    const draco::PointAttribute* a = pc->attribute(i);
    if (a->attribute_type() != draco::GeometryAttribute::GENERIC) continue;
    if (a->num_components() == 3 && a->data_type() == draco::DT_INT32) disp = a;
    if (a->num_components() == 1 && a->data_type() == draco::DT_UINT32) id = a;
  }
  if (!disp || !id) throw CodecError("Draco displacement payload lacks its attributes");
  const std::uint32_t n = pc->num_points();
  ids->resize(n);
  d->resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const draco::PointIndex p(i);
    id->GetMappedValue(p, &(*ids)[i]);
    disp->GetMappedValue(p, (*d)[i].data());
  }
}

Geometry decode(std::string_view bytes, bool require_ids) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) throw CodecError("not a Draco file: " + type.status().error_msg_string());
  draco::Decoder decoder;
  std::unique_ptr<draco::PointCloud> pc;
  const draco::Mesh* mesh = nullptr;
  if (type.value() == draco::TRIANGULAR_MESH) {
    auto r = decoder.DecodeMeshFromBuffer(&buffer);
    if (!r.ok()) throw CodecError("Draco decoder: " + r.status().error_msg_string());
    std::unique_ptr<draco::Mesh> m = std::move(r).value();
    mesh = m.get();
    pc = std::move(m);
  } else if (type.value() == draco::POINT_CLOUD) {
    auto r = decoder.DecodePointCloudFromBuffer(&buffer);
    if (!r.ok()) throw CodecError("Draco decoder: " + r.status().error_msg_string());
    pc = std::move(r).value();
  } else {
    throw CodecError("Draco: unsupported geometry type");
  }
  if (!pc) throw CodecError("Draco decoder returned nothing");
  const draco::PointAttribute* pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!pos || pos->num_components() < 3) throw CodecError("Draco: no 3D positions");
  const draco::PointAttribute* ids = nullptr;
  for (int i = 0; i < pc->num_attributes(); ++i) {
    const draco::PointAttribute* a = pc->attribute(i);
    if (a->attribute_type() == draco::GeometryAttribute::GENERIC && a->num_components() == 1 &&
        a->data_type() == draco::DT_UINT32) {
      ids = a;
      break;
    }
  }
  if (require_ids && !ids) throw CodecError("Draco payload has no id attribute");
  Geometry g;
  const std::uint32_t n = pc->num_points();
  g.positions.resize(n);
  if (ids) g.ids.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const draco::PointIndex p(i);
    if (!pos->ConvertValue<float, 3>(pos->mapped_index(p), g.positions[i].data()))
      throw CodecError("Draco: unreadable position");
    if (ids) ids->GetMappedValue(p, &g.ids[i]);
  }
  if (mesh) {
    g.faces.resize(mesh->num_faces());
    for (std::uint32_t f = 0; f < mesh->num_faces(); ++f) {
      const auto& face = mesh->face(draco::FaceIndex(f));
      for (int k = 0; k < 3; ++k) {
        if (face[k].value() >= n) throw CodecError("Draco: corner out of range");
        g.faces[f][k] = face[k].value();
      }
    }
  }
  return g;
}

}  // namespace dynremesh::wire
