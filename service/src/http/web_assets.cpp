#include "http/web_assets.h"

#include <httplib.h>

#include <map>

#include "store/job_key.h"

namespace pdsfem::service {
namespace {

// Scripts, styles, pictures and API calls from this daemon only; pictures may also be the blob:
// URLs the page makes from artifacts it fetched with the token. No inline script, no framing.
constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; connect-src 'self'; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

struct Served {
  const WebAsset* asset;
  std::string etag;
};

const std::map<std::string, Served>& served_assets() {
  static const std::map<std::string, Served> served = [] {
    std::map<std::string, Served> m;
    for (const WebAsset& a : web_assets()) {
      std::string digest = sha256_hex(std::string(reinterpret_cast<const char*>(a.data), a.size));
      std::string etag(1, '"');  // built by appending: GCC 12 warns falsely on "\"" + ... (-Wrestrict)
      etag.append(digest, 0, 32).push_back('"');
      m[a.path] = {&a, etag};
    }
    return m;
  }();
  return served;
}

}  // namespace

bool is_web_asset_path(const std::string& path) { return path == "/" || path.rfind("/assets/", 0) == 0; }

void install_web_assets(httplib::Server& server) {
  auto handler = [](const httplib::Request& req, httplib::Response& res) {
    const auto& served = served_assets();
    auto it = served.find(req.path);
    if (it == served.end()) {
      res.status = 404;  // the API's error handler writes the JSON body
      return;
    }
    const Served& s = it->second;
    res.set_header("ETag", s.etag);
    // The page is small and changes with the daemon: revalidate every time (a 304 costs a header).
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("Content-Security-Policy", kContentSecurityPolicy);
    if (req.get_header_value("If-None-Match") == s.etag) {
      res.status = 304;
      return;
    }
    res.status = 200;
    res.set_content(reinterpret_cast<const char*>(s.asset->data), s.asset->size, s.asset->content_type);
  };
  server.Get("/", handler);
  server.Get(kWebAssetPattern, handler);
}

}  // namespace pdsfem::service
