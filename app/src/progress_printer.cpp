#include "progress_printer.h"

#include <cstdio>

namespace pdsfem::cli {

void ProgressPrinter::progress(const Progress& p) {
  if (mode_ == ProgressMode::kJson) {
    nlohmann::json line = {{"event", "progress"},
                           {"fraction", p.fraction},
                           {"step", p.step},
                           {"simulated_time", p.simulated_time},
                           {"end_time", p.end_time},
                           {"steps_per_second", p.steps_per_second},
                           {"eta_seconds", p.eta_seconds},
                           {"broken_facets", p.broken_facets},
                           {"contact_force", p.contact_force}};
    std::printf("%s\n", line.dump().c_str());
    std::fflush(stdout);
  } else if (mode_ == ProgressMode::kBar) {
    const int width = 30;
    int filled = static_cast<int>(p.fraction * width + 0.5);
    std::fprintf(stderr, "\r[%-*.*s] %5.1f%%  t = %7.2f ns  step %lld  %6.0f steps/s  ETA %5.0f s  broken %lld ", width,
                 filled, "##############################", 100 * p.fraction, p.simulated_time * 1e9,
                 static_cast<long long>(p.step), p.steps_per_second, p.eta_seconds,
                 static_cast<long long>(p.broken_facets));
    std::fflush(stderr);
    bar_drawn_ = true;
  }
}

void ProgressPrinter::event(const nlohmann::json& e) {
  if (mode_ == ProgressMode::kJson) {
    std::printf("%s\n", e.dump().c_str());
    std::fflush(stdout);
  }
}

void ProgressPrinter::finish() {
  if (bar_drawn_) std::fprintf(stderr, "\n");
}

}  // namespace pdsfem::cli
