// The gRPC service end to end on loopback: an in-process server on 127.0.0.1:<free port>, the
// blocking client and the replica. Behaviour only, never timing (deadlines merely guard hangs).
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "client/client.h"
#include "core/io.h"
#include "core/remesher.h"
#include "server/server.h"
#include "server/session.h"
#include "tests/service_fixture.h"

namespace dynremesh {
namespace {

using client::RemeshClient;
using client::Replica;
using client::RpcError;
using test::kStreamDeadline;
using test::params_rel;
using test::ServerFixture;

TEST_F(ServerFixture, ClientMeshEqualsServerMeshAfterIterations) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.5, 6));
  EXPECT_EQ(created.num_faces(), 5000u);
  EXPECT_EQ(created.iterations(), 6u);
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  v1::Frame first;
  ASSERT_TRUE(stream->read(&first));
  EXPECT_EQ(first.kind(), v1::Frame::KIND_KEYFRAME);
  r.apply(first);
  EXPECT_EQ(r.num_faces(), 5000u);
  const auto step = c.step(6);
  const v1::Frame last = read_until(
      *stream, r, [&](const v1::Frame& f) { return settled(f, step.seq()) && f.iteration() == 6; });
  EXPECT_EQ(last.state(), v1::SESSION_STATE_FINISHED);
  EXPECT_GT(last.quality().min_angle(), 0.0);
  EXPECT_GT(last.quality().mean_quality(), 0.5);
  expect_matches_server(r, created.session_id());
  EXPECT_NE(r.num_faces(), 5000u);  // it did remesh

  // The cap is reached: more steps are refused, the snapshot shows the final mesh.
  try {
    c.step(1);
    ADD_FAILURE() << "step past the cap accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  const auto snap = c.snapshot(v1::SNAPSHOT_FORMAT_OBJ);
  EXPECT_EQ(snap.iteration(), 6u);
  // Count the OBJ's lines (whether the engine's mesh is a valid input file is not this test's
  // business).
  std::size_t v_lines = 0, f_lines = 0;
  std::istringstream obj(snap.data());
  for (std::string line; std::getline(obj, line);) {
    v_lines += line.rfind("v ", 0) == 0;
    f_lines += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(v_lines, r.num_vertices());
  EXPECT_EQ(f_lines, r.num_faces());
  EXPECT_EQ(snap.num_faces(), r.num_faces());
  const auto drc = c.snapshot(v1::SNAPSHOT_FORMAT_DRACO);
  EXPECT_EQ(drc.num_faces(), r.num_faces());
  EXPECT_FALSE(drc.data().empty());

  c.close();
  v1::Frame f;
  while (stream->read(&f)) r.apply(f);  // the stream ends after the CLOSED frame
  EXPECT_EQ(f.state(), v1::SESSION_STATE_CLOSED);
  EXPECT_TRUE(stream->finish().ok());
  EXPECT_EQ(server->service().num_sessions(), 0u);
}

TEST_F(ServerFixture, SetTargetsIsReflectedWithItsSequenceNumber) {
  RemeshClient c = make_client();
  c.create_session(bytes, params_rel(1.0, 50));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  c.set_next_seq(41);
  const auto e = c.set_targets([] {
    v1::Targets t;
    t.set_target_edge(2.0);
    return t;
  }());
  EXPECT_EQ(e.seq(), 41u);
  const v1::Frame f =
      read_until(*stream, r, [&](const v1::Frame& f) { return f.last_applied_seq() == 41; });
  EXPECT_NEAR(f.eps_max(), 4.0 / 3.0 * 2.0, 1e-12);
  EXPECT_NEAR(f.eps_min(), 0.8 * 2.0, 1e-12);
  const auto st = c.step(2);
  EXPECT_EQ(st.seq(), 42u);
  const v1::Frame g = read_until(*stream, r, [&](const v1::Frame& f) { return settled(f, 42); });
  EXPECT_EQ(g.iteration(), 2u);
  EXPECT_EQ(g.last_applied_seq(), 42u);
  expect_matches_server(r, c.session().session_id());

  // A retry of the last edit is acknowledged, an older seq refused.
  c.set_next_seq(42);
  EXPECT_EQ(c.step(1).seq(), 42u);
  c.set_next_seq(7);
  try {
    c.pause();
    ADD_FAILURE() << "old seq accepted";
  } catch (const RpcError& err) {
    EXPECT_EQ(err.code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  // Invalid targets are refused and name the problem.
  c.set_next_seq(50);
  try {
    v1::Targets t;
    t.mutable_band()->set_eps_min(1.0);
    t.mutable_band()->set_eps_max(1.5);
    c.set_targets(t);
    ADD_FAILURE() << "bad band accepted";
  } catch (const RpcError& err) {
    EXPECT_EQ(err.code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(std::string(err.what()).find("eps_max"), std::string::npos) << err.what();
  }
}

// The cap bounds the work a request causes, not the session's life: new targets after the cap
// was reached grant the session's iterations again (the page's slider moved after a run ended).
TEST_F(ServerFixture, NewTargetsAfterTheCapGrantItsIterationsAgain) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.0, 3));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const auto run = c.step(3);
  const v1::Frame done = read_until(
      *stream, r, [&](const v1::Frame& f) { return settled(f, run.seq()) && f.iteration() == 3; });
  EXPECT_EQ(done.state(), v1::SESSION_STATE_FINISHED);
  EXPECT_EQ(done.iterations_cap(), 3u);
  try {
    c.step(1);
    ADD_FAILURE() << "step past the cap accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  const auto finer = c.set_targets([] {
    v1::Targets t;
    t.set_target_edge_rel(0.5);
    return t;
  }());
  EXPECT_EQ(finer.iteration(), 3u);
  EXPECT_EQ(finer.iterations_cap(), 6u);
  const auto more = c.step(3);
  const v1::Frame g = read_until(
      *stream, r, [&](const v1::Frame& f) { return settled(f, more.seq()) && f.iteration() == 6; });
  EXPECT_EQ(g.state(), v1::SESSION_STATE_FINISHED);
  EXPECT_EQ(g.iterations_cap(), 6u);
  EXPECT_GT(g.num_faces(), 2 * done.num_faces());  // the finer targets were remeshed
  expect_matches_server(r, created.session_id());
  // A pause, a step or a resume grants nothing: the new cap holds.
  try {
    c.step(1);
    ADD_FAILURE() << "step past the new cap accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
}

TEST_F(ServerFixture, ResumePauseCancelAreAppliedInOrder) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 1000));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const auto resumed = c.resume();
  read_until(*stream, r, [&](const v1::Frame& f) {
    return f.last_applied_seq() >= resumed.seq() && f.iteration() >= 1;
  });
  const auto paused = c.pause();
  const v1::Frame p = read_until(
      *stream, r, [&](const v1::Frame& f) { return f.last_applied_seq() >= paused.seq(); });
  EXPECT_EQ(p.state(), v1::SESSION_STATE_PAUSED);
  EXPECT_LT(p.iteration(), 1000u);
  expect_matches_server(r, created.session_id());  // paused: the frame shows the final state

  const auto cancelled = c.cancel();
  const v1::Frame q = read_until(
      *stream, r, [&](const v1::Frame& f) { return f.last_applied_seq() >= cancelled.seq(); });
  EXPECT_EQ(q.state(), v1::SESSION_STATE_CANCELLED);
  EXPECT_EQ(q.iteration(), p.iteration());  // nothing ran after the pause
  try {
    c.step(1);
    ADD_FAILURE() << "step of a cancelled session accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  expect_matches_server(r, created.session_id());
}

