// The HTTP API (see http_api.h). Handlers are short: parse and check the request, call the store,
// shape the JSON. Query parameters are checked here; filters go through result_filter.cpp.
#include "http/http_api.h"

#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "http/bearer_token.h"
#include "http/http_server.h"
#include "http/job_artifacts.h"
#include "http/origin_check.h"
#include "http/request_text.h"
#include "http/results_table.h"
#include "http/web_assets.h"
#include "pdsfem/version.h"
#include "store/job_key.h"
#include "store/result_filter.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;
using Handler = httplib::Server::Handler;

constexpr std::int64_t kMaxId = 999999999999999999;  // 18 digits, as the routes match

void send_json(httplib::Response& res, int status, const json& body);

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  // User text is checked before it reaches a body; `replace` makes a miss a U+FFFD, never a throw.
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

}  // namespace

// A failure nobody foresaw: logged with an id that the client also gets, never more than that.
void send_internal_error(httplib::Response& res, const std::string& what) {
  static std::atomic<std::int64_t> next_id{1};
  std::int64_t id = next_id++;
  std::fprintf(stderr, "pdsfem serve: internal error %lld: %s\n", static_cast<long long>(id),
               printable(what, 500).c_str());
  res.headers.clear();
  res.set_header("Connection", "close");
  send_error(res, 500, "internal", "internal error " + std::to_string(id) + " (the daemon's log has the details)");
}

namespace {

// The exception boundary: a handler's failure becomes a 500 with the error body.
Handler guarded(Handler handler) {
  return [handler](const httplib::Request& req, httplib::Response& res) {
    try {
      handler(req, res);
    } catch (const std::exception& e) {
      send_internal_error(res, e.what());
    } catch (...) {
      send_internal_error(res, "unknown exception");
    }
  };
}

// The status of a store failure: the database could not be read or written.
void send_store_error(httplib::Response& res, const Status& s) {
  send_error(res, 500, s.code() == ErrorCode::kCorrupt ? "database_damaged" : "storage", printable(s.message(), 500));
}

std::int64_t path_id(const httplib::Request& req) { return parse_decimal(req.matches[1].str(), 0, kMaxId).value_or(0); }

// An integer query parameter within [min, max] (decimal digits only), or the default when absent.
bool int_param(const httplib::Request& req, httplib::Response& res, const char* name, std::int64_t min,
               std::int64_t max, std::int64_t& out) {
  if (!req.has_param(name)) return true;
  std::optional<std::int64_t> n = parse_decimal(req.get_param_value(name), min, max);
  if (!n) {
    send_error(res, 400, "bad_parameter",
               std::string(name) + " must be a decimal integer from " + std::to_string(min) + " to " +
                   std::to_string(max) + ", got '" + printable(req.get_param_value(name), 40) + "'",
               name);
    return false;
  }
  out = *n;
  return true;
}

// Checks the query parameters against those the route takes: each known, given once, valid UTF-8
// without control characters. Sends the 400 and returns false otherwise.
bool check_params(const httplib::Request& req, httplib::Response& res, const std::vector<std::string>& allowed) {
  // httplib folds repeated identical name=value pairs into one, so duplicates are counted in the
  // raw query string.
  std::size_t q = req.target.find('?');
  if (q != std::string::npos) {
    std::set<std::string> names;
    std::string query = req.target.substr(q + 1);
    for (std::size_t at = 0; at <= query.size();) {
      std::size_t amp = query.find('&', at);
      std::string pair = query.substr(at, amp == std::string::npos ? std::string::npos : amp - at);
      std::string name = httplib::detail::decode_url(pair.substr(0, pair.find('=')), true);
      if (!pair.empty() && !names.insert(name).second) {
        std::string shown = printable(name, 60);
        send_error(res, 400, "duplicate_parameter", "query parameter '" + shown + "' is given more than once", shown);
        return false;
      }
      if (amp == std::string::npos) break;
      at = amp + 1;
    }
  }
  std::set<std::string> seen;
  for (const auto& [name, value] : req.params) {
    std::string shown = printable(name, 60);
    bool known = false;
    for (const std::string& a : allowed) known = known || a == name;
    if (!known) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      send_error(res, 400, "unknown_parameter",
                 "unknown query parameter '" + shown + "' (this request takes " + (list.empty() ? "none" : list) + ")",
                 shown);
      return false;
    }
    if (!seen.insert(name).second) {
      send_error(res, 400, "duplicate_parameter", "query parameter '" + name + "' is given more than once", name);
      return false;
    }
    if (!valid_utf8(value) || has_control(value)) {
      send_error(res, 400, "bad_parameter",
                 "query parameter '" + name + "' must be UTF-8 text without control characters, got '" +
                     printable(value, 60) + "'",
                 name);
      return false;
    }
  }
  return true;
}

