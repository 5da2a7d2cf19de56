// Progress bars (see progress_bar.h). Plain ASCII so that logs and pipes show them too.
#include "client/progress_bar.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "http/request_text.h"

namespace pdsfem::service {

std::string progress_bar(double fraction, int width) {
  double f = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  int filled = static_cast<int>(std::lround(f * width));
  char percent[8];
  std::snprintf(percent, sizeof percent, "%4d%%", static_cast<int>(std::lround(f * 100)));
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "[" + std::string(...).
  std::string bar(1, '[');
  bar.append(static_cast<std::size_t>(filled), '#').append(static_cast<std::size_t>(width - filled), '.');
  return bar.append("]").append(percent);
}

std::string campaign_line(const nlohmann::json& c) {
  std::string counts;
  for (const auto& [state, n] : c["counts"].items()) {
    if (n.get<long long>() > 0) counts += " " + state + "=" + std::to_string(n.get<long long>());
  }
  char head[96];
  std::snprintf(head, sizeof head, "%5lld  %-20.20s ", static_cast<long long>(c.value("id", 0LL)),
                printable(c.value("name", std::string()), 60).c_str());
  return head + progress_bar(c.value("progress", 0.0)) + "  " + std::to_string(c.value("jobs", 0LL)) +
         " jobs:" + counts;
}

}  // namespace pdsfem::service
