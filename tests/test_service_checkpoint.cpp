// Session checkpoints: the file format (round trip, corruption detected), a graceful restart
// restores sessions (same id and token, the mesh within quantization, edits continue), a
// `kill -9` of dynremesh-server loses at most --checkpoint-every iterations, and a corrupt
// checkpoint is skipped with a log line naming the file.
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>
#include <signal.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/domain.h"
#include "core/remesher.h"
#include "server/checkpoint.h"
#include "tests/service_fixture.h"

namespace dynremesh {
namespace {

namespace fs = std::filesystem;
using client::RemeshClient;
using client::Replica;
using client::RpcError;
using service::CheckpointData;
using service::CheckpointError;
using test::kStreamDeadline;
using test::params_rel;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// A fresh folder per test (and per process: other checkouts may run the suite at the same time).
std::string fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("dynremesh_ckpt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

CheckpointData small_checkpoint() {
  CheckpointData c;
  c.session_id = "00ff";
  c.token = "secret";
  c.state = 1;
  c.cap = 9;
  c.budget = 6;
  c.iteration = 3;
  c.last_seq = 4;
  c.applied_seq = 4;
  c.targets = EdgeTargets::from_length(0.5);
  c.pending_targets = EdgeTargets::from_band(0.1, 0.3);
  c.domain_points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  c.domain_faces = {{0, 1, 2}};
  c.faces = {{0, 1, 2}};
  c.link = {LinkPoint{0, Vec3(1, 0, 0)}, LinkPoint{0, Vec3(0, 1, 0)},
            LinkPoint{0, Vec3(0.2, 0.3, 0.5)}};
  return c;
}

TEST(CheckpointFormat, RoundTripsAndRejectsDamage) {
  const CheckpointData c = small_checkpoint();
  const std::string bytes = service::encode_checkpoint(c);
  const CheckpointData d = service::decode_checkpoint(bytes);
  EXPECT_EQ(d.session_id, c.session_id);
  EXPECT_EQ(d.token, c.token);
  EXPECT_EQ(d.iteration, 3u);
  EXPECT_EQ(d.cap, 9u);
  EXPECT_EQ(d.budget, 6u);
  EXPECT_EQ(d.last_seq, 4u);
  ASSERT_TRUE(d.pending_targets.has_value());
  EXPECT_DOUBLE_EQ(d.pending_targets->eps_max, 0.3);
  EXPECT_DOUBLE_EQ(d.targets.eps_min, c.targets.eps_min);
  EXPECT_TRUE(d.targets.from_target_length);
  ASSERT_EQ(d.link.size(), 3u);
  EXPECT_DOUBLE_EQ(d.link[2].bary[2], 0.5);

  auto rejects = [](const std::string& b, const std::string& why) {
    try {
      service::decode_checkpoint(b);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  rejects(bytes.substr(0, 10), "truncated");
  rejects(bytes.substr(0, bytes.size() - 1), "size mismatch");
  std::string flipped = bytes;
  flipped[flipped.size() - 5] ^= 0x40;
  rejects(flipped, "checksum");
  std::string magic = bytes;
  magic[0] = 'X';
  rejects(magic, "magic");
  std::string version = bytes;
  version[8] = 7;
  rejects(version, "version");
  CheckpointData bad = c;
  bad.faces = {{0, 1, 5}};
  rejects(service::encode_checkpoint(bad), "out of range");
  bad = c;
  bad.link[1].face = 3;
  rejects(service::encode_checkpoint(bad), "D face 3");
}

struct CheckpointServer : test::ServerFixture {
  void configure(service::ServiceOptions& o) override {
    o.checkpoint_dir = fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    o.checkpoint_every = 2;
  }
  void TearDown() override {
    test::ServerFixture::TearDown();
    fs::remove_all(options.checkpoint_dir);
  }
  std::string file_of(const std::string& id) const {
    return (fs::path(options.checkpoint_dir) / (id + ".ckpt")).string();
  }
};

TEST_F(CheckpointServer, RestartRestoresTheSession) {
  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 20));
  const std::string id = created.session_id();
  EXPECT_TRUE(fs::exists(file_of(id)));  // written at creation
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const auto step = c.step(5);
  read_until(*stream, r, [&](const v1::Frame& f) { return settled(f, step.seq()); });
  Mesh before;
  server->service().inspect(id, [&](const Remesher& rm) { before = rm.result(); });
  ASSERT_GT(before.n_faces(), 0u);

  restart();
  // The old stream got a final frame, then UNAVAILABLE.
  v1::Frame f;
  bool saw_final = false;
  while (stream->read(&f)) saw_final = saw_final || f.message() == "server shutting down";
  EXPECT_TRUE(saw_final);
  EXPECT_EQ(stream->finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  ASSERT_EQ(server->service().num_sessions(), 1u);

  RemeshClient again = make_client();
  again.use(id, created.token());
  auto s2 = again.attach(kStreamDeadline);
  Replica r2;
  v1::Frame key;
  ASSERT_TRUE(s2->read(&key));
  ASSERT_EQ(key.kind(), v1::Frame::KIND_KEYFRAME);
  r2.apply(key);
  EXPECT_EQ(key.iteration(), 5u);
  EXPECT_EQ(key.last_applied_seq(), step.seq());
  EXPECT_EQ(key.state(), v1::SESSION_STATE_PAUSED);
  EXPECT_EQ(key.iterations_cap(), 20u);
  // The restored mesh is compact: its ids are the old mesh's compact indices.
  test::expect_replica_equals(r2, before, r2.quantization());
  expect_matches_server(r2, id);

  // A retry of the last edit is still recognised; new edits continue the numbering.
  again.set_next_seq(step.seq());
  EXPECT_EQ(again.step(1).seq(), step.seq());
  const auto more = again.step(2);
  const v1::Frame g =
      read_until(*s2, r2, [&](const v1::Frame& f) { return settled(f, more.seq()); });
  EXPECT_EQ(g.iteration(), 7u);
  expect_matches_server(r2, id);

  RemeshClient thief = make_client();
  thief.use(id, "wrong-token");
  try {
    thief.snapshot(v1::SNAPSHOT_FORMAT_OBJ);
    ADD_FAILURE() << "wrong token accepted after the restore";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::PERMISSION_DENIED);
  }
  auto ts = thief.attach(kStreamDeadline);
  EXPECT_FALSE(ts->read(&f));
  EXPECT_EQ(ts->finish().error_code(), grpc::StatusCode::PERMISSION_DENIED);

  // Closing deletes the checkpoint (asynchronously: poll, bounded).
  again.close();
  for (int i = 0; i < 400 && fs::exists(file_of(id)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(fs::exists(file_of(id)));
}

// SessionParams.region_map: the region relaxes in its own map (thesis 4.1's faster path) where
// the mode allows it, later regions are judged the same way, and a restart keeps the mode.
// kitten's ball at vertex 0 (5 % of the diagonal) maps with anisotropy 1.21, at vertex 2000
// with 1.45 (over auto's 1.25).
TEST_F(CheckpointServer, RegionMapModeChoosesTheRegionsMapAndSurvivesARestart) {
  Mesh d;
  {
    RemeshClient probe = make_client();
    const auto id = probe.create_session(bytes, params_rel(1.0, 20)).session_id();
    server->service().inspect(id, [&](const Remesher& rm) { d = rm.domain().mesh(); });
    probe.close();
  }
  const double diagonal = Domain(d).bbox_diagonal();
  auto ball = [&](int vertex) {
    v1::Region r;
    const Vec3 p = d.point(VertexHandle(vertex));
    r.mutable_ball()->set_x(p[0]);
    r.mutable_ball()->set_y(p[1]);
    r.mutable_ball()->set_z(p[2]);
    r.mutable_ball()->set_radius(0.05 * diagonal);
    return r;
  };
  auto uses_map = [&](const std::string& id) {
    bool uses = false;
    server->service().inspect(id, [&](const Remesher& rm) { uses = rm.uses_region_map(); });
    return uses;
  };
  auto create = [&](RemeshClient& c, v1::RegionMapMode mode, int vertex) {
    v1::SessionParams p = params_rel(1.0, 20);
    p.set_region_map(mode);
    *p.mutable_region() = ball(vertex);
    return c.create_session(bytes, p).session_id();
  };
  RemeshClient local = make_client(), whole = make_client(), chosen = make_client();
  EXPECT_FALSE(uses_map(create(local, v1::REGION_MAP_MODE_UNSPECIFIED, 0)));
  EXPECT_TRUE(uses_map(create(whole, v1::REGION_MAP_MODE_WHOLE, 2000)));
  const std::string id = create(chosen, v1::REGION_MAP_MODE_AUTO, 2000);
  EXPECT_FALSE(uses_map(id)) << "auto: the map at vertex 2000 stretches D's triangles";
  auto stream = chosen.attach(kStreamDeadline);
  Replica r;
  const auto moved = chosen.set_region(ball(0));
  read_until(*stream, r, [&](const v1::Frame& f) { return f.last_applied_seq() >= moved.seq(); });
  EXPECT_TRUE(uses_map(id)) << "auto: the map at vertex 0 keeps them";

  restart();
  EXPECT_TRUE(uses_map(id)) << "restored with its mode and region";
  RemeshClient again = make_client();
  again.use(id, chosen.session().token());
  again.set_next_seq(moved.seq() + 1);
  auto s2 = again.attach(kStreamDeadline);
  Replica r2;
  const auto back = again.set_region(ball(2000));
  read_until(*s2, r2, [&](const v1::Frame& f) { return f.last_applied_seq() >= back.seq(); });
  EXPECT_FALSE(uses_map(id)) << "the restored session still judges by auto's bound";

  v1::SessionParams bad = params_rel(1.0, 20);
  bad.set_region_map(static_cast<v1::RegionMapMode>(9));
  try {
    make_client().create_session(bytes, bad);
    ADD_FAILURE() << "unknown region map mode accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(std::string(e.what()).find("region_map"), std::string::npos) << e.what();
  }
}

TEST_F(CheckpointServer, CorruptCheckpointsAreSkippedAndTheServerServes) {
  RemeshClient c = make_client();
  const std::string id = c.create_session(bytes, params_rel(1.3, 20)).session_id();
  server.reset();  // graceful: the checkpoint is complete
  const std::string good = file_of(id);
  const std::string full = read_all(good);
  ASSERT_GT(full.size(), 1000u);
  write_all(good, full.substr(0, full.size() / 2));  // truncated
  const std::string garbage = file_of("deadbeef");
  write_all(garbage, "this is not a checkpoint at all, but long enough to have a header");
  const std::string renamed = file_of("0123456789ab");
  write_all(renamed, full);  // a valid file under another session's name

  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  spdlog::default_logger()->sinks().push_back(sink);
  server = std::make_unique<service::Server>("127.0.0.1:0", options);
  spdlog::default_logger()->sinks().pop_back();
  EXPECT_EQ(server->service().num_sessions(), 0u);
  std::string log;
  for (const auto& line : sink->last_formatted()) log += line;
  for (const auto& path : {good, garbage, renamed})
    EXPECT_NE(log.find("checkpoint " + path + " skipped"), std::string::npos) << log;
  EXPECT_NE(log.find("size mismatch"), std::string::npos) << log;
  EXPECT_NE(log.find("bad magic"), std::string::npos) << log;

  RemeshClient d = make_client();
  const auto created = d.create_session(bytes, params_rel(1.3, 3));
  EXPECT_EQ(d.step(1).seq(), 1u);
  EXPECT_EQ(server->service().num_sessions(), 1u);
  EXPECT_TRUE(fs::exists(file_of(created.session_id())));
}

// dynremesh-server as a child process, killed with SIGKILL: the restarted server continues from
// the last periodic checkpoint.
struct ServerProcess {
  pid_t pid = -1;
  std::string address;
  ServerProcess(const std::string& dir, const std::string& log) {
    pid = fork();
    if (pid == 0) {
      const std::string redirect = log;
      FILE* out = std::freopen(redirect.c_str(), "w", stdout);
      (void)out;
      execl(DYNREMESH_SERVER_CLI, DYNREMESH_SERVER_CLI, "--listen", "127.0.0.1:0",
            "--checkpoint-dir", dir.c_str(), "--checkpoint-every", "3", "--metrics-listen", "",
            "--log-level", "warn", static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 600 && address.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::istringstream in(read_all(log));
      for (std::string line; std::getline(in, line);)
        if (line.rfind("listening on ", 0) == 0) address = line.substr(13);
    }
  }
  void kill9() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      pid = -1;
    }
  }
  ~ServerProcess() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

TEST(CheckpointProcess, KillNineLosesAtMostTheIterationsSinceTheLastCheckpoint) {
  const std::string dir = fresh_dir("kill9");
  const std::string log = dir + "/server.out";
  std::string id, token;
  std::uint32_t seen = 0, written = 0;
  {
    ServerProcess p(dir, log);
    ASSERT_FALSE(p.address.empty()) << read_all(log);
    RemeshClient c(RemeshClient::connect(p.address));
    const auto created = c.create_session(test::kitten_bytes(), params_rel(1.3, 1000));
    id = created.session_id();
    token = created.token();
    auto stream = c.attach(kStreamDeadline);
    c.resume();
    Replica r;
    v1::Frame f;
    while (stream->read(&f)) {
      r.apply(f);
      if (f.iteration() >= 7) break;
    }
    seen = f.iteration();
    // Checkpoints are written off the frame path (service.cpp), so one may still be in flight
    // at the kill: the guarantee is the last one written before it. Wait (the session runs on)
    // until one of iteration >= seen - 3 is on disk, so the bound below is not vacuous.
    const std::string path = dir + "/" + id + ".ckpt";
    for (int i = 0; i < 200; ++i) {
      if (std::filesystem::exists(path) && service::read_checkpoint(path).iteration + 3 >= seen)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(std::filesystem::exists(path));
    written = service::read_checkpoint(path).iteration;
    p.kill9();
  }
  ASSERT_GE(seen, 7u);
  EXPECT_GE(written + 3, seen);
  ServerProcess p(dir, log);
  ASSERT_FALSE(p.address.empty()) << read_all(log);
  RemeshClient c(RemeshClient::connect(p.address));
  c.use(id, token);
  auto stream = c.attach(kStreamDeadline);
  v1::Frame key;
  ASSERT_TRUE(stream->read(&key));
  // Nothing written before the kill is lost: the restored iteration is at least the one on disk
  // then (a write in flight may have landed too).
  EXPECT_GE(key.iteration(), written);
  EXPECT_EQ(key.state(), v1::SESSION_STATE_RUNNING);  // and it carries on
  // A restored session measures its distance when it is restored (the viewer's plot goes on);
  // the session runs on, so the keyframe may show a later iteration than the measurement.
  ASSERT_TRUE(key.has_distance());
  EXPECT_LE(key.distance().iteration(), key.iteration());
  EXPECT_GT(key.distance().hausdorff_relative(), 0.0);
  stream->cancel();
  stream->finish();
  p.kill9();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dynremesh
#endif