TEST_F(ServerFixture, MalformedUploadIsInvalidArgumentAndServerKeepsServing) {
  RemeshClient c = make_client();
  v1::SessionParams p = params_rel(1.0, 3);
  try {
    c.create_session("OFF\n3 1 0\n0 0 0\n1 0 0\n", p);
    ADD_FAILURE() << "malformed upload accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("kitten.off"), std::string::npos) << e.what();
  }
  p.set_format("xyz");
  try {
    c.create_session(bytes, p);
    ADD_FAILURE() << "unknown format accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  p.set_format("draco");
  try {
    c.create_session("DRACO-not-really", p);
    ADD_FAILURE() << "bad draco accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  // Still serving.
  const auto ok = c.create_session(bytes, params_rel(1.0, 3));
  EXPECT_FALSE(ok.session_id().empty());
  EXPECT_EQ(server->service().num_sessions(), 1u);
}

TEST_F(ServerFixture, DracoUploadRoundTrip) {
  RemeshClient c = make_client();
  c.create_session(bytes, params_rel(1.0, 3));
  const auto drc = c.snapshot(v1::SNAPSHOT_FORMAT_DRACO);
  v1::SessionParams p = params_rel(1.0, 3);
  p.set_format("draco");
  const auto created = c.create_session(drc.data(), p);
  EXPECT_EQ(created.num_faces(), 5000u);
}

TEST_F(ServerFixture, UnknownSessionIsNotFoundAndWrongTokenIsPermissionDenied) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.0, 3));
  RemeshClient other = make_client();
  other.use("no-such-session", created.token());
  try {
    other.step(1);
    ADD_FAILURE() << "unknown session accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    auto s = other.attach(kStreamDeadline);
    v1::Frame f;
    EXPECT_FALSE(s->read(&f));
    EXPECT_EQ(s->finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  other.use(created.session_id(), "wrong-token");
  try {
    other.snapshot(v1::SNAPSHOT_FORMAT_OBJ);
    ADD_FAILURE() << "wrong token accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::PERMISSION_DENIED);
  }
  {
    auto s = other.attach(kStreamDeadline);
    v1::Frame f;
    EXPECT_FALSE(s->read(&f));
    EXPECT_EQ(s->finish().error_code(), grpc::StatusCode::PERMISSION_DENIED);
  }
  // The real owner is unaffected.
  EXPECT_EQ(c.step(1).seq(), 1u);
}

TEST_F(ServerFixture, SlowSubscriberConvergesToTheSameMesh) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 10));
  auto fast_stream = c.attach(kStreamDeadline);
  auto slow_stream = c.attach(kStreamDeadline);
  const auto step = c.step(10);
  Replica slow;
  std::size_t slow_frames = 0;
  std::thread slow_reader([&] {
    try {
      read_until(
          *slow_stream, slow,
          [&](const v1::Frame& f) { return settled(f, step.seq()) && f.iteration() == 10; },
          &slow_frames, std::chrono::milliseconds(150));
    } catch (const std::exception& e) {
      ADD_FAILURE() << "slow subscriber: " << e.what();
    }
  });
  Replica fast;
  std::size_t fast_frames = 0;
  read_until(
      *fast_stream, fast,
      [&](const v1::Frame& f) { return settled(f, step.seq()) && f.iteration() == 10; },
      &fast_frames);
  slow_reader.join();
  expect_matches_server(fast, created.session_id());
  expect_matches_server(slow, created.session_id());
  EXPECT_GE(slow_frames, 2u);  // at least the keyframe and one delta
}