// The job filter from ?filter=, ?state= and ?campaign=.
std::optional<Filter> job_filter(const httplib::Request& req, httplib::Response& res) {
  Result<Filter> f = parse_filter(req.has_param("filter") ? req.get_param_value("filter") : "");
  if (!f) {
    send_error(res, 400, "bad_filter", printable(f.status().message(), 2000), "filter");
    return std::nullopt;
  }
  if (req.has_param("state")) {
    std::string state = req.get_param_value("state");
    if (!is_job_state(state)) {
      send_error(res, 400, "bad_parameter", "unknown job state '" + printable(state, 40) + "'", "state");
      return std::nullopt;
    }
    add_condition(*f, "j.state = ?", {state});
  }
  std::int64_t campaign = 0;
  if (!int_param(req, res, "campaign", 1, kMaxId, campaign)) return std::nullopt;
  if (campaign) add_condition(*f, "j.id IN (SELECT job_id FROM campaign_jobs WHERE campaign_id = ?)", {campaign});
  return f.value();
}

}  // namespace

void send_error(httplib::Response& res, int status, const std::string& code, const std::string& message,
                const std::string& field) {
  json error = {{"code", code}, {"message", message}, {"field", field.empty() ? json(nullptr) : json(field)}};
  send_json(res, status, {{"error", error}});
}

HttpApi::HttpApi(JobStore& store, const ExecutorCounters& counters, ApiConfig config)
    : store_(store), counters_(counters), config_(std::move(config)), started_at_(now_seconds()) {}

