// The service's engine parameters (features, sizing, region) and structural edits
// (EditSkeleton, SetRegion, TransformHandle) end to end on loopback: each edit is reflected in
// the frames with its seq, the replica equals the server's mesh after edits, bad input is refused
// with INVALID_ARGUMENT naming the entry while the session keeps serving, the edits change the
// remesh, and a restart restores the edited session. Behaviour only, never timing.
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "core/fairing.h"
#include "core/io.h"
#include "core/sample_part.h"
#include "core/sizing_field.h"
#include "server/checkpoint.h"
#include "tests/service_fixture.h"

namespace dynremesh {
namespace {

namespace fs = std::filesystem;
using client::RemeshClient;
using client::Replica;
using client::RpcError;
using test::kStreamDeadline;
using test::params_rel;
using test::ServerFixture;

constexpr int kSeed = 1200;  // a kitten vertex away from the bounding box's sides

// D vertices within `rings` rings of `seed`, nearest rings first.
std::vector<std::uint32_t> rings_around(const Mesh& d, int seed, int rings) {
  std::vector<std::uint32_t> out{static_cast<std::uint32_t>(seed)};
  std::set<int> seen{seed};
  std::size_t begin = 0;
  for (int r = 0; r < rings; ++r) {
    const std::size_t end = out.size();
    for (std::size_t i = begin; i < end; ++i)
      for (auto n : d.vv_range(VertexHandle(static_cast<int>(out[i]))))
        if (seen.insert(n.idx()).second) out.push_back(static_cast<std::uint32_t>(n.idx()));
    begin = end;
  }
  return out;
}

// The area-weighted normal at D vertex v (the test meshes carry no normal properties).
Vec3 normal_at(const Mesh& d, int v) {
  Vec3 n(0, 0, 0);
  for (auto f : d.vf_range(VertexHandle(v))) {
    auto it = d.cfv_iter(f);
    const Vec3 a = d.point(*it++), b = d.point(*it++), c = d.point(*it);
    n += OpenMesh::cross(b - a, c - a);
  }
  return n.normalized();
}

std::vector<double> translation(double x, double y, double z) {
  return {1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1};
}

Eigen::Matrix4d matrix(const std::vector<double>& v) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[i];
  return m;
}

// Expects `call` to throw RpcError INVALID_ARGUMENT whose message contains `part`.
template <class F>
void expect_invalid(F&& call, const std::string& part) {
  try {
    call();
    ADD_FAILURE() << "accepted; expected INVALID_ARGUMENT with '" << part << "'";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

struct EditServer : ServerFixture {
  Mesh domain_of(const std::string& id) {
    Mesh d;
    server->service().inspect(id, [&](const Remesher& rm) { d = rm.domain().mesh(); });
    return d;
  }
  Mesh mesh_of(const std::string& id) {
    Mesh m;
    server->service().inspect(id, [&](const Remesher& rm) { m = rm.mesh(); });
    return m;
  }
  v1::Frame wait_seq(RemeshClient::Stream& s, Replica& r, std::uint64_t seq) {
    return read_until(s, r, [&](const v1::Frame& f) { return settled(f, seq); });
  }
};

TEST_F(EditServer, SessionParamsReachTheEngine) {
  const std::string bracket = write_mesh_to_memory(make_bracket(16), "off");
  auto bracket_params = [](v1::FeaturesMode mode) {
    v1::SessionParams p;
    p.set_format("off");
    p.set_iterations(3);
    p.mutable_targets()->set_target_edge_rel(1.0);
    p.mutable_features()->set_mode(mode);
    return p;
  };
  RemeshClient c = make_client();
  const auto with = c.create_session(bracket, bracket_params(v1::FEATURES_MODE_AUTO));
  const auto without = c.create_session(bracket, bracket_params(v1::FEATURES_MODE_NONE));
  std::size_t bones_auto = 0, bones_none = 1;
  server->service().inspect(with.session_id(), [&](const Remesher& rm) {
    bones_auto = rm.domain_skeleton().num_bone_edges();
  });
  server->service().inspect(without.session_id(), [&](const Remesher& rm) {
    bones_none = rm.domain_skeleton().num_bone_edges();
  });
  EXPECT_GT(bones_auto, 20u);  // the bracket's creases
  EXPECT_EQ(bones_none, 0u);   // closed: no boundary either
  // Active-set iterations: on by default for interactive sessions, off when asked.
  v1::SessionParams off = bracket_params(v1::FEATURES_MODE_NONE);
  off.set_active_set(v1::ACTIVE_SET_MODE_OFF);
  const auto full = c.create_session(bracket, off);
  bool active_default = false, active_off = true;
  server->service().inspect(with.session_id(), [&](const Remesher& rm) {
    active_default = rm.params().active_set.enabled && rm.active_set() != nullptr;
  });
  server->service().inspect(full.session_id(), [&](const Remesher& rm) {
    active_off = rm.params().active_set.enabled || rm.active_set() != nullptr;
  });
  EXPECT_TRUE(active_default);
  EXPECT_FALSE(active_off);

  // Sizing without targets: the field's median is the target; a region and a user corner.
  v1::SessionParams p = params_rel(1.0, 3);
  p.clear_targets();
  p.mutable_sizing()->set_mode(v1::SIZING_MODE_CURVATURE);
  p.mutable_sizing()->set_tolerance(0.05);
  p.mutable_region()->mutable_ball()->set_radius(1e9);
  p.mutable_features()->set_mode(v1::FEATURES_MODE_NONE);
  p.mutable_features()->mutable_user()->add_corners(kSeed);
  const auto sized = c.create_session(bytes, p);
  server->service().inspect(sized.session_id(), [&](const Remesher& rm) {
    ASSERT_TRUE(rm.params().sizing);
    EXPECT_FALSE(rm.params().sizing->is_uniform());
    EXPECT_DOUBLE_EQ(rm.params().targets.target(), rm.params().sizing->median());
    ASSERT_TRUE(rm.params().region.center.has_value());
    EXPECT_TRUE(rm.domain_skeleton().is_corner(kSeed));
  });

  // Bad parameters name the field; the server keeps serving.
  auto create_with = [&](auto&& change) {
    v1::SessionParams q = params_rel(1.0, 3);
    change(q);
    return [this, q] { make_client().create_session(bytes, q); };
  };
  expect_invalid(create_with([](auto& q) {
                   q.mutable_features()->set_mode(v1::FEATURES_MODE_AUTO);
                   q.mutable_features()->set_feature_angle(200);
                 }),
                 "feature_angle");
  expect_invalid(create_with([](auto& q) {
                   auto* e = q.mutable_features()->mutable_user()->add_bone_edges();
                   e->set_a(0);
                   e->set_b(2000);
                 }),
                 "features.user.bone_edges[0]: (0, 2000) is not an edge of D");
  expect_invalid(create_with([](auto& q) { q.mutable_features()->set_num_vertices(7); }),
                 "features.num_vertices");
  expect_invalid(create_with([](auto& q) {
                   q.mutable_sizing()->set_mode(v1::SIZING_MODE_VALUES);
                   q.mutable_sizing()->add_values(1.0);
                 }),
                 "sizing.values has 1 values");
  expect_invalid(create_with([](auto& q) { q.mutable_region()->mutable_faces()->add_faces(5000); }),
                 "region.faces[0]: face 5000 is out of range");
  expect_invalid(create_with([](auto& q) { q.mutable_region()->mutable_ball()->set_radius(-1); }),
                 "radius");
  expect_invalid(create_with([](auto& q) { q.set_active_set(static_cast<v1::ActiveSetMode>(7)); }),
                 "active_set: unknown value 7");
  EXPECT_EQ(server->service().num_sessions(), 4u);
}

TEST_F(EditServer, SnapSessionsSnapAfterTheirFeaturesOffIterations) {
  v1::SessionParams p;
  p.set_format("obj");
  p.set_iterations(5);
  p.mutable_targets()->set_target_edge_rel(1.5);
  p.mutable_features()->set_mode(v1::FEATURES_MODE_SNAP);
  RemeshClient c = make_client();
  std::ifstream in(DYNREMESH_MESH_DIR "/fandisk.obj", std::ios::binary);
  std::ostringstream fandisk;
  fandisk << in.rdbuf();
  const auto created = c.create_session(fandisk.str(), p);
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  auto bones = [&] {
    std::size_t n = 0;
    server->service().inspect(created.session_id(), [&](const Remesher& rm) {
      n = rm.domain_skeleton().num_bone_edges();
    });
    return n;
  };
  wait_seq(*stream, r, c.step(2).seq());
  EXPECT_EQ(bones(), 0u);  // features off so far (closed: no boundary)
  wait_seq(*stream, r, c.step(1).seq());
  EXPECT_GT(bones(), 50u);  // snapped after iteration 3: fandisk's ridges seed D's skeleton
  expect_matches_server(r, created.session_id());
  EXPECT_GT(r.bone_edges().size(), 50u);  // the frames carry M's new skeleton
  EXPECT_FALSE(r.corners().empty());
}

TEST_F(EditServer, EditsAreReflectedWithTheirSeqAndTheReplicaFollows) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 50));
  const std::string id = created.session_id();
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const Mesh d = domain_of(id);

