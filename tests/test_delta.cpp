// Delta encoding without gRPC: the Draco codec keeps ids and orientation, and a replica fed
// make_patch() frames follows the remesher exactly (connectivity) and within half a quantization
// step (positions), whether it takes every step or only some.
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "client/replica.h"
#include "codec/codec.h"
#include "core/domain.h"
#include "core/feature_detection.h"
#include "core/remesher.h"
#include "core/sample_part.h"
#include "server/delta.h"
#include "tests/replica_check.h"

namespace dynremesh {
namespace {

// A (nx x ny) grid on a gently curved sheet, triangulated.
Mesh sheet(int nx, int ny) {
  Mesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = i / double(nx), y = j / double(ny);
      v.push_back(m.add_vertex(Vec3(x, y, 0.2 * std::sin(3 * x) * std::cos(2 * y))));
    }
  auto at = [&](int i, int j) { return v[j * (nx + 1) + i]; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

v1::Frame frame_for(const service::MeshState& s, service::SubscriberView& view,
                    const wire::Quantization& q, bool keyframe) {
  v1::Frame f;
  f.set_kind(keyframe ? v1::Frame::KIND_KEYFRAME : v1::Frame::KIND_DELTA);
  if (keyframe) {
    auto* qz = f.mutable_quantization();
    qz->set_origin_x(q.origin[0]);
    qz->set_origin_y(q.origin[1]);
    qz->set_origin_z(q.origin[2]);
    qz->set_range(q.range);
    qz->set_bits(q.bits);
  }
  service::make_patch(s, view, q, f.mutable_patch());
  f.set_num_vertices(static_cast<std::uint32_t>(s.num_vertices));
  f.set_num_faces(static_cast<std::uint32_t>(s.num_faces));
  return f;
}

void expect_same(const client::Replica& r, const Mesh& m, const wire::Quantization& q) {
  test::expect_replica_equals(r, m, q);
}

TEST(DeltaCodec, KeepsIdsAndOrientation) {
  const Mesh m = sheet(6, 5);
  const auto q = service::quantization_for(m);
  wire::Geometry g;
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    g.positions.push_back(q.dequantize(q.quantize(p[0], p[1], p[2])));
    g.ids.push_back(1000 + 7 * v.idx());  // ids unrelated to the point order
  }
  std::set<wire::Tri> expected;
  for (auto f : m.faces()) {
    wire::Tri t{};
    int k = 0;
    for (auto v : m.fv_range(f)) t[k++] = v.idx();
    g.faces.push_back(t);
    expected.insert(wire::canonical({g.ids[t[0]], g.ids[t[1]], g.ids[t[2]]}));
  }
  const std::string bytes = wire::encode(g, q);
  const wire::Geometry d = wire::decode(bytes, true);
  ASSERT_EQ(d.faces.size(), g.faces.size());
  std::set<wire::Tri> got;
  for (const auto& t : d.faces)
    got.insert(wire::canonical({d.ids[t[0]], d.ids[t[1]], d.ids[t[2]]}));
  EXPECT_EQ(got, expected);  // same oriented faces by id
  for (std::size_t i = 0; i < d.positions.size(); ++i) {
    const std::uint32_t v = (d.ids[i] - 1000) / 7;
    // Draco's own dequantization may differ from ours in the last float bits.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.positions[i][k], g.positions[v][k], 0.01f * q.step());
  }
}

TEST(DeltaCodec, PointCloudWithIds) {
  wire::Quantization q = wire::Quantization::for_box({0, 0, 0}, {1, 2, 3});
  wire::Geometry g;
  for (std::uint32_t i = 0; i < 50; ++i) {
    g.positions.push_back(q.dequantize(q.quantize(i / 50.0, (i % 7) / 3.5, (i % 5) * 0.6)));
    g.ids.push_back(i * i);
  }
  const wire::Geometry d = wire::decode(wire::encode(g, q), true);
  ASSERT_EQ(d.positions.size(), g.positions.size());
  EXPECT_TRUE(d.faces.empty());
  std::map<std::uint32_t, wire::Float3> by_id;
  for (std::size_t i = 0; i < d.ids.size(); ++i) by_id[d.ids[i]] = d.positions[i];
  for (std::size_t i = 0; i < g.ids.size(); ++i) {
    ASSERT_TRUE(by_id.count(g.ids[i]));
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(by_id[g.ids[i]][k], g.positions[i][k], 0.01f * q.step());
  }
}

TEST(DeltaCodec, DisplacementsKeepOrderAndValues) {
  std::vector<std::uint32_t> ids;
  std::vector<wire::Displacement> d;
  for (std::int32_t i = 0; i < 300; ++i) {
    ids.push_back(static_cast<std::uint32_t>(3 * i + (i % 2)));
    d.push_back({i % 17 - 8, -(i % 5), 65535 * (i == 7) - 65535 * (i == 9)});
  }
  std::vector<std::uint32_t> ids2;
  std::vector<wire::Displacement> d2;
  wire::decode_displacements(wire::encode_displacements(ids, d), &ids2, &d2);
  EXPECT_EQ(ids2, ids);
  EXPECT_EQ(d2, d);
}

TEST(DeltaCodec, GarbageIsACodecError) {
  EXPECT_THROW(wire::decode("not draco at all", true), wire::CodecError);
}

// A remesher on a 12 x 10 sheet at edge length 0.06 (splits and collapses every step).
Remesher sheet_remesher() {
  RemeshParams params;
  params.targets = EdgeTargets::from_length(0.06);
  return Remesher(sheet(12, 10), params);
}

TEST(Delta, ReplicaFollowsEveryStepAndSkippedSteps) {
  Remesher remesher = sheet_remesher();
  const auto q = service::quantization_for(remesher.domain().mesh());
  service::SubscriberView fast_view, slow_view;
  client::Replica fast, slow;
  auto s0 = service::capture(remesher.mesh(), q);
  fast.apply(frame_for(s0, fast_view, q, true));
  slow.apply(frame_for(s0, slow_view, q, true));
  expect_same(fast, remesher.mesh(), q);
  for (int it = 1; it <= 8; ++it) {
    remesher.step();
    const auto s = service::capture(remesher.mesh(), q);
    v1::Frame f = frame_for(s, fast_view, q, false);
    fast.apply(f);
    expect_same(fast, remesher.mesh(), q);
    if (it % 3 == 0 || it == 8) {  // the slow one sees only some states
      slow.apply(frame_for(s, slow_view, q, false));
      expect_same(slow, remesher.mesh(), q);
    }
  }
  // Nothing changed: the patch is empty.
  v1::Frame again = frame_for(service::capture(remesher.mesh(), q), fast_view, q, false);
  EXPECT_TRUE(again.patch().faces_draco().empty());
  EXPECT_TRUE(again.patch().moved_draco().empty());
  EXPECT_EQ(again.patch().removed_face_ids_size(), 0);
}

// M's skeleton (here the sheet's boundary: bones and its four corners) goes whole in the
// keyframe and again only when it changed; the replica holds what the server holds.
TEST(Delta, SkeletonGoesWholeWhenItChanges) {
  Remesher remesher = sheet_remesher();
  const auto q = service::quantization_for(remesher.domain().mesh());
  service::SubscriberView view;
  client::Replica r;
  auto capture = [&] { return service::capture(remesher.mesh(), q, &remesher.skeleton()); };
  auto expect_skeleton = [&](const service::MeshState& s) {
    std::vector<std::uint32_t> flat;
    for (const auto& [a, b] : r.bone_edges()) flat.insert(flat.end(), {a, b});
    EXPECT_EQ(flat, s.bones);
    EXPECT_EQ(r.corners(), s.corners);
  };
  const auto s0 = capture();
  const v1::Frame key = frame_for(s0, view, q, true);
  ASSERT_TRUE(key.patch().has_skeleton());
  r.apply(key);
  EXPECT_EQ(r.bone_edges().size(), remesher.skeleton().num_bone_edges());
  EXPECT_EQ(r.corners().size(), 4u);
  expect_skeleton(s0);
  std::size_t sent = 0;
  for (int it = 0; it < 4; ++it) {
    remesher.step();  // splits and collapses along the boundary change its bone edges
    const auto s = capture();
    const v1::Frame f = frame_for(s, view, q, false);
    sent += f.patch().has_skeleton();
    r.apply(f);
    expect_skeleton(s);
  }
  EXPECT_GT(sent, 0u);
  EXPECT_FALSE(frame_for(capture(), view, q, false).patch().has_skeleton());  // unchanged

  // A skeleton naming a vertex the replica does not have is refused, naming the entry.
  v1::Frame bad = frame_for(capture(), view, q, false);
  bad.mutable_patch()->mutable_skeleton()->add_bone_edges(0);
  bad.mutable_patch()->mutable_skeleton()->add_bone_edges(999999);
  try {
    r.apply(bad);
    ADD_FAILURE() << "an unknown bone vertex was accepted";
  } catch (const client::ReplicaError& e) {
    EXPECT_NE(std::string(e.what()).find("bone edge 0 (0, 999999)"), std::string::npos) << e.what();
  }
}

// Two pictures of the same M: equal wherever make_patch reads them (positions of live vertices).
void expect_same_picture(const service::MeshState& a, const service::MeshState& b, int it) {
  ASSERT_EQ(a.alive, b.alive) << "iteration " << it;
  for (std::size_t v = 0; v < a.alive.size(); ++v)
    if (a.alive[v]) {
      ASSERT_EQ(a.q[v], b.q[v]) << "vertex " << v << ", iteration " << it;
    }
  EXPECT_EQ(a.faces, b.faces) << "iteration " << it;
  EXPECT_EQ(a.num_vertices, b.num_vertices) << "iteration " << it;
  EXPECT_EQ(a.num_faces, b.num_faces) << "iteration " << it;
  EXPECT_EQ(a.bones, b.bones) << "iteration " << it;
  EXPECT_EQ(a.corners, b.corners) << "iteration " << it;
}

// A picture kept from the steps' ChangeSets (update_capture, as sessions keep theirs) equals a
// full capture after every step: full and active-set steps, a region edit halfway, a skeleton
// with bones and corners that splits and collapses change.
void follow_with_update_capture(Remesher& remesher, int steps) {
  const auto q = service::quantization_for(remesher.domain().mesh());
  service::MeshState kept = service::capture(remesher.mesh(), q, &remesher.skeleton());
  std::size_t bone_changes = 0;
  for (int it = 1; it <= steps; ++it) {
    if (it == steps / 2) {
      RegionSpec ball;
      ball.center = remesher.mesh().point(VertexHandle(0));
      ball.radius = 3 * remesher.params().targets.target();
      remesher.set_region(ball);  // moves nothing by itself: the kept picture stays valid
    }
    const ChangeSet cs = remesher.step();
    const std::vector<std::uint32_t> bones_before = kept.bones;
    service::update_capture(kept, remesher.mesh(), q, cs, &remesher.skeleton());
    bone_changes += kept.bones != bones_before;
    expect_same_picture(kept, service::capture(remesher.mesh(), q, &remesher.skeleton()), it);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(bone_changes, 0u);  // the skeleton's part was exercised
}

TEST(Delta, IncrementalCaptureEqualsAFullCaptureOnTheSheet) {
  RemeshParams params;
  params.targets = EdgeTargets::from_length(0.05);
  params.active_set.enabled = true;
  params.active_set.tau = 0.1;
  params.active_set.check_slices = 3;
  Remesher remesher(sheet(12, 10), params);
  follow_with_update_capture(remesher, 24);
}

TEST(Delta, IncrementalCaptureEqualsAFullCaptureOnTheBracket) {
  const Mesh d = make_bracket(8);
  RemeshParams params;
  params.targets = EdgeTargets::from_length(0.5 * Domain(d).mean_edge_length());
  params.skeleton = detect_features(d, 40);
  Remesher remesher(d, params);
  ASSERT_GT(remesher.skeleton().num_corners(), 0u);
  follow_with_update_capture(remesher, 12);
}

TEST(Delta, ReplicaRefusesAFrameThatDoesNotFit) {
  client::Replica r;
  v1::Frame f;
  f.set_kind(v1::Frame::KIND_DELTA);
  EXPECT_THROW(r.apply(f), client::ReplicaError);  // no keyframe first
  f.set_kind(v1::Frame::KIND_KEYFRAME);
  f.mutable_patch()->add_removed_face_ids(3);
  EXPECT_THROW(r.apply(f), client::ReplicaError);  // unknown id
}

}  // namespace
}  // namespace dynremesh
#endif