void HttpApi::install(httplib::Server& server) {
  // A route: its method, pattern and handler, and the query parameters it takes (any other is 400).
  struct Route {
    const char* method;
    const char* pattern;
    void (HttpApi::*handler)(const Request&, Response&);
    std::vector<std::string> params;
  };
  const std::vector<std::string> job_query = {"campaign", "state", "filter", "limit", "after"};
  const std::vector<std::string> result_query = {"campaign", "state", "filter", "limit", "format"};
  const Route routes[] = {
      {"GET", "/health", &HttpApi::health, {}},
      {"GET", "/api/v1/health", &HttpApi::health, {}},
      {"GET", "/metrics", &HttpApi::metrics, {}},
      {"POST", "/api/v1/campaigns", &HttpApi::submit_campaign, {"dry_run"}},
      {"GET", "/api/v1/events", &HttpApi::watch_events, {"since", "wait"}},
      {"GET", "/api/v1/campaigns", &HttpApi::list_campaigns, {"limit", "offset"}},
      {"GET", R"(/api/v1/campaigns/(\d{1,18}))", &HttpApi::get_campaign, {}},
      {"POST", R"(/api/v1/campaigns/(\d{1,18})/cancel)", &HttpApi::cancel_campaign, {}},
      {"GET", "/api/v1/jobs", &HttpApi::list_jobs, job_query},
      {"GET", R"(/api/v1/jobs/(\d{1,18}))", &HttpApi::get_job, {}},
      {"POST", R"(/api/v1/jobs/(\d{1,18})/cancel)", &HttpApi::cancel_job, {}},
      {"GET", R"(/api/v1/jobs/(\d{1,18})/artifacts)", &HttpApi::list_artifacts, {}},
      {"GET", R"(/api/v1/jobs/(\d{1,18})/artifacts/(.+))", &HttpApi::get_artifact, {}},
      {"GET", "/api/v1/results", &HttpApi::query_results, result_query},
  };
  server.set_payload_max_length(config_.limits.max_body_bytes);
  server.set_pre_routing_handler([this](const Request& req, Response& res) {
    try {
      // The path as decoded: UTF-8 without control characters, or the request is malformed.
      if (!valid_utf8(req.path) || has_control(req.path)) {
        send_error(res, 400, "bad_path",
                   "the path must be UTF-8 without control characters: " + printable(req.path, 120));
        return httplib::Server::HandlerResponse::Handled;
      }
      for (const auto& [name, value] : req.headers) {
        if (has_control(name) || has_control(value)) {
          send_error(res, 400, "bad_header", "header '" + printable(name, 60) + "' holds a control character",
                     printable(name, 60));
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      // Pages of other sites must not drive the daemon through a browser (origin_check.h).
      std::string host = req.get_header_value("Host");
      if (!same_origin(req.get_header_value("Origin"), host)) {
        send_error(res, 403, "cross_origin",
                   "a page of another origin (" + printable(req.get_header_value("Origin"), 100) +
                       ") may not call this daemon",
                   "Origin");
        return httplib::Server::HandlerResponse::Handled;
      }
      if (config_.token.empty() && !is_loopback_host(host) && req.path != "/health") {
        send_error(res, 403, "not_loopback",
                   "this daemon has no token, so it answers requests to localhost or 127.0.0.1 only, not to '" +
                       printable(host, 100) + "'",
                   "Host");
        return httplib::Server::HandlerResponse::Handled;
      }
      // /health stays open so that a supervisor can probe without the token; it reveals nothing.
      // So do the dashboard's static files: they hold no data, and a browser cannot send the token
      // when it navigates; the page asks for it and sends it with every API call.
      if (config_.token.empty() || req.path == "/health" || req.path == "/api/v1/health" ||
          is_web_asset_path(req.path)) {
        return httplib::Server::HandlerResponse::Unhandled;
      }
      if (bearer_matches(req.get_header_value("Authorization"), config_.token)) {
        return httplib::Server::HandlerResponse::Unhandled;
      }
      res.set_header("WWW-Authenticate", "Bearer");
      send_error(res, 401, "unauthorized", "this daemon needs 'Authorization: Bearer <token>'");
    } catch (const std::exception& e) {
      send_internal_error(res, e.what());
    }
    return httplib::Server::HandlerResponse::Handled;
  });
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
    try {
      if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
      if (res.status == 413) {
        send_error(res, 413, "body_too_large", "the request body is larger than the daemon accepts");
      } else if (res.status == 404) {
        send_error(res, 404, "not_found", "no such resource: " + printable(req.method, 20) + " " + printable(req.path));
      } else if (res.status == 400) {
        send_error(res, 400, "bad_request", "the request is not well-formed HTTP/1.1");
      } else {
        send_error(res, res.status, "http_error", "the request could not be served");
      }
    } catch (const std::exception& e) {
      send_internal_error(res, e.what());
    }
    return httplib::Server::HandlerResponse::Handled;
  }));
  server.set_exception_handler([](const Request&, Response& res, std::exception_ptr ep) {
    std::string what = "unknown exception";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_internal_error(res, what);
  });
  server.set_logger([this](const Request&, const Response& res) { count_response(res.status); });

  std::map<std::string, std::set<std::string>> methods;  // pattern -> the methods it serves
  for (const Route& r : routes) {
    methods[r.pattern].insert(r.method);
    Handler h = guarded([this, handler = r.handler, params = r.params](const Request& req, Response& res) {
      if (!check_params(req, res, params)) return;
      (this->*handler)(req, res);
    });
    if (std::string(r.method) == "GET")
      server.Get(r.pattern, h);
    else
      server.Post(r.pattern, h);
  }
  install_web_assets(server);
  methods["/"].insert("GET");
  methods[kWebAssetPattern].insert("GET");
  // A known path asked with another method: 405 with the methods it takes.
  for (const auto& [pattern, allowed] : methods) {
    std::string allow;
    for (const std::string& m : allowed) allow += (allow.empty() ? "" : ", ") + m + (m == "GET" ? ", HEAD" : "");
    Handler h = guarded([allow](const Request& req, Response& res) {
      res.set_header("Allow", allow);
      send_error(res, 405, "method_not_allowed", printable(req.method, 20) + " is not allowed here; use " + allow);
    });
    if (!allowed.count("GET")) server.Get(pattern, h);
    if (!allowed.count("POST")) server.Post(pattern, h);
    server.Put(pattern, h);
    server.Patch(pattern, h);
    server.Delete(pattern, h);
    server.Options(pattern, h);
  }
}