  // TransformHandle at iteration 0 (M = D): the handle moves exactly as the transform says.
  const auto roi = rings_around(d, kSeed, 4);
  const std::vector<std::uint32_t> handle(roi.begin(),
                                          roi.begin() + 1 + d.valence(VertexHandle(kSeed)));
  const double lift = 2 * mean_edge_length(d);
  const Vec3 up = normal_at(d, kSeed);
  const auto t = translation(lift * up[0], lift * up[1], lift * up[2]);
  c.set_next_seq(10);
  const auto moved = c.transform_handle(roi, handle, t);
  EXPECT_EQ(moved.seq(), 10u);
  const v1::Frame f10 = wait_seq(*stream, r, 10);
  EXPECT_EQ(f10.last_applied_seq(), 10u);
  EXPECT_TRUE(f10.message().empty()) << f10.message();
  expect_matches_server(r, id);
  const Mesh m10 = mesh_of(id);
  for (auto h : handle) {
    const Vec3 want = transform_point(matrix(t), d.point(VertexHandle(h)));
    EXPECT_LT((m10.point(VertexHandle(h)) - want).norm(), 1e-9) << "handle vertex " << h;
  }
  // The free part of the region followed, smoothly: between not moving and the handle's lift.
  const auto free = roi[handle.size()];
  const double follow = (m10.point(VertexHandle(free)) - d.point(VertexHandle(free))).norm();
  EXPECT_GT(follow, 0.05 * lift);
  EXPECT_LT(follow, 1.0001 * lift);
  const auto outside = rings_around(d, kSeed, 6).back();
  EXPECT_EQ(m10.point(VertexHandle(outside)), d.point(VertexHandle(outside)));

