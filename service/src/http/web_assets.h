// The dashboard's static files (service/web/ and Debian's Chart.js), compiled into the daemon by
// cmake/embed_files.cmake so that nothing is read from disk or downloaded when it serves them.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace httplib {
class Server;
}

namespace pdsfem::service {

struct WebAsset {
  const char* path;          // the URL path: "/", "/assets/js/main.js"
  const char* content_type;  // "text/javascript; charset=utf-8"
  const unsigned char* data;
  std::size_t size;
};

// Every embedded file (web_assets_data.cpp, generated at build time).
const std::vector<WebAsset>& web_assets();

// True for the paths the dashboard's static files are served at: they hold no data, so they are
// served without the token (a browser cannot send a Bearer header when it navigates); the page
// then asks for the token and sends it with every API call.
bool is_web_asset_path(const std::string& path);

// The route pattern of the files under /assets/ (for the 405 of other methods there).
inline constexpr const char* kWebAssetPattern = R"(/assets/[A-Za-z0-9._/-]{1,200})";

// GET / and GET /assets/...: the files with their type, an ETag (a digest of the bytes), and a
// Content-Security-Policy that lets the page load scripts, styles and data from this daemon only.
void install_web_assets(httplib::Server& server);

}  // namespace pdsfem::service
