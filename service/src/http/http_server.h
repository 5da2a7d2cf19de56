// The daemon's HTTP server: cpp-httplib's router and handlers behind a connection layer of our
// own, because the packaged cpp-httplib (0.11, a compiled library) fixes its listen backlog at 5,
// sets SO_REUSEPORT, bounds each read but not a whole request, disables TCP_NODELAY, takes chunked
// bodies of any size and lets an exception from its error path end the process.
//
// The layer (DaemonServer::process_and_close_socket) reads each request itself, head and body,
// under one deadline from its first byte, checks it strictly (request line, header names and
// values: no NUL or other control characters, no folded lines, one Content-Length or chunked
// framing, bodies within the limit also when chunked), answers malformed ones with a JSON error,
// and hands the checked request to httplib from memory. Responses are buffered and sent with
// TCP_NODELAY in one write where they fit. Connections are admitted up to a total and a per-client
// cap (503 past them), each on its own thread from a pool that grows to the cap. Anything thrown
// while serving becomes a logged 500, never an abort.
#pragma once

#include <httplib.h>

#include <cstddef>
#include <map>
#include <mutex>
#include <string>

namespace pdsfem::service {

struct ConnectionLimits {
  int backlog = 1024;                  // the listen queue: holds a burst while threads start
  int max_connections = 1024;          // open at once, all clients
  int max_per_client = 512;            // open at once from one address
  double request_deadline = 30;        // s from a request's first byte to its last
  double keep_alive_seconds = 5;       // idle wait for the next request on a connection
  int keep_alive_requests = 1000;      // requests per connection
  std::size_t max_head_bytes = 16384;  // request line and headers
  int max_headers = 100;
  std::size_t max_body_bytes = 4 << 20;  // decoded body, Content-Length or chunked
  double write_timeout = 30;             // s a response may wait for the client to read
};

// The header that carries a request's Range to the handlers: httplib would otherwise apply its own
// range logic (which answers unsatisfiable ranges with 206); the artifact handler does it instead.
inline constexpr const char* kRangeHeader = "X-Pdsfem-Range";

class DaemonServer : public httplib::Server {
 public:
  explicit DaemonServer(ConnectionLimits limits);
  // Binds without SO_REUSEPORT and listens with the configured backlog; on failure `error` says why.
  bool bind(const std::string& host, int port, std::string& error);
  bool stopping() const { return svr_sock_ == INVALID_SOCKET; }
  const ConnectionLimits& limits() const { return limits_; }

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool admit(const std::string& client);
  void release(const std::string& client);

  ConnectionLimits limits_;
  std::mutex mutex_;
  int open_ = 0;
  std::map<std::string, int> per_client_;
};

}  // namespace pdsfem::service