  // The same roi + handle again: relative to the rest pose (a drag's total transform).
  const auto t2 = translation(-lift * up[0], -lift * up[1], -lift * up[2]);
  c.transform_handle(roi, handle, t2);
  wait_seq(*stream, r, 11);
  const Mesh m11 = mesh_of(id);
  for (auto h : handle) {
    const Vec3 want = transform_point(matrix(t2), d.point(VertexHandle(h)));
    EXPECT_LT((m11.point(VertexHandle(h)) - want).norm(), 1e-9) << "handle vertex " << h;
  }
  expect_matches_server(r, id);

  // Skeleton and region edits, then iterations: frames carry each seq, the replica follows.
  v1::SkeletonElements add, none;
  add.add_corners(kSeed);
  EXPECT_EQ(c.edit_skeleton(add, none).seq(), 12u);
  wait_seq(*stream, r, 12);
  expect_matches_server(r, id);  // the new corner reached the replica with the edit's frame
  EXPECT_TRUE(std::binary_search(r.corners().begin(), r.corners().end(),
                                 static_cast<std::uint32_t>(kSeed)));
  v1::Region ball;
  const Vec3 p = d.point(VertexHandle(kSeed));
  ball.mutable_ball()->set_x(p[0]);
  ball.mutable_ball()->set_y(p[1]);
  ball.mutable_ball()->set_z(p[2]);
  ball.mutable_ball()->set_radius(8 * mean_edge_length(d));
  EXPECT_EQ(c.set_region(ball).seq(), 13u);
  wait_seq(*stream, r, 13);
  // The steps follow the region: only its vertices and two rings around them are worked on.
  server->service().inspect(id, [&](const Remesher& rm) {
    EXPECT_TRUE(rm.focused());
    EXPECT_GT(rm.focus_vertices().size(), 0u);
    EXPECT_LT(rm.focus_vertices().size(), rm.num_vertices() / 2);
  });
  const auto st = c.step(3);
  const v1::Frame f14 = wait_seq(*stream, r, st.seq());
  EXPECT_EQ(f14.iteration(), 3u);
  expect_matches_server(r, id);
  c.set_region(v1::Region());  // lifted
  const auto st2 = c.step(2);
  server->service().inspect(id, [&](const Remesher& rm) { EXPECT_FALSE(rm.focused()); });
  EXPECT_EQ(wait_seq(*stream, r, st2.seq()).iteration(), 5u);
  expect_matches_server(r, id);
  c.close();
}

