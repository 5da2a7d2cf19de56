// Text progress bars and campaign summaries for `pdsfem status` and `pdsfem submit --wait`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace pdsfem::service {

// "[##########..........]  50%", `width` characters between the brackets.
std::string progress_bar(double fraction, int width = 30);
// One line for a campaign summary: id, name, bar, and the non-zero counts per state.
std::string campaign_line(const nlohmann::json& campaign);

}  // namespace pdsfem::service