void HttpApi::submit_campaign(const Request& req, Response& res) {
  if (json_depth(req.body, config_.limits.max_json_depth) > config_.limits.max_json_depth) {
    return send_error(res, 400, "too_deep",
                      "the JSON nests deeper than " + std::to_string(config_.limits.max_json_depth) + " levels");
  }
  json doc = json::parse(req.body, nullptr, false);
  if (doc.is_discarded()) return send_error(res, 400, "malformed_json", "the body is not valid JSON");
  if (req.get_header_value_count("Idempotency-Key") > 1)
    return send_error(res, 400, "bad_header", "Idempotency-Key is given more than once", "Idempotency-Key");
  std::string key = req.get_header_value("Idempotency-Key");
  bool visible = true;
  for (char c : key) visible = visible && c > 0x20 && c < 0x7f;
  if (key.size() > 200 || !visible)
    return send_error(res, 400, "bad_header", "Idempotency-Key must be 1 to 200 visible ASCII characters",
                      "Idempotency-Key");
  std::string dry_run = req.has_param("dry_run") ? req.get_param_value("dry_run") : "false";
  if (dry_run != "true" && dry_run != "false")
    return send_error(res, 400, "bad_parameter", "dry_run must be true or false", "dry_run");
  Result<ExpandedCampaign> campaign = expand_campaign(doc, config_.campaign);
  if (!campaign) {
    const Status& e = campaign.status();
    return send_error(res, 422, "invalid_campaign", printable(e.message(), 2000),
                      e.field().empty() ? "/" : printable(e.field(), 400));
  }
  if (dry_run == "true") {
    // What a submission would queue, nothing stored: as JobStore::submit would, a point whose job
    // ended canceled or failed runs again (resubmission_runs_again); any other existing job is reused.
    std::vector<std::string> keys;
    for (const ExpandedJob& j : campaign->jobs) keys.push_back(j.key);
    Result<std::map<std::string, JobStore::KnownJob>> known = store_.jobs_by_key(keys);
    if (!known) return send_store_error(res, known.status());
    json jobs = json::array();
    std::int64_t reused = 0;
    for (const ExpandedJob& j : campaign->jobs) {
      auto it = known->find(j.key);
      bool exists = it != known->end();
      const std::string state = exists ? it->second.state : "";
      bool again = exists && resubmission_runs_again(state);
      reused += exists && !again;
      jobs.push_back({{"key", j.key},
                      {"group", j.group},
                      {"parameters", j.parameters},
                      {"existing_job", exists ? json(it->second.id) : json(nullptr)},
                      {"existing_state", exists ? json(state) : json(nullptr)},
                      {"runs_again", again}});
    }
    return send_json(res, 200,
                     {{"dry_run", true},
                      {"name", campaign->name},
                      {"points", campaign->points},
                      {"jobs", jobs},
                      {"jobs_new", static_cast<std::int64_t>(jobs.size()) - reused},
                      {"jobs_reused", reused}});
  }
  // The replay check compares the parsed document, so whitespace or key order is no conflict.
  SubmitRequest request;
  request.name = campaign->name;
  request.document = req.body;
  request.idempotency_key = key;
  request.request_hash = sha256_hex(doc.dump(-1, ' ', false, json::error_handler_t::replace));
  request.raw_hash = sha256_hex(req.body);
  request.max_attempts = config_.max_attempts;
  Result<SubmitOutcome> out = store_.submit(request, campaign->jobs);
  if (!out) return send_store_error(res, out.status());
  if (out->conflict) {
    return send_error(
        res, 409, "idempotency_conflict",
        "this Idempotency-Key was used for a different campaign (" + std::to_string(out->campaign_id) + ")",
        "Idempotency-Key");
  }
  Result<std::optional<json>> summary = store_.campaign(out->campaign_id);
  if (!summary) return send_store_error(res, summary.status());
  send_json(res, out->created ? 201 : 200,
            {{"campaign", summary->value_or(json(nullptr))},
             {"jobs_new", out->jobs_new},
             {"jobs_reused", out->jobs_reused},
             {"replayed", !out->created}});
}

