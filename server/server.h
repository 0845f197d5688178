#pragma once
// A running dynremesh server: the Remesh service plus grpc.health.v1 and server reflection,
// listening on one address. Used by dynremesh-server and by the tests (in-process, port 0).
#include <memory>
#include <string>

#include "server/metrics.h"
#include "server/service.h"

namespace grpc {
class Server;
}

namespace dynremesh::service {

class Server {
 public:
  // Listens on `address` ("127.0.0.1:0" picks a free port). Throws std::runtime_error when the
  // address cannot be bound.
  Server(const std::string& address, const ServiceOptions& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const { return port_; }
  // "host:port" with the bound port.
  std::string address() const { return address_; }
  RemeshService& service() { return *service_; }
  // The metrics endpoint's port (0: no endpoint).
  int metrics_port() const { return metrics_ ? metrics_->port() : 0; }
  void wait();
  // Graceful shutdown: lets running iterations finish, sends every subscriber a final frame and
  // ends its stream (UNAVAILABLE), stops accepting calls (open ones are cancelled after
  // `grace_seconds`), checkpoints every session and stops the workers.
  void shutdown(double grace_seconds = 1.0);

 private:
  std::unique_ptr<RemeshService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsEndpoint> metrics_;
  int port_ = 0;
  std::string address_;
  bool shut_down_ = false;
};

}  // namespace dynremesh::service
