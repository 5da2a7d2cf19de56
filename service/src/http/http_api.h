// The HTTP API under /api/v1 (schemas/openapi.yaml describes it): submit, list and cancel
// campaigns; list, get and cancel jobs; a job's artifacts; result queries as JSON or CSV; plus
// /health and Prometheus /metrics; the dashboard's watch endpoint /api/v1/events; the dashboard's
// static files at / and /assets/ (web_assets.h). Every handler runs inside a boundary that turns any exception
// into a 500 with the error body, so no request can take the daemon down. Errors are
// {"error": {"code", "message", "field"}}.
#pragma once

#include <httplib.h>

#include <map>
#include <mutex>
#include <string>

#include "executors/job_runner.h"
#include "http/request_limits.h"
#include "store/campaign_expansion.h"
#include "store/sqlite_store.h"

namespace pdsfem::service {

struct ApiConfig {
  RequestLimits limits;
  CampaignLimits campaign;
  std::string token;     // empty: no authentication (loopback only)
  std::string data_dir;  // artifacts are served from below it only
  int max_attempts = 3;
};

class HttpApi {
 public:
  HttpApi(JobStore& store, const ExecutorCounters& counters, ApiConfig config);
  void install(httplib::Server& server);
  // Wakes the requests waiting on GET /api/v1/events and answers later ones at once, so that the
  // server's threads end promptly when the daemon stops.
  void stop_watches();

 private:
  using Request = httplib::Request;
  using Response = httplib::Response;

  void submit_campaign(const Request& req, Response& res);
  void list_campaigns(const Request& req, Response& res);
  void get_campaign(const Request& req, Response& res);
  void cancel_campaign(const Request& req, Response& res);
  void list_jobs(const Request& req, Response& res);
  void get_job(const Request& req, Response& res);
  void cancel_job(const Request& req, Response& res);
  void list_artifacts(const Request& req, Response& res);
  void get_artifact(const Request& req, Response& res);
  void query_results(const Request& req, Response& res);
  void watch_events(const Request& req, Response& res);
  void health(const Request& req, Response& res);
  void metrics(const Request& req, Response& res);
  void count_response(int status);

  JobStore& store_;
  const ExecutorCounters& counters_;
  ApiConfig config_;
  double started_at_;
  std::mutex metrics_mutex_;
  std::map<int, std::int64_t> responses_;  // status code -> count
};

// The error body; `field` is a JSON pointer or a parameter name, empty when not about a field.
void send_error(httplib::Response& res, int status, const std::string& code, const std::string& message,
                const std::string& field = {});
// A 500 for a failure nobody foresaw: logged to stderr with an id that the body names.
void send_internal_error(httplib::Response& res, const std::string& what);

}  // namespace pdsfem::service