void HttpApi::list_campaigns(const Request& req, Response& res) {
  std::int64_t limit = 100, offset = 0;
  if (!int_param(req, res, "limit", 1, config_.limits.max_page, limit)) return;
  if (!int_param(req, res, "offset", 0, INT32_MAX, offset)) return;
  Result<json> list = store_.list_campaigns(static_cast<int>(limit), static_cast<int>(offset));
  if (!list) return send_store_error(res, list.status());
  send_json(res, 200, list.value());
}

void HttpApi::get_campaign(const Request& req, Response& res) {
  Result<std::optional<json>> c = store_.campaign(path_id(req));
  if (!c) return send_store_error(res, c.status());
  if (!c.value()) return send_error(res, 404, "not_found", "no campaign " + req.matches[1].str());
  send_json(res, 200, **c);
}

void HttpApi::cancel_campaign(const Request& req, Response& res) {
  Result<std::optional<json>> c = store_.cancel_campaign(path_id(req));
  if (!c) return send_store_error(res, c.status());
  if (!c.value()) return send_error(res, 404, "not_found", "no campaign " + req.matches[1].str());
  send_json(res, 200, **c);
}

void HttpApi::list_jobs(const Request& req, Response& res) {
  std::int64_t limit = 100, after = 0;
  if (!int_param(req, res, "limit", 1, config_.limits.max_page, limit)) return;
  if (!int_param(req, res, "after", 0, kMaxId, after)) return;
  std::optional<Filter> filter = job_filter(req, res);
  if (!filter) return;
  Result<json> jobs = store_.list_jobs(*filter, after, static_cast<int>(limit));
  if (!jobs) return send_store_error(res, jobs.status());
  send_json(res, 200, jobs.value());
}

void HttpApi::get_job(const Request& req, Response& res) {
  Result<std::optional<json>> job = store_.job(path_id(req));
  if (!job) return send_store_error(res, job.status());
  if (!job.value()) return send_error(res, 404, "not_found", "no job " + req.matches[1].str());
  json out = std::move(**job);
  Result<std::optional<std::string>> folder = store_.artifact_folder(path_id(req));
  json artifacts = json::array();
  if (folder && folder.value()) {
    for (const Artifact& a : service::list_artifacts(config_.data_dir, **folder))
      artifacts.push_back({{"name", a.name}, {"size", a.size}});
  }
  out["artifacts"] = artifacts;
  send_json(res, 200, out);
}

void HttpApi::cancel_job(const Request& req, Response& res) {
  Result<CancelOutcome> c = store_.cancel_job(path_id(req));
  if (!c) return send_store_error(res, c.status());
  if (!c->found) return send_error(res, 404, "not_found", "no job " + req.matches[1].str());
  send_json(res, 200, {{"id", path_id(req)}, {"state", c->state}});
}