TEST_F(EditServer, BadEditsAreRefusedAndTheSessionKeepsServing) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 50));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const Mesh d = domain_of(created.session_id());
  const auto roi = rings_around(d, kSeed, 3);
  const std::vector<std::uint32_t> handle{static_cast<std::uint32_t>(kSeed)};
  const std::uint32_t far = rings_around(d, kSeed, 5).back();

  v1::SkeletonElements bad, none;
  bad.add_corners(99999);
  expect_invalid([&] { c.edit_skeleton(bad, none); },
                 "add.corners[0]: vertex 99999 is out of range (D has 2500 vertices)");
  bad.Clear();
  auto* e = bad.add_bone_edges();
  e->set_a(kSeed);
  e->set_b(far);
  expect_invalid([&] { c.edit_skeleton(none, bad); }, "remove.bone_edges[0]: (1200, ");
  expect_invalid([&] { c.edit_skeleton(none, bad); }, "is not an edge of D");
  v1::Region faces;
  faces.mutable_faces()->add_faces(3);
  faces.mutable_faces()->add_faces(123456);
  expect_invalid([&] { c.set_region(faces); }, "region.faces[1]: face 123456 is out of range");

  const auto id = translation(0, 0, 0);
  auto singular = id;
  singular[0] = 0;  // x collapses
  expect_invalid([&] { c.transform_handle(roi, handle, singular); }, "singular");
  auto nan = id;
  nan[3] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { c.transform_handle(roi, handle, nan); }, "transform[3] is not finite");
  auto projective = id;
  projective[12] = 0.5;
  expect_invalid([&] { c.transform_handle(roi, handle, projective); }, "last row");
  expect_invalid([&] { c.transform_handle(roi, {far}, id); },
                 "handle[0]: vertex " + std::to_string(far) + " is not inside the roi");
  expect_invalid([&] { c.transform_handle(roi, {100000}, id); }, "handle[0]: vertex 100000");
  expect_invalid([&] { c.transform_handle(roi, handle, {1, 2, 3}); }, "16 values");
  expect_invalid([&] { c.transform_handle(roi, roi, id); }, "no vertex is left to fair");

  // Accepted but impossible when applied (D would leave the quantization box): skipped with a
  // note in the frame, nothing moved.
  const auto away = c.transform_handle(roi, handle, translation(1e6, 0, 0));
  const v1::Frame f = wait_seq(*stream, r, away.seq());
  EXPECT_NE(f.message().find("edit " + std::to_string(away.seq()) + " not applied"),
            std::string::npos)
      << f.message();
  EXPECT_EQ(mesh_of(created.session_id()).point(VertexHandle(kSeed)), d.point(VertexHandle(kSeed)));

  // Still serving: steps run and the replica matches.
  const auto st = c.step(2);
  EXPECT_EQ(wait_seq(*stream, r, st.seq()).iteration(), 2u);
  expect_matches_server(r, created.session_id());
}

