// TLS: a server with a self-signed certificate made at test time by the openssl CLI (skipped when
// openssl is absent); a client trusting it works, a plaintext client does not get through.
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/service_fixture.h"

namespace dynremesh {
namespace {

using client::RemeshClient;
using client::RpcError;
using test::params_rel;

int shell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TlsServer : test::ServerFixture {
  std::string dir, cert, key;
  void SetUp() override {
    if (shell("command -v openssl > /dev/null 2>&1") != 0) GTEST_SKIP() << "openssl not found";
    dir = (std::filesystem::path(::testing::TempDir()) /
           ("dynremesh_tls_" + std::to_string(::getpid())))
              .string();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    cert = dir + "/cert.pem";
    key = dir + "/key.pem";
    const std::string cmd =
        "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost"
        " -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " +
        key + " -out " + cert + " > " + dir + "/openssl.log 2>&1";
    ASSERT_EQ(shell(cmd), 0) << slurp(dir + "/openssl.log");
    test::ServerFixture::SetUp();
  }
  void TearDown() override {
    test::ServerFixture::TearDown();
    if (!dir.empty()) std::filesystem::remove_all(dir);
  }
  void configure(service::ServiceOptions& o) override {
    o.tls_cert_file = cert;
    o.tls_key_file = key;
  }
};

TEST_F(TlsServer, TrustingClientWorksAndPlaintextDoesNot) {
  RemeshClient c(RemeshClient::connect(server->address(), slurp(cert)));
  const auto created = c.create_session(bytes, params_rel(1.3, 3));
  EXPECT_EQ(created.num_faces(), 5000u);
  EXPECT_EQ(c.step(1).seq(), 1u);
  EXPECT_EQ(client::check_health(RemeshClient::connect(server->address(), slurp(cert))),
            grpc::health::v1::HealthCheckResponse::SERVING);

  RemeshClient plain(RemeshClient::connect(server->address()));
  try {
    plain.create_session(bytes, params_rel(1.3, 3));
    ADD_FAILURE() << "a plaintext client got through to a TLS server";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::UNAVAILABLE);
  }
  const std::string cli =
      std::string(DYNREMESH_CLIENT_CLI) + " health --server " + server->address() + " --tls-ca ";
  EXPECT_EQ(shell(cli + cert + " > /dev/null 2>&1"), 0);
  EXPECT_EQ(shell(cli + dir + "/missing.pem > /dev/null 2>&1"), 2);
}

TEST(TlsOptions, KeyWithoutCertificateIsRefused) {
  service::ServiceOptions o;
  o.tls_key_file = "/no/such/key.pem";
  try {
    service::Server s("127.0.0.1:0", o);
    ADD_FAILURE() << "a key without a certificate was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--tls-cert"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dynremesh
#endif