void HttpApi::list_artifacts(const Request& req, Response& res) {
  Result<std::optional<json>> job = store_.job(path_id(req));
  if (!job) return send_store_error(res, job.status());
  if (!job.value()) return send_error(res, 404, "not_found", "no job " + req.matches[1].str());
  Result<std::optional<std::string>> folder = store_.artifact_folder(path_id(req));
  if (!folder) return send_store_error(res, folder.status());
  json list = json::array();
  if (folder.value()) {
    for (const Artifact& a : service::list_artifacts(config_.data_dir, **folder)) {
      list.push_back({{"name", a.name},
                      {"size", a.size},
                      {"content_type", a.content_type},
                      {"url", "/api/v1/jobs/" + req.matches[1].str() + "/artifacts/" + a.name}});
    }
  }
  send_json(res, 200, {{"job", path_id(req)}, {"artifacts", list}});
}

void HttpApi::get_artifact(const Request& req, Response& res) {
  Result<std::optional<std::string>> folder = store_.artifact_folder(path_id(req));
  if (!folder) return send_store_error(res, folder.status());
  std::string name = req.matches[2].str();
  std::optional<Artifact> a = folder.value() ? find_artifact(config_.data_dir, **folder, name) : std::nullopt;
  std::optional<ArtifactFile> file = a ? open_artifact(config_.data_dir, **folder, *a) : std::nullopt;
  if (!file) {
    return send_error(res, 404, "not_found",
                      "job " + req.matches[1].str() + " has no artifact named '" + printable(name, 100) +
                          "' (GET .../artifacts lists them)",
                      "name");
  }
  // One byte range (RFC 9110 14.2); a Range this server does not take is ignored: the whole file.
  std::uint64_t size = file->size, first = 0, count = size;
  std::string range = req.get_header_value(kRangeHeader);
  ByteRange r = parse_byte_range(range, size);
  if (r.kind == ByteRange::kUnsatisfiable) {
    res.set_header("Content-Range", "bytes */" + std::to_string(size));
    return send_error(res, 416, "range_not_satisfiable",
                      "the range is outside the artifact's " + std::to_string(size) + " bytes", "Range");
  }
  res.set_header("Accept-Ranges", "bytes");
  if (r.kind == ByteRange::kRange) {
    first = r.first;
    count = r.last - r.first + 1;
    res.status = 206;
    res.set_header("Content-Range",
                   "bytes " + std::to_string(r.first) + "-" + std::to_string(r.last) + "/" + std::to_string(size));
  } else {
    res.status = 200;
  }
  auto fd = std::make_shared<ArtifactFile>(std::move(*file));
  if (count == 0) {
    res.set_content("", a->content_type.c_str());
    return;
  }
  res.set_content_provider(static_cast<std::size_t>(count), a->content_type.c_str(),
                           [fd, first](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             char buffer[64 * 1024];
                             ssize_t n = fd->read_at(buffer, std::min(length, sizeof buffer), first + offset);
                             if (n <= 0) return false;
                             sink.write(buffer, static_cast<std::size_t>(n));
                             return true;
                           });
}

void HttpApi::query_results(const Request& req, Response& res) {
  std::int64_t limit = 10000;
  if (!int_param(req, res, "limit", 1, 100000, limit)) return;
  std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
  if (format != "json" && format != "csv") {
    return send_error(res, 400, "bad_parameter", "format must be json or csv", "format");
  }
  std::optional<Filter> filter = job_filter(req, res);
  if (!filter) return;
  Result<std::vector<json>> rows = store_.results(*filter, static_cast<int>(limit));
  if (!rows) return send_store_error(res, rows.status());
  if (format == "csv") {
    res.status = 200;
    res.set_content(results_csv(rows.value()), "text/csv");
    return;
  }
  send_json(res, 200, {{"results", rows.value()}, {"count", rows->size()}});
}

void HttpApi::stop_watches() { store_.changes().close(); }

