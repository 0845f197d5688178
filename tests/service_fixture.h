#pragma once
// The in-process service on loopback for the service tests: a server on 127.0.0.1:<free port>,
// the blocking client, the replica, and the shared helpers (read frames until a condition,
// compare a replica with the server's engine).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "client/client.h"
#include "core/remesher.h"
#include "server/server.h"
#include "tests/replica_check.h"

namespace dynremesh::test {

constexpr double kStreamDeadline = 300;  // seconds; a guard against hangs, not a timing test

inline std::string kitten_bytes() {
  std::ifstream in(DYNREMESH_MESH_DIR "/kitten.off", std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline v1::SessionParams params_rel(double rel, std::uint32_t iterations) {
  v1::SessionParams p;
  p.set_format("off");
  p.set_name("kitten.off");
  p.set_iterations(iterations);
  p.mutable_targets()->set_target_edge_rel(rel);
  return p;
}

struct ServerFixture : public ::testing::Test {
  using RemeshClient = client::RemeshClient;
  using Replica = client::Replica;

  void SetUp() override {
    options.workers = 2;
    options.heartbeat_seconds = 0.5;
    configure(options);
    server = std::make_unique<service::Server>("127.0.0.1:0", options);
    bytes = kitten_bytes();
    ASSERT_FALSE(bytes.empty()) << "missing " DYNREMESH_MESH_DIR "/kitten.off";
  }
  void TearDown() override { server.reset(); }
  virtual void configure(service::ServiceOptions&) {}
  // A graceful shutdown, then a new server with the same options (on a new port).
  void restart() {
    server.reset();
    server = std::make_unique<service::Server>("127.0.0.1:0", options);
  }
  RemeshClient make_client() { return RemeshClient(RemeshClient::connect(server->address())); }

  // Reads and applies frames until `done` holds for one; fails if the stream ends first.
  static v1::Frame read_until(RemeshClient::Stream& s, Replica& r,
                              const std::function<bool(const v1::Frame&)>& done,
                              std::size_t* frames = nullptr,
                              std::chrono::milliseconds pause = std::chrono::milliseconds(0)) {
    v1::Frame f;
    while (s.read(&f)) {
      r.apply(f);
      if (frames) ++*frames;
      if (done(f)) return f;
      if (pause.count()) std::this_thread::sleep_for(pause);
    }
    // Finish() may be called once only; throwing ends the test (or the reader thread) here.
    throw std::runtime_error("stream ended: " + s.finish().error_message());
  }
  static bool settled(const v1::Frame& f, std::uint64_t seq) {
    return f.last_applied_seq() >= seq && f.state() != v1::SESSION_STATE_RUNNING;
  }

  // The replica equals the server's engine state: same ids and corners, positions within half a
  // quantization step, and the same skeleton (bone edges and corners by id).
  void expect_matches_server(const Replica& r, const std::string& session) {
    const bool found = server->service().inspect(session, [&](const Remesher& rm) {
      expect_replica_equals(r, rm.mesh(), r.quantization());
      std::vector<std::pair<std::uint32_t, std::uint32_t>> bones;
      std::vector<std::uint32_t> corners;
      const Mesh& m = rm.mesh();
      for (auto e : m.edges()) {
        if (!rm.skeleton().is_bone(e)) continue;
        const auto h = m.halfedge_handle(e, 0);
        const auto a = static_cast<std::uint32_t>(m.from_vertex_handle(h).idx());
        const auto b = static_cast<std::uint32_t>(m.to_vertex_handle(h).idx());
        bones.emplace_back(std::min(a, b), std::max(a, b));
      }
      std::sort(bones.begin(), bones.end());
      for (auto v : m.vertices())
        if (rm.skeleton().role(v) == SkeletonRole::Corner)
          corners.push_back(static_cast<std::uint32_t>(v.idx()));
      EXPECT_EQ(r.bone_edges(), bones) << "the replica's skeleton differs from the server's";
      EXPECT_EQ(r.corners(), corners) << "the replica's corners differ from the server's";
    });
    EXPECT_TRUE(found);
  }

  service::ServiceOptions options;
  std::unique_ptr<service::Server> server;
  std::string bytes;
};

}  // namespace dynremesh::test