TEST_F(EditServer, ATaggedCornerStaysFixedAndARegionKeepsTheOutside) {
  RemeshClient c = make_client();
  // Control: the same session without the edit moves (or removes) the vertex.
  const auto control = c.create_session(bytes, params_rel(1.3, 50));
  auto cs = c.attach(kStreamDeadline);
  Replica cr;
  const Mesh d = domain_of(control.session_id());
  const Vec3 p = d.point(VertexHandle(kSeed));
  wait_seq(*cs, cr, c.step(3).seq());
  const Mesh cm = mesh_of(control.session_id());
  EXPECT_TRUE(cm.status(VertexHandle(kSeed)).deleted() || cm.point(VertexHandle(kSeed)) != p);

  RemeshClient e = make_client();
  const auto edited = e.create_session(bytes, params_rel(1.3, 50));
  auto es = e.attach(kStreamDeadline);
  Replica er;
  v1::SkeletonElements corner, none;
  corner.add_corners(kSeed);
  e.edit_skeleton(corner, none);
  wait_seq(*es, er, e.step(3).seq());
  const Mesh em = mesh_of(edited.session_id());
  ASSERT_FALSE(em.status(VertexHandle(kSeed)).deleted());
  EXPECT_EQ(em.point(VertexHandle(kSeed)), p);
  server->service().inspect(edited.session_id(), [](const Remesher& rm) {
    EXPECT_EQ(rm.skeleton().role(VertexHandle(kSeed)), SkeletonRole::Corner);
  });
  e.edit_skeleton(none, corner);  // removed again: the vertex is free
  wait_seq(*es, er, e.last_seq());
  server->service().inspect(edited.session_id(), [](const Remesher& rm) {
    EXPECT_EQ(rm.skeleton().role(VertexHandle(kSeed)), SkeletonRole::Free);
  });

  // A region: vertices outside the ball stay bit for bit; inside, the remesh goes on.
  v1::Region ball;
  const double radius = 6 * mean_edge_length(d);
  ball.mutable_ball()->set_x(p[0]);
  ball.mutable_ball()->set_y(p[1]);
  ball.mutable_ball()->set_z(p[2]);
  ball.mutable_ball()->set_radius(radius);
  e.set_region(ball);
  e.set_targets([] {
    v1::Targets t;
    t.set_target_edge_rel(0.7);  // refine: inside must change
    return t;
  }());
  const Mesh before = mesh_of(edited.session_id());
  wait_seq(*es, er, e.step(2).seq());
  const Mesh after = mesh_of(edited.session_id());
  std::size_t outside = 0;
  for (auto v : before.vertices()) {
    if ((before.point(v) - p).norm() <= radius) continue;
    ++outside;
    ASSERT_FALSE(after.status(v).deleted()) << v.idx();
    EXPECT_EQ(after.point(v), before.point(v)) << v.idx();
  }
  EXPECT_GT(outside, 1000u);
  EXPECT_GT(after.n_vertices(), before.n_vertices());  // refined inside
  expect_matches_server(er, edited.session_id());
}

