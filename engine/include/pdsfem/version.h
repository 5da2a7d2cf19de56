// The engine's version: recorded in every result and checkpoint, and part of every job key.
#pragma once

namespace pdsfem {

const char* engine_version();

}  // namespace pdsfem
