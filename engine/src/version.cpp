// The version string comes from the project() call in the top-level CMakeLists.txt.
#include "pdsfem/version.h"

namespace pdsfem {

const char* engine_version() { return PDSFEM_VERSION; }

}  // namespace pdsfem
