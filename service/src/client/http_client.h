// The clients' side of the HTTP API: a connection to the daemon from a URL, the bearer token from
// PDSFEM_TOKEN or a file, and replies as values (status, JSON body), with the daemon's error
// message when it refused a request.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pdsfem/status.h"

namespace httplib {
class Client;
}

namespace pdsfem::service {

struct Reply {
  int status = 0;
  nlohmann::json body;  // null when the body is not JSON
  std::string text;
};

class ApiClient {
 public:
  // `server`: "http://HOST:PORT". The token comes from `token_file`, else PDSFEM_TOKEN.
  static Result<ApiClient> connect(const std::string& server, const std::string& token_file);
  ApiClient(ApiClient&&) noexcept;
  ~ApiClient();

  Result<Reply> get(const std::string& path);
  Result<Reply> post(const std::string& path, const std::string& body, const std::string& idempotency_key = {});
  const std::string& server() const { return server_; }

 private:
  ApiClient() = default;
  Result<Reply> finish(const std::string& what, void* result);
  std::unique_ptr<httplib::Client> client_;
  std::string server_;
};

// "message (field)" from an error reply, for people.
std::string error_text(const Reply& reply);
// Prints a failed request or reply to stderr and returns the exit status (2 for 4xx, else 1).
int report_failure(const Result<Reply>& reply);
// Percent-encoding of a query parameter value.
std::string url_encode(const std::string& value);

}  // namespace pdsfem::service