// The dynremesh-client binary: remesh with the new flags, the edit flags, exit codes.
int run_client(const std::string& args) {
  const std::string cmd = std::string(DYNREMESH_CLIENT_CLI) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST_F(EditServer, ClientCommandTakesTheNewFlags) {
  const std::string dir = ::testing::TempDir() + "dynremesh_edits_" + std::to_string(::getpid());
  fs::create_directories(dir);
  const std::string srv = "--server " + server->address();
  const std::string kitten = DYNREMESH_MESH_DIR "/kitten.off";
  EXPECT_EQ(run_client("remesh " + srv + " " + kitten + " " + dir + "/a.obj --iterations 2" +
                       " --sizing curvature --tolerance 0.05 --features none"),
            0);
  EXPECT_EQ(run_client("remesh " + srv + " " + kitten + " " + dir +
                       "/b.obj --target-edge-rel 1.3 --iterations 2 --region-ball 0,0,0,5"),
            0);
  EXPECT_EQ(run_client("remesh " + srv + " " + kitten + " " + dir +
                       "/b2.obj --target-edge-rel 1.3 --iterations 4 --active-set off"),
            0);
  EXPECT_EQ(run_client("remesh " + srv + " " + kitten + " " + dir +
                       "/c.obj --target-edge-rel 1.3 --active-set sometimes"),
            2);
  EXPECT_EQ(run_client("remesh " + srv + " " + kitten + " " + dir +
                       "/c.obj --target-edge-rel 1.3 --region-ball 0,0,x,5"),
            2);
  EXPECT_EQ(run_client("remesh " + srv + " " + kitten + " " + dir +
                       "/c.obj --target-edge-rel 1.3 --features " + dir + "/missing.json"),
            2);
  EXPECT_EQ(server->service().num_sessions(), 0u);

  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 5));
  const Mesh d = domain_of(created.session_id());
  const auto roi = rings_around(d, kSeed, 3);
  {
    std::ofstream f(dir + "/roi.txt");
    for (auto v : roi) f << v << "\n";
    std::ofstream h(dir + "/handle.txt");
    h << kSeed << "\n";
  }
  const std::string edit =
      "edit " + srv + " --session " + created.session_id() + " --token " + created.token();
  EXPECT_EQ(run_client(edit + " --seq 1 --add-corner 7 --add-corner 8"), 0);
  EXPECT_EQ(run_client(edit + " --seq 2 --add-corner 99999"), 2);
  EXPECT_EQ(run_client(edit + " --seq 2 --remove-bone 1200,1"), 2);
  EXPECT_EQ(run_client(edit + " --seq 2 --region-ball 0,0,0,5"), 0);
  EXPECT_EQ(run_client(edit + " --seq 3 --clear-region"), 0);
  EXPECT_EQ(run_client(edit + " --seq 4 --roi " + dir + "/roi.txt --handle " + dir +
                       "/handle.txt --transform 1,0,0,0,0,1,0,0,0,0,1,0.01,0,0,0,1"),
            0);
  EXPECT_EQ(run_client(edit + " --seq 5 --roi " + dir + "/roi.txt --handle " + dir +
                       "/handle.txt --transform 0,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1"),
            2);
  EXPECT_EQ(run_client(edit + " --seq 5 --add-corner 9 --clear-region"), 2);  // two edits
  RemeshClient probe = make_client();
  probe.use(created.session_id(), created.token());
  probe.set_next_seq(4);
  EXPECT_EQ(probe.step(1).seq(), 4u);  // seq 4 was the last accepted one
  fs::remove_all(dir);
}

