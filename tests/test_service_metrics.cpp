// The Prometheus endpoint: scraped over plain HTTP from the test, its counters move with the
// session (sessions, iterations, frame bytes by kind, the edit-to-frame histogram).
#ifdef DYNREMESH_HAVE_SERVICE
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <map>

#include "tests/service_fixture.h"

namespace dynremesh {
namespace {

using client::RemeshClient;
using client::Replica;
using test::kStreamDeadline;
using test::params_rel;

// GET /metrics from 127.0.0.1:port with HTTP/1.0 (the server closes the connection at the end).
std::string http_get_metrics(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{10, 0};  // a guard against hangs
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    throw std::runtime_error("connect to the metrics port failed");
  }
  const std::string req = "GET /metrics HTTP/1.0\r\nHost: localhost\r\n\r\n";
  if (::send(fd, req.data(), req.size(), 0) != static_cast<ssize_t>(req.size())) {
    ::close(fd);
    throw std::runtime_error("send failed");
  }
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, n);
  ::close(fd);
  return out;
}

// "name{labels} value" lines of the text format, by "name{labels}".
std::map<std::string, double> parse_samples(const std::string& body) {
  std::map<std::string, double> out;
  std::istringstream in(body);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("dynremesh_", 0) != 0) continue;
    const auto space = line.rfind(' ');
    out[line.substr(0, space)] = std::stod(line.substr(space + 1));
  }
  return out;
}

struct MetricsServer : test::ServerFixture {
  void configure(service::ServiceOptions& o) override { o.metrics_listen = "127.0.0.1:0"; }
  std::map<std::string, double> scrape() {
    const std::string response = http_get_metrics(server->metrics_port());
    EXPECT_NE(response.find("200 OK"), std::string::npos) << response.substr(0, 200);
    return parse_samples(response);
  }
};

TEST_F(MetricsServer, CountersMoveWithTheSession) {
  ASSERT_GT(server->metrics_port(), 0);
  auto m0 = scrape();
  EXPECT_EQ(m0["dynremesh_sessions"], 0.0);
  EXPECT_EQ(m0["dynremesh_iterations_total"], 0.0);

  RemeshClient c = make_client();
  const auto created = c.create_session(bytes, params_rel(1.3, 10));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  // The keyframe first: an edit that reaches the server before the attach does is not answered
  // by it, and would leave the count one short.
  read_until(*stream, r, [](const v1::Frame& f) { return f.kind() == v1::Frame::KIND_KEYFRAME; });
  const auto step = c.step(3);
  read_until(*stream, r, [&](const v1::Frame& f) { return settled(f, step.seq()); });
  v1::Targets t;
  t.set_target_edge_rel(1.4);
  const auto targets = c.set_targets(t);
  read_until(*stream, r, [&](const v1::Frame& f) { return f.last_applied_seq() >= targets.seq(); });

  auto m1 = scrape();
  EXPECT_EQ(m1["dynremesh_sessions"], 1.0);
  EXPECT_EQ(m1["dynremesh_iterations_total"], 3.0);
  EXPECT_EQ(m1["dynremesh_frames_total{kind=\"keyframe\"}"], 1.0);
  EXPECT_GT(m1["dynremesh_frame_bytes_total{kind=\"keyframe\"}"], 10000.0);
  EXPECT_GE(m1["dynremesh_frames_total{kind=\"delta\"}"], 2.0);
  EXPECT_GT(m1["dynremesh_frame_bytes_total{kind=\"delta\"}"], 0.0);
  // Both edits were answered by a frame carrying their seq.
  EXPECT_EQ(m1["dynremesh_edit_to_frame_seconds_count"], 2.0);
  EXPECT_GT(m1["dynremesh_edit_to_frame_seconds_sum"], 0.0);
  EXPECT_EQ(m1["dynremesh_edit_to_frame_seconds_bucket{le=\"+Inf\"}"], 2.0);
  EXPECT_GE(m1["dynremesh_checkpoint_writes_total{result=\"ok\"}"], 0.0);

  const auto more = c.step(2);
  read_until(*stream, r, [&](const v1::Frame& f) { return settled(f, more.seq()); });
  auto m2 = scrape();
  EXPECT_EQ(m2["dynremesh_iterations_total"], 5.0);
  EXPECT_GT(m2["dynremesh_frame_bytes_total{kind=\"delta\"}"],
            m1["dynremesh_frame_bytes_total{kind=\"delta\"}"]);
  EXPECT_EQ(m2["dynremesh_edit_to_frame_seconds_count"], 3.0);

  c.close();
  for (int i = 0; i < 200 && server->service().num_sessions() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(scrape()["dynremesh_sessions"], 0.0);
}

}  // namespace
}  // namespace dynremesh
#endif
