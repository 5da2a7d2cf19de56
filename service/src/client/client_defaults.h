// Defaults the daemon and its clients share, so that `pdsfem serve` and `pdsfem submit` meet
// without options.
#pragma once

namespace pdsfem::service {

inline constexpr int kDefaultPort = 8737;
inline constexpr const char* kDefaultDataDir = "./pdsfem-data";
inline constexpr const char* kDefaultServer = "http://127.0.0.1:8737";

}  // namespace pdsfem::service
