// The HTTP API (see http_api.h). Handlers are short: parse and check the request, call the store,
// shape the JSON. Query parameters are checked here; filters go through result_filter.cpp.
#include "http_api.h"

#include <fstream>
#include <memory>
#include <sstream>

#include "bearer_token.h"
#include "job_artifacts.h"
#include "job_key.h"
#include "pdsfem/version.h"
#include "result_filter.h"
#include "results_table.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;
using Handler = httplib::Server::Handler;

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

// The exception boundary: a handler's failure becomes a 500 with the error body.
Handler guarded(Handler handler) {
  return [handler](const httplib::Request& req, httplib::Response& res) {
    try {
      handler(req, res);
    } catch (const std::exception& e) {
      send_error(res, 500, "internal", std::string("internal error: ") + e.what());
    } catch (...) {
      send_error(res, 500, "internal", "internal error");
    }
  };
}

// The status of a store failure: the database could not be read or written.
void send_store_error(httplib::Response& res, const Status& s) { send_error(res, 500, "storage", s.to_string()); }

std::int64_t path_id(const httplib::Request& req) { return std::stoll(req.matches[1].str()); }

// An integer query parameter within [min, max], or the default when absent.
bool int_param(const httplib::Request& req, httplib::Response& res, const char* name, std::int64_t min,
               std::int64_t max, std::int64_t& out) {
  if (!req.has_param(name)) return true;
  std::string v = req.get_param_value(name);
  char* end = nullptr;
  long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < min || n > max) {
    send_error(res, 400, "bad_parameter",
               std::string(name) + " must be an integer from " + std::to_string(min) + " to " + std::to_string(max),
               name);
    return false;
  }
  out = n;
  return true;
}

// The job filter from ?filter=, ?state= and ?campaign=.
std::optional<Filter> job_filter(const httplib::Request& req, httplib::Response& res) {
  Result<Filter> f = parse_filter(req.has_param("filter") ? req.get_param_value("filter") : "");
  if (!f) {
    send_error(res, 400, "bad_filter", f.status().message(), "filter");
    return std::nullopt;
  }
  if (req.has_param("state")) {
    std::string state = req.get_param_value("state");
    if (!is_job_state(state)) {
      send_error(res, 400, "bad_parameter", "unknown job state '" + state + "'", "state");
      return std::nullopt;
    }
    add_condition(*f, "j.state = ?", {state});
  }
  std::int64_t campaign = 0;
  if (!int_param(req, res, "campaign", 1, INT64_MAX, campaign)) return std::nullopt;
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
  auto bind = [this](void (HttpApi::*method)(const Request&, Response&)) {
    return guarded([this, method](const Request& req, Response& res) { (this->*method)(req, res); });
  };
  server.set_payload_max_length(config_.limits.max_body_bytes);
  server.set_pre_routing_handler([this](const Request& req, Response& res) {
    // /health stays open so that a supervisor can probe without the token; it reveals nothing.
    if (config_.token.empty() || req.path == "/health" || req.path == "/api/v1/health") {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    if (bearer_matches(req.get_header_value("Authorization"), config_.token)) {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    send_error(res, 401, "unauthorized", "this daemon needs 'Authorization: Bearer <token>'");
    return httplib::Server::HandlerResponse::Handled;
  });
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    if (res.status == 413) {
      send_error(res, 413, "body_too_large", "the request body is larger than the daemon accepts");
    } else if (res.status == 404) {
      send_error(res, 404, "not_found", "no such resource: " + req.method + " " + req.path);
    } else {
      send_error(res, res.status, "http_error", "the request could not be served");
    }
    return httplib::Server::HandlerResponse::Handled;
  }));
  server.set_exception_handler(
      [](const Request&, Response& res, std::exception_ptr) { send_error(res, 500, "internal", "internal error"); });
  server.set_logger([this](const Request&, const Response& res) { count_response(res.status); });

  server.Get("/health", bind(&HttpApi::health));
  server.Get("/api/v1/health", bind(&HttpApi::health));
  server.Get("/metrics", bind(&HttpApi::metrics));
  server.Post("/api/v1/campaigns", bind(&HttpApi::submit_campaign));
  server.Get("/api/v1/campaigns", bind(&HttpApi::list_campaigns));
  server.Get(R"(/api/v1/campaigns/(\d{1,18}))", bind(&HttpApi::get_campaign));
  server.Post(R"(/api/v1/campaigns/(\d{1,18})/cancel)", bind(&HttpApi::cancel_campaign));
  server.Get("/api/v1/jobs", bind(&HttpApi::list_jobs));
  server.Get(R"(/api/v1/jobs/(\d{1,18}))", bind(&HttpApi::get_job));
  server.Post(R"(/api/v1/jobs/(\d{1,18})/cancel)", bind(&HttpApi::cancel_job));
  server.Get(R"(/api/v1/jobs/(\d{1,18})/artifacts)", bind(&HttpApi::list_artifacts));
  server.Get(R"(/api/v1/jobs/(\d{1,18})/artifacts/(.+))", bind(&HttpApi::get_artifact));
  server.Get("/api/v1/results", bind(&HttpApi::query_results));
}

void HttpApi::submit_campaign(const Request& req, Response& res) {
  if (json_depth(req.body, config_.limits.max_json_depth) > config_.limits.max_json_depth) {
    return send_error(res, 400, "too_deep",
                      "the JSON nests deeper than " + std::to_string(config_.limits.max_json_depth) + " levels");
  }
  json doc = json::parse(req.body, nullptr, false);
  if (doc.is_discarded()) return send_error(res, 400, "malformed_json", "the body is not valid JSON");
  std::string key = req.get_header_value("Idempotency-Key");
  if (key.size() > 200)
    return send_error(res, 400, "bad_header", "Idempotency-Key is longer than 200 characters", "Idempotency-Key");
  Result<ExpandedCampaign> campaign = expand_campaign(doc, config_.campaign);
  if (!campaign) {
    const Status& e = campaign.status();
    return send_error(res, 422, "invalid_campaign", e.message(), e.field().empty() ? "/" : e.field());
  }
  SubmitRequest request{campaign->name, req.body, key, sha256_hex(req.body), config_.max_attempts};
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
  if (!int_param(req, res, "after", 0, INT64_MAX, after)) return;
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
    for (const Artifact& a : service::list_artifacts(**folder))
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
    for (const Artifact& a : service::list_artifacts(**folder)) {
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
  std::optional<Artifact> a = folder.value() ? find_artifact(**folder, name) : std::nullopt;
  if (!a) {
    return send_error(res, 404, "not_found",
                      "job " + req.matches[1].str() + " has no artifact named '" + name.substr(0, 100) +
                          "' (GET .../artifacts lists them)",
                      "name");
  }
  auto file = std::make_shared<std::ifstream>(a->path, std::ios::binary);
  if (!*file) return send_error(res, 404, "not_found", "artifact '" + name + "' is gone", "name");
  res.set_content_provider(static_cast<std::size_t>(a->size), a->content_type.c_str(),
                           [file](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             char buffer[64 * 1024];
                             file->seekg(static_cast<std::streamoff>(offset));
                             file->read(buffer, static_cast<std::streamsize>(std::min(length, sizeof buffer)));
                             std::streamsize n = file->gcount();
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

void HttpApi::health(const Request&, Response& res) {
  Result<json> counts = store_.state_counts();
  if (!counts) return send_error(res, 503, "unhealthy", counts.status().to_string());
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
