// Limits on what a client may send, checked before a body is parsed: its size (httplib enforces
// it: 413), and the nesting depth of its JSON (a deep document would exhaust the parser's stack).
#pragma once

#include <cstddef>
#include <string>

namespace pdsfem::service {

struct RequestLimits {
  std::size_t max_body_bytes = 4 << 20;  // 4 MiB: Table 2 is 6 KiB
  int max_json_depth = 32;               // a campaign needs 6
  int max_page = 1000;                   // items per page of a listing
};

// The deepest nesting of arrays and objects in `text`, counting past `limit` only as limit + 1.
// Brackets inside strings do not count.
int json_depth(const std::string& text, int limit);

}  // namespace pdsfem::service