TEST_F(ServerFixture, DisconnectAndReattachGetsAKeyframeThenDeltas) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 12));
  {
    auto first = c.attach(kStreamDeadline);
    Replica r;
    const auto step = c.step(4);
    read_until(*first, r, [&](const v1::Frame& f) {
      return f.last_applied_seq() >= step.seq() && f.iteration() >= 2;
    });
    first->cancel();  // the client drops the stream while the session runs on
    v1::Frame f;
    while (first->read(&f)) {
    }
    EXPECT_EQ(first->finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  const auto detached = c.step(2);  // runs while nobody is attached
  auto second = c.attach(kStreamDeadline);
  Replica r;
  v1::Frame key;
  ASSERT_TRUE(second->read(&key));
  EXPECT_EQ(key.kind(), v1::Frame::KIND_KEYFRAME);
  EXPECT_EQ(key.frame_number(), 0u);
  r.apply(key);
  read_until(*second, r, [&](const v1::Frame& f) { return settled(f, detached.seq()); });
  const auto rest = c.step(6);
  std::size_t deltas = 0;
  const v1::Frame last = read_until(*second, r, [&](const v1::Frame& f) {
    deltas += f.kind() == v1::Frame::KIND_DELTA;
    EXPECT_NE(f.kind(), v1::Frame::KIND_KEYFRAME);
    return settled(f, rest.seq());
  });
  EXPECT_EQ(last.iteration(), 12u);
  EXPECT_EQ(last.state(), v1::SESSION_STATE_FINISHED);
  EXPECT_GE(deltas, 1u);
  expect_matches_server(r, created.session_id());
}

TEST_F(ServerFixture, BatchJobRunsToTheCapAndGivesItsResult) {
  RemeshClient c = make_client();
  const auto job = c.submit_job(bytes, params_rel(1.3, 4));
  auto watch = c.watch_job(kStreamDeadline);
  v1::Frame f;
  std::size_t frames = 0;
  while (watch->read(&f)) {
    ++frames;
    EXPECT_FALSE(f.has_patch());  // no geometry on WatchJob
  }
  EXPECT_TRUE(watch->finish().ok());
  EXPECT_GE(frames, 1u);
  EXPECT_EQ(f.state(), v1::SESSION_STATE_FINISHED);
  EXPECT_EQ(f.iteration(), 4u);
  const auto result = c.result(v1::SNAPSHOT_FORMAT_PLY);
  EXPECT_EQ(result.iteration(), 4u);
  EXPECT_EQ(result.num_faces(), f.num_faces());
  EXPECT_FALSE(result.data().empty());

  // A session that is paused has no result yet.
  RemeshClient d = make_client();
  d.create_session(bytes, params_rel(1.3, 4));
  try {
    d.result(v1::SNAPSHOT_FORMAT_OBJ);
    ADD_FAILURE() << "result of a paused session";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
}

TEST_F(ServerFixture, HealthServiceSaysServing) {
  const auto channel = RemeshClient::connect(server->address());
  EXPECT_EQ(client::check_health(channel), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST_F(ServerFixture, IdleStreamsGetHeartbeats) {
  RemeshClient c = make_client();
  c.create_session(bytes, params_rel(1.0, 3));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const v1::Frame f = read_until(
      *stream, r, [](const v1::Frame& f) { return f.kind() == v1::Frame::KIND_HEARTBEAT; });
  EXPECT_EQ(f.kind(), v1::Frame::KIND_HEARTBEAT);
  EXPECT_FALSE(f.has_patch());
  EXPECT_EQ(f.iteration(), 0u);
  EXPECT_EQ(r.num_faces(), 5000u);  // the keyframe came first and heartbeats change nothing
}

// The dynremesh-client binary against the in-process server: exit codes and the saved mesh.
int run_client(const std::string& args) {
  const std::string cmd = std::string(DYNREMESH_CLIENT_CLI) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST_F(ServerFixture, ClientCommandRemeshesAndReportsErrors) {
  const std::string out = ::testing::TempDir() + "dynremesh_client_out.obj";
  std::remove(out.c_str());
  const std::string server_arg = "--server " + server->address();
  EXPECT_EQ(run_client("remesh " + server_arg + " " DYNREMESH_MESH_DIR "/kitten.off " + out +
                       " --target-edge-rel 1.5 --iterations 3"),
            0);
  const LoadedMesh m = load_mesh(out, LoadOptions{.repair = true});
  EXPECT_GT(m.mesh.n_faces(), 1000u);
  EXPECT_EQ(server->service().num_sessions(), 0u);  // the command closes its session

  const std::string bad = ::testing::TempDir() + "dynremesh_client_bad.off";
  {
    std::ofstream f(bad);
    f << "OFF\n3 1 0\n0 0 0\n";
  }
  EXPECT_EQ(run_client("remesh " + server_arg + " " + bad + " " + out + " --target-edge 1"), 2);
  EXPECT_EQ(run_client("watch " + server_arg + " --session nope --token x"), 2);
  EXPECT_EQ(run_client("health " + server_arg), 0);
}

// The client binary's output and exit code.
std::string run_client_output(const std::string& args, int* rc) {
  const std::string cmd = std::string(DYNREMESH_CLIENT_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  for (std::size_t n; p && (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = p ? pclose(p) : -1;
  *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST_F(ServerFixture, ClientEditCommandAppliesEditsAndReportsRefusals) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 5));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const std::string common = "edit --server " + server->address() + " --session " +
                             created.session_id() + " --token " + created.token();
  EXPECT_EQ(run_client(common + " --seq 1 --step 2"), 0);
  const v1::Frame f = read_until(*stream, r, [](const v1::Frame& f) { return settled(f, 1); });
  EXPECT_EQ(f.iteration(), 2u);
  EXPECT_EQ(run_client(common + " --seq 1 --pause"), 0);  // a retry of seq 1: acknowledged
  EXPECT_EQ(run_client(common + " --seq 2 --target-edge 3"), 0);
  const v1::Frame g =
      read_until(*stream, r, [](const v1::Frame& f) { return f.last_applied_seq() >= 2; });
  EXPECT_NEAR(g.eps_max(), 4.0, 1e-12);
  EXPECT_EQ(run_client(common + " --seq 1 --pause"), 2);           // old seq: FAILED_PRECONDITION
  EXPECT_EQ(run_client(common + " --seq 3"), 2);                   // no edit given
  EXPECT_EQ(run_client(common + " --seq 3 --pause --resume"), 2);  // two edits
  EXPECT_EQ(run_client(common + " --seq 3 --step 0"), 2);          // bad value
  EXPECT_EQ(run_client("edit --server " + server->address() + " --session " + created.session_id() +
                       " --token wrong --seq 3 --pause"),
            2);
  EXPECT_EQ(run_client(common + " --seq 3 --cancel"), 0);
  EXPECT_EQ(run_client(common + " --seq 4 --resume"), 2);  // cancelled: FAILED_PRECONDITION
  const v1::Frame h =
      read_until(*stream, r, [](const v1::Frame& f) { return f.last_applied_seq() >= 3; });
  EXPECT_EQ(h.state(), v1::SESSION_STATE_CANCELLED);
}

TEST_F(ServerFixture, ClientLoadtestPrintsItsFigures) {
  int rc = -1;
  const std::string out =
      run_client_output("loadtest --server " + server->address() +
                            " --sessions 2 --duration 2 --warmup 0.2 --apply-frames",
                        &rc);
  EXPECT_EQ(rc, 0) << out;
  for (const char* figure : {"sessions held: 2 of 2", "iterations/s:", "frames/s:",
                             "frame bytes/s:", "p50", "p95", "p99", "errors: 0"})
    EXPECT_NE(out.find(figure), std::string::npos) << figure << " missing in\n" << out;
  // Speed-independent consistency: edits are sent every interval, and each one is either
  // answered by a frame or reported as unanswered.
  const auto at = out.find("(", out.find("p99"));
  ASSERT_NE(at, std::string::npos) << out;
  unsigned long long answered = 0, sent = 0, unanswered = 0;
  ASSERT_EQ(std::sscanf(out.c_str() + at, "(%llu answered of %llu sent, %llu unanswered", &answered,
                        &sent, &unanswered),
            3)
      << out;
  EXPECT_GT(sent, 0u) << out;
  EXPECT_EQ(answered + unanswered, sent) << out;
  EXPECT_EQ(server->service().num_sessions(), 0u);  // it closes its sessions

  run_client_output("loadtest --server " + server->address() + " --mesh /no/such.off", &rc);
  EXPECT_EQ(rc, 2);
  const std::string down =
      run_client_output("loadtest --server 127.0.0.1:1 --sessions 1 --duration 0.5", &rc);
  EXPECT_EQ(rc, 1) << down;
  EXPECT_NE(down.find("sessions held: 0 of 1"), std::string::npos) << down;
}

struct ShortIdleServer : ServerFixture {
  void configure(service::ServiceOptions& o) override { o.idle_timeout_seconds = 0.2; }
};

TEST_F(ShortIdleServer, UnattachedIdleSessionsAreClosed) {
  RemeshClient c = make_client();
  c.create_session(bytes, params_rel(1.0, 3));
  // Poll (bounded) until the session is gone; what is asserted is that it goes, not when.
  for (int i = 0; i < 600 && server->service().num_sessions() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(server->service().num_sessions(), 0u);
  try {
    c.step(1);
    ADD_FAILURE() << "closed session still answers";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::NOT_FOUND);
  }
}

struct LimitedServer : ServerFixture {
  void configure(service::ServiceOptions& o) override {
    o.max_sessions = 1;
    o.max_upload_bytes = 200'000;  // kitten.off is ~ 150 kB
    o.max_faces = 20'000;
  }
};

TEST_F(LimitedServer, LimitsAreResourceExhaustedAndNamed) {
  RemeshClient c = make_client();
  try {
    c.create_session(bytes + std::string(60'000, ' '), params_rel(1.0, 3), 4096);
    ADD_FAILURE() << "oversized upload accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(std::string(e.what()).find("max-upload-bytes"), std::string::npos) << e.what();
  }
  try {
    c.create_session(bytes, params_rel(0.1, 3));  // ~100x the faces
    ADD_FAILURE() << "too fine a target accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(std::string(e.what()).find("max-faces"), std::string::npos) << e.what();
  }
  c.create_session(bytes, params_rel(1.0, 3));
  try {
    c.create_session(bytes, params_rel(1.0, 3));
    ADD_FAILURE() << "second session accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(std::string(e.what()).find("max-sessions"), std::string::npos) << e.what();
  }
}

// The state a round leaves: a session running to its cap finishes at convergence unless an edit
// accepted during the round waits for the engine (new targets undo the convergence). The race is
// too narrow to provoke through the service; CI once lost a slider move to it.
TEST(SessionState, ConvergenceFinishesARunOnlyWhenNoEditWaits) {
  using service::Session;
  auto running = [](std::uint64_t accepted) {
    auto s = std::make_unique<Session>();
    s->cap = 10;
    s->state = v1::SESSION_STATE_RUNNING;
    s->run_to_cap = true;
    s->seq_to_apply = accepted;
    return s;
  };
  struct Case {
    std::uint64_t accepted, applied;  // the last edit accepted, the last the round applied
    bool targets_waiting;
    std::uint32_t iteration;
    bool converged;
    v1::SessionState expected;
    const char* why;
  };
  const Case cases[] = {
      {4, 4, false, 3, true, v1::SESSION_STATE_FINISHED, "converged, nothing waits"},
      {5, 4, false, 3, true, v1::SESSION_STATE_RUNNING, "edit 5 accepted after the last look"},
      {5, 5, true, 3, true, v1::SESSION_STATE_RUNNING, "targets waiting"},
      {5, 4, false, 3, false, v1::SESSION_STATE_RUNNING, "not converged"},
      {5, 4, true, 10, true, v1::SESSION_STATE_FINISHED, "the cap ends it whatever waits"},
  };
  for (const Case& c : cases) {
    auto s = running(c.accepted);
    if (c.targets_waiting) s->pending_targets = EdgeTargets::from_length(0.5);
    s->settle_round_locked(c.iteration, c.converged, c.applied);
    EXPECT_EQ(s->state, c.expected) << c.why;
  }
  // Steps asked for: the session pauses once they are done, converged or not.
  auto s = running(4);
  s->run_to_cap = false;
  s->pending_steps = 1;
  s->settle_round_locked(3, true, 4);
  EXPECT_EQ(s->state, v1::SESSION_STATE_RUNNING) << "a step still to run";
  s->pending_steps = 0;
  s->settle_round_locked(4, true, 4);
  EXPECT_EQ(s->state, v1::SESSION_STATE_PAUSED) << "the steps asked for are done";
  s->settle_round_locked(10, true, 4);
  EXPECT_EQ(s->state, v1::SESSION_STATE_PAUSED) << "only a running session changes";
}

}  // namespace
}  // namespace dynremesh
#endif