// The version 2-4 fields round-trip; a version 1 file (no such fields) still reads.
TEST(CheckpointFormatV2, RoundTripsTheEditStateAndReadsVersions1And2) {
  service::CheckpointData c;
  c.session_id = "00ff";
  c.token = "secret";
  c.state = 1;
  c.cap = 12;
  c.budget = 5;
  c.region_map = 2;
  c.targets = EdgeTargets::from_length(0.5);
  c.domain_points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  c.domain_faces = {{0, 1, 2}};
  c.faces = {{0, 1, 2}};
  c.link = {LinkPoint{0, Vec3(1, 0, 0)}, LinkPoint{0, Vec3(0, 1, 0)}, LinkPoint{0, Vec3(0, 0, 1)}};
  const std::string v1_like = service::encode_checkpoint(c);  // v4 with empty v2 and v3 fields
  c.skeleton.bone_edges = {{0, 1}};
  c.skeleton.corners = {2};
  c.sizing = {0.5, 0.6, 0.7};
  c.region.center = Vec3(0.1, 0.2, 0.3);
  c.region.radius = 2;
  c.snap_pending = true;
  c.pending_edits = {{7, 3, std::string("\x01\x02", 2)}};
  c.handle = service::CheckpointHandle{{0, 1}, {1}, 1, 0, {Vec3(0, 0, 0), Vec3(1, 0, 0)}};
  c.active_set = true;
  const service::CheckpointData d = service::decode_checkpoint(service::encode_checkpoint(c));
  EXPECT_TRUE(d.active_set);
  EXPECT_EQ(d.budget, 5u);
  EXPECT_EQ(d.region_map, 2);
  EXPECT_EQ(d.skeleton.bone_edges, c.skeleton.bone_edges);
  EXPECT_EQ(d.skeleton.corners, c.skeleton.corners);
  EXPECT_EQ(d.sizing, c.sizing);
  ASSERT_TRUE(d.region.center.has_value());
  EXPECT_EQ(*d.region.center, *c.region.center);
  EXPECT_TRUE(d.snap_pending);
  ASSERT_EQ(d.pending_edits.size(), 1u);
  EXPECT_EQ(d.pending_edits[0].request, c.pending_edits[0].request);
  ASSERT_TRUE(d.handle.has_value());
  EXPECT_EQ(d.handle->rest[1], Vec3(1, 0, 0));
  service::CheckpointData bad = c;
  bad.sizing.pop_back();
  EXPECT_THROW(service::decode_checkpoint(service::encode_checkpoint(bad)),
               service::CheckpointError);

  // Older versions: the same payload without the later trailers, with the header's version,
  // size and FNV-1a hash. Version 3 added one byte (active set) after the v2 fields, which take
  // 75 bytes when empty; version 4 five (the iteration budget, the region map mode).
  auto as_version = [&](std::uint32_t version, std::size_t trailer) {
    constexpr std::size_t kHeader = 28;
    const std::string body = v1_like.substr(kHeader, v1_like.size() - kHeader - trailer);
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : body) h = (h ^ ch) * 1099511628211ull;
    std::string out = v1_like.substr(0, 8);
    const std::uint64_t size = body.size();
    out.append(reinterpret_cast<const char*>(&version), 4);
    out.append(reinterpret_cast<const char*>(&size), 8);
    out.append(reinterpret_cast<const char*>(&h), 8);
    return out + body;
  };
  const std::string v1 = as_version(1, 75 + 1 + 5);
  const service::CheckpointData v3 = service::decode_checkpoint(as_version(3, 5));
  EXPECT_EQ(v3.budget, 12u);  // before version 4 the budget was the cap
  EXPECT_EQ(v3.region_map, 0) << "and regions relaxed in local maps";
  const service::CheckpointData v2 = service::decode_checkpoint(as_version(2, 1 + 5));
  EXPECT_EQ(v2.session_id, "00ff");
  EXPECT_FALSE(v2.active_set);  // version 2 sessions ran full iterations
  const service::CheckpointData old = service::decode_checkpoint(v1);
  EXPECT_EQ(old.session_id, "00ff");
  EXPECT_TRUE(old.skeleton.bone_edges.empty());
  EXPECT_TRUE(old.sizing.empty());
  EXPECT_TRUE(old.region.empty());
  EXPECT_FALSE(old.handle.has_value());
}

