#include "server/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dynremesh::service {

namespace {

std::string read_pem(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  if (in) s << in.rdbuf();
  if (!in || s.str().empty())
    throw std::runtime_error(std::string(what) + " " + path + ": cannot read");
  return s.str();
}

// TLS from the certificate and key files, or plaintext when neither is given.
std::shared_ptr<grpc::ServerCredentials> credentials(const ServiceOptions& o) {
  if (o.tls_cert_file.empty() && o.tls_key_file.empty()) return grpc::InsecureServerCredentials();
  if (o.tls_cert_file.empty() || o.tls_key_file.empty())
    throw std::runtime_error("TLS needs both --tls-cert and --tls-key");
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back(
      {read_pem(o.tls_key_file, "--tls-key"), read_pem(o.tls_cert_file, "--tls-cert")});
  return grpc::SslServerCredentials(ssl);
}

}  // namespace

Server::Server(const std::string& address, const ServiceOptions& options)
    : service_(std::make_unique<RemeshService>(options)) {
  std::shared_ptr<grpc::ServerCredentials> creds;
  try {
    creds = credentials(options);
  } catch (...) {
    service_->stop();
    throw;
  }
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(address, creds, &port_);
  builder.RegisterService(service_.get());
  // Uploads come in chunks; a chunk may be up to 16 MB.
  builder.SetMaxReceiveMessageSize(16 << 20);
  builder.SetMaxSendMessageSize(256 << 20);
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) {
    service_->stop();
    throw std::runtime_error("cannot listen on " + address);
  }
  const auto colon = address.rfind(':');
  address_ = address.substr(0, colon) + ":" + std::to_string(port_);
  if (!options.metrics_listen.empty()) {
    try {
      metrics_ =
          std::make_unique<MetricsEndpoint>(options.metrics_listen, service_->metrics().registry());
    } catch (...) {
      server_->Shutdown();
      service_->stop();
      throw;
    }
  }
  server_->GetHealthCheckService()->SetServingStatus(true);
}

Server::~Server() { shutdown(); }

void Server::wait() { server_->Wait(); }

void Server::shutdown(double grace_seconds) {
  if (shut_down_) return;
  shut_down_ = true;
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(grace_seconds * 1000));
  service_->drain(deadline);    // no new iterations; final frames; streams end with UNAVAILABLE
  server_->Shutdown(deadline);  // stop accepting; calls still open at the deadline are cancelled
  service_->checkpoint_all();   // after the last call, so every accepted edit is in it
  service_->stop();
  metrics_.reset();
}

}  // namespace dynremesh::service
