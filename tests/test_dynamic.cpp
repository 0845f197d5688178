// The callback framework (thesis App. A): every operator calls pre (which may veto), post and
// end on the Hub, in registration order, with the operation's data.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/dynamic.h"
#include "core/valence_store.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

// Records every call it gets, and vetoes the operations it is told to.
class Recorder : public InfoBase {
 public:
  Recorder(std::string name, std::vector<std::string>& log) : name_(std::move(name)), log_(log) {}
  bool veto = false;

  bool pre_flip(const OpData&) override { return note("pre_flip"); }
  void post_flip(const OpData&) override { note("post_flip"); }
  bool pre_split(const OpData&) override { return note("pre_split"); }
  void post_split(const OpData& d) override {
    note("post_split");
    last_new_vertex = d.new_vertex;
  }
  bool pre_collapse(const OpData&) override { return note("pre_collapse"); }
  void post_collapse(const OpData&) override { note("post_collapse"); }
  bool pre_face_split(const OpData&) override { return note("pre_face_split"); }
  void post_face_split(const OpData&) override { note("post_face_split"); }
  bool pre_move(const OpData&) override { return note("pre_move"); }
  void post_move(const OpData&) override { note("post_move"); }
  void end(Op) override { note("end"); }
  VertexHandle last_new_vertex;

 private:
  bool note(const std::string& what) {
    log_.push_back(name_ + ":" + what);
    return !veto;
  }
  std::string name_;
  std::vector<std::string>& log_;
};

EdgeHandle interior_edge(const Mesh& m) {
  for (auto e : m.edges())
    if (!m.is_boundary(e)) return e;
  return EdgeHandle();
}

}  // namespace

TEST(Dynamic, HubCallsClientsInOrderWithPrePostEnd) {
  Mesh m = test::flat_grid(3);
  std::vector<std::string> log;
  Hub hub;
  Recorder a("a", log), b("b", log);
  hub.register_callee(&a);
  hub.register_callee(&b);
  Dynamic dynamic(m, hub);
  ASSERT_TRUE(dynamic.flip(interior_edge(m)));
  dynamic.end(Op::Flip);
  EXPECT_EQ(log, (std::vector<std::string>{"a:pre_flip", "b:pre_flip", "a:post_flip", "b:post_flip",
                                           "a:end", "b:end"}));
}

TEST(Dynamic, VetoStopsTheOperationAndLaterClients) {
  Mesh m = test::flat_grid(3);
  std::vector<std::string> log;
  Hub hub;
  Recorder a("a", log), b("b", log);
  a.veto = true;
  hub.register_callee(&a);
  hub.register_callee(&b);
  Dynamic dynamic(m, hub);
  const EdgeHandle e = interior_edge(m);
  const auto before = m.from_vertex_handle(m.halfedge_handle(e, 0));
  EXPECT_FALSE(dynamic.flip(e));
  EXPECT_EQ(m.from_vertex_handle(m.halfedge_handle(e, 0)), before);  // not flipped
  EXPECT_EQ(log, (std::vector<std::string>{"a:pre_flip"}));
  EXPECT_FALSE(dynamic.split(e, before));
  EXPECT_EQ(m.n_vertices(), 16u);
}

TEST(Dynamic, OperatorsReportTheirData) {
  Mesh m = test::flat_grid(3);
  std::vector<std::string> log;
  Hub hub;
  Recorder r("r", log);
  hub.register_callee(&r);
  Dynamic dynamic(m, hub);
  const EdgeHandle e = interior_edge(m);
  const auto parent = m.from_vertex_handle(m.halfedge_handle(e, 0));
  ASSERT_TRUE(dynamic.split(e, parent));
  const VertexHandle created = dynamic.data().new_vertex;
  EXPECT_EQ(r.last_new_vertex, created);
  EXPECT_EQ(m.point(created), m.point(parent));  // placed on its parent (thesis 3.2)
  EXPECT_EQ(m.valence(created), 4u);
  // Collapse it back: the new vertex goes away, the parent stays.
  const auto back = m.find_halfedge(created, parent);
  ASSERT_TRUE(dynamic.collapse(back));
  EXPECT_TRUE(m.status(created).deleted());
  EXPECT_EQ(dynamic.data().vertex, created);
  EXPECT_EQ(dynamic.data().quad[1], parent);
  // A move changes the position and reports it.
  const Vec3 target = m.point(parent) + Vec3(0.01, 0, 0);
  ASSERT_TRUE(dynamic.move(parent, LinkPoint{}, target, nullptr));
  EXPECT_EQ(m.point(parent), target);
  EXPECT_EQ(log.back(), "r:post_move");
}

TEST(Dynamic, FaceSplitAndOneToFour) {
  Mesh m = test::flat_grid(2);
  Hub hub;
  ValenceStore valences(m);
  hub.register_callee(&valences);
  Dynamic dynamic(m, hub);
  const std::size_t f0 = m.n_faces();
  FaceHandle f(0);
  const Vec3 c = m.calc_face_centroid(f);
  ASSERT_TRUE(dynamic.face_split(f, LinkPoint{}, c));
  EXPECT_EQ(m.n_faces(), f0 + 2);
  EXPECT_EQ(valences.valence(dynamic.data().new_vertex), 3);

  // 1-to-4 on an interior-ish face: three new vertices, 4 children where the face was.
  Mesh g = test::flat_grid(4);
  Hub hub2;
  ValenceStore v2(g);
  hub2.register_callee(&v2);
  Dynamic d2(g, hub2);
  FaceHandle mid(10);
  std::vector<VertexHandle> corners(g.fv_range(mid).begin(), g.fv_range(mid).end());
  const auto created = d2.split_1to4(mid);
  ASSERT_EQ(created.size(), 3u);
  // The three new vertices form a triangle (the middle child).
  EXPECT_TRUE(g.find_halfedge(created[0], created[1]).is_valid());
  EXPECT_TRUE(g.find_halfedge(created[1], created[2]).is_valid());
  EXPECT_TRUE(g.find_halfedge(created[2], created[0]).is_valid());
  // Each corner is joined to exactly two of the new vertices, and not to the other corners'
  // across the old edges.
  for (auto corner : corners) {
    int joined = 0;
    for (auto v : created) joined += g.find_halfedge(corner, v).is_valid();
    EXPECT_EQ(joined, 2);
  }
  // The valence store followed every operation.
  for (auto v : g.vertices()) EXPECT_EQ(v2.valence(v), static_cast<int>(g.valence(v))) << v.idx();
}

TEST(ValenceStore, FollowsFlipsSplitsAndCollapses) {
  Mesh m = test::flat_grid(5);
  Hub hub;
  ValenceStore valences(m);
  hub.register_callee(&valences);
  Dynamic dynamic(m, hub);
  int done = 0;
  const std::size_t edges = m.n_edges();  // operators add edges: iterate by index
  for (std::size_t i = 0; i < edges && done <= 20; ++i) {
    const EdgeHandle e(static_cast<int>(i));
    if (m.status(e).deleted() || m.is_boundary(e)) continue;
    if (done % 3 == 0) dynamic.flip(e);
    if (done % 3 == 1) dynamic.split(e, m.from_vertex_handle(m.halfedge_handle(e, 0)));
    if (done % 3 == 2 && m.is_collapse_ok(m.halfedge_handle(e, 0)))
      dynamic.collapse(m.halfedge_handle(e, 0));
    ++done;
  }
  for (auto v : m.vertices())
    EXPECT_EQ(valences.valence(v), static_cast<int>(m.valence(v))) << "vertex " << v.idx();
}
