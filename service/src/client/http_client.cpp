// The HTTP client (see http_client.h), on cpp-httplib's client, whose errors are values too.
#include "client/http_client.h"

#include <httplib.h>

#include <cstdio>

#include "http/bearer_token.h"

namespace pdsfem::service {

ApiClient::ApiClient(ApiClient&&) noexcept = default;
ApiClient::~ApiClient() = default;

Result<ApiClient> ApiClient::connect(const std::string& server, const std::string& token_file) {
  if (server.rfind("http://", 0) != 0) return Status::invalid("--server", "the server URL must start with http://");
  Result<std::string> token = load_token(token_file);
  if (!token) return token.status();
  ApiClient c;
  c.server_ = server;
  c.client_ = std::make_unique<httplib::Client>(server);
  c.client_->set_connection_timeout(5);
  c.client_->set_read_timeout(120);
  if (!token->empty()) c.client_->set_bearer_token_auth(token->c_str());
  return c;
}

Result<Reply> ApiClient::finish(const std::string& what, void* raw) {
  httplib::Result& result = *static_cast<httplib::Result*>(raw);
  if (!result) {
    return Status::io("cannot reach the daemon at " + server_ + " (" + httplib::to_string(result.error()) +
                      "); is `pdsfem serve` running?");
  }
  Reply reply{result->status, nlohmann::json::parse(result->body, nullptr, false), result->body};
  if (reply.body.is_discarded()) reply.body = nullptr;
  (void)what;
  return reply;
}

Result<Reply> ApiClient::get(const std::string& path) {
  httplib::Result r = client_->Get(path.c_str());
  return finish(path, &r);
}

Result<Reply> ApiClient::post(const std::string& path, const std::string& body, const std::string& idempotency_key) {
  httplib::Headers headers;
  if (!idempotency_key.empty()) headers.emplace("Idempotency-Key", idempotency_key);
  httplib::Result r = client_->Post(path.c_str(), headers, body, "application/json");
  return finish(path, &r);
}

std::string error_text(const Reply& reply) {
  if (reply.body.is_object() && reply.body.contains("error")) {
    const nlohmann::json& e = reply.body["error"];
    std::string text = e.value("message", "error");
    if (e.contains("field") && e["field"].is_string()) text += " (at " + e["field"].get<std::string>() + ")";
    return text;
  }
  return "HTTP " + std::to_string(reply.status);
}

int report_failure(const Result<Reply>& reply) {
  if (!reply) {
    std::fprintf(stderr, "error: %s\n", reply.status().message().c_str());
    return 1;
  }
  std::fprintf(stderr, "error: HTTP %d: %s\n", reply->status, error_text(reply.value()).c_str());
  return reply->status >= 400 && reply->status < 500 ? 2 : 1;
}

std::string url_encode(const std::string& value) {
  std::string out;
  char hex[4];
  for (unsigned char c : value) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      out += hex;
    }
  }
  return out;
}

}  // namespace pdsfem::service