// Checkpoints keep the edited D, the skeleton, the sizing field, the region and the handle's
// rest pose.
struct EditCheckpointServer : EditServer {
  void configure(service::ServiceOptions& o) override {
    o.checkpoint_dir =
        (fs::path(::testing::TempDir()) / ("dynremesh_edit_ckpt_" + std::to_string(::getpid())))
            .string();
    fs::remove_all(o.checkpoint_dir);
  }
  void TearDown() override {
    EditServer::TearDown();
    fs::remove_all(options.checkpoint_dir);
  }
};

TEST_F(EditCheckpointServer, RestartRestoresTheEditedSession) {
  RemeshClient c = make_client();
  v1::SessionParams p = params_rel(1.3, 50);
  p.mutable_features()->set_mode(v1::FEATURES_MODE_NONE);
  p.mutable_features()->mutable_user()->add_corners(5);
  const Mesh input = load_mesh_from_memory(bytes, "off", "kitten.off").mesh;
  for (std::size_t v = 0; v < input.n_vertices(); ++v)
    p.mutable_sizing()->add_values(mean_edge_length(input) * (1.0 + (v % 3) * 0.25));
  p.mutable_sizing()->set_mode(v1::SIZING_MODE_VALUES);
  const auto created = c.create_session(bytes, p);
  const std::string id = created.session_id();
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const auto roi = rings_around(input, kSeed, 4);
  const std::vector<std::uint32_t> handle{static_cast<std::uint32_t>(kSeed)};
  v1::SkeletonElements add, none;
  add.add_corners(7);
  c.edit_skeleton(add, none);
  v1::Region ball;
  ball.mutable_ball()->set_radius(1e6);
  c.set_region(ball);
  c.transform_handle(roi, handle, translation(0, 0, 0.5 * mean_edge_length(input)));
  wait_seq(*stream, r, c.step(2).seq());
  Mesh d_before;
  SkeletonSpec skel_before;
  std::vector<double> sizing_before;
  server->service().inspect(id, [&](const Remesher& rm) {
    d_before = rm.domain().mesh();
    skel_before = rm.domain_skeleton().feature_spec();
    sizing_before = rm.params().sizing->values();
  });

  restart();
  ASSERT_EQ(server->service().num_sessions(), 1u);
  server->service().inspect(id, [&](const Remesher& rm) {
    for (auto v : d_before.vertices())
      ASSERT_EQ(rm.domain().point(v.idx()), d_before.point(v)) << "D vertex " << v.idx();
    EXPECT_EQ(rm.domain_skeleton().feature_spec().corners, skel_before.corners);
    EXPECT_TRUE(rm.domain_skeleton().is_corner(5));
    EXPECT_TRUE(rm.domain_skeleton().is_corner(7));
    ASSERT_TRUE(rm.params().sizing);
    EXPECT_EQ(rm.params().sizing->values(), sizing_before);
    ASSERT_TRUE(rm.params().region.center.has_value());
    EXPECT_EQ(rm.params().region.radius, 1e6);
  });

  // The same roi + handle after the restore is still relative to the original rest pose.
  RemeshClient again = make_client();
  again.use(id, created.token());
  again.set_next_seq(c.last_seq() + 1);
  auto s2 = again.attach(kStreamDeadline);
  Replica r2;
  const auto t = translation(0, 0, -0.25 * mean_edge_length(input));
  const auto moved = again.transform_handle(roi, handle, t);
  wait_seq(*s2, r2, moved.seq());
  server->service().inspect(id, [&](const Remesher& rm) {
    const Vec3 want = transform_point(matrix(t), input.point(VertexHandle(kSeed)));
    EXPECT_LT((rm.domain().point(kSeed) - want).norm(), 1e-9);
  });
  expect_matches_server(r2, id);
}

}  // namespace
}  // namespace dynremesh
#endif