// A watch: held until the store commits anything after generation `since` (or `wait` seconds pass),
// then the campaigns' summaries. A client passes back the generation it got, so no change is missed
// between two watches; since=0 answers at once.
void HttpApi::watch_events(const Request& req, Response& res) {
  std::int64_t since = 0, wait = 20;
  if (!int_param(req, res, "since", 0, INT64_MAX, since)) return;
  if (!int_param(req, res, "wait", 0, 50, wait)) return;
  std::int64_t generation = store_.changes().wait(since, static_cast<double>(wait));
  Result<json> list = store_.list_campaigns(100, 0);  // the newest 100, as GET /campaigns
  if (!list) return send_store_error(res, list.status());
  res.set_header("Cache-Control", "no-store");
  send_json(res, 200,
            {{"generation", generation},
             {"changed", generation != since},
             {"campaigns", (*list)["campaigns"]},
             {"running", counters_.running.load()}});
}

void HttpApi::health(const Request&, Response& res) {
  Status db = store_.probe();
  if (!db) return send_error(res, 503, "unhealthy", "the database does not answer: " + printable(db.to_string(), 500));
  send_json(res, 200,
            {{"status", "ok"},
             {"engine_version", engine_version()},
             {"uptime_seconds", now_seconds() - started_at_},
             {"running", counters_.running.load()}});
}

void HttpApi::count_response(int status) {
  std::lock_guard lock(metrics_mutex_);
  responses_[status]++;
}

void HttpApi::metrics(const Request&, Response& res) {
  Result<json> counts = store_.state_counts();
  if (!counts) return send_store_error(res, counts.status());
  std::ostringstream out;
  out << "# HELP pdsfem_jobs Jobs by state.\n# TYPE pdsfem_jobs gauge\n";
  for (const auto& [state, n] : (*counts)["jobs"].items())
    out << "pdsfem_jobs{state=\"" << state << "\"} " << n << "\n";
  out << "# HELP pdsfem_campaigns Campaigns submitted.\n# TYPE pdsfem_campaigns gauge\npdsfem_campaigns "
      << (*counts)["campaigns"] << "\n";
  out << "# HELP pdsfem_results Results recorded.\n# TYPE pdsfem_results gauge\npdsfem_results " << (*counts)["results"]
      << "\n";
  out << "# HELP pdsfem_pictures_pending Finished runs whose pictures are not drawn yet.\n"
         "# TYPE pdsfem_pictures_pending gauge\npdsfem_pictures_pending "
      << (*counts)["pictures_pending"] << "\n";
  out << "# HELP pdsfem_runs_running Engine runs now running.\n# TYPE pdsfem_runs_running gauge\npdsfem_runs_running "
      << counters_.running.load() << "\n";
  out << "# HELP pdsfem_attempts_total Attempts this daemon started or ended, by outcome.\n"
         "# TYPE pdsfem_attempts_total counter\n";
  out << "pdsfem_attempts_total{outcome=\"started\"} " << counters_.started.load() << "\n";
  out << "pdsfem_attempts_total{outcome=\"resumed\"} " << counters_.resumed.load() << "\n";
  out << "pdsfem_attempts_total{outcome=\"succeeded\"} " << counters_.succeeded.load() << "\n";
  out << "pdsfem_attempts_total{outcome=\"failed\"} " << counters_.failed.load() << "\n";
  out << "pdsfem_attempts_total{outcome=\"canceled\"} " << counters_.canceled.load() << "\n";
  out << "# HELP pdsfem_http_responses_total HTTP responses by status code.\n# TYPE pdsfem_http_responses_total "
         "counter\n";
  {
    std::lock_guard lock(metrics_mutex_);
    for (const auto& [code, n] : responses_)
      out << "pdsfem_http_responses_total{code=\"" << code << "\"} " << n << "\n";
  }
  out << "# HELP pdsfem_uptime_seconds Seconds since the daemon started.\n# TYPE pdsfem_uptime_seconds gauge\n"
      << "pdsfem_uptime_seconds " << now_seconds() - started_at_ << "\n";
  res.status = 200;
  res.set_content(out.str(), "text/plain; version=0.0.4");
}

}  // namespace pdsfem::service
