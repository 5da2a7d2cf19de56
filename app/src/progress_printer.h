// How `pdsfem run` shows progress: a bar on a terminal, JSON lines for machines, or nothing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pdsfem/simulation.h"

namespace pdsfem::cli {

enum class ProgressMode { kBar, kJson, kNone };

class ProgressPrinter {
 public:
  explicit ProgressPrinter(ProgressMode mode) : mode_(mode) {}
  void progress(const Progress& p);
  void event(const nlohmann::json& e);
  void finish();

 private:
  ProgressMode mode_;
  bool bar_drawn_ = false;
};

}  // namespace pdsfem::cli
