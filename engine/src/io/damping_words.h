// The words the engine's messages use for a run's damping, so that a user who wrote nothing learns
// that "auto" chose it.
#pragma once

#include <string>

#include "pdsfem/scene.h"

namespace pdsfem {

// For the engine's messages: `time.damping 0.1 ("auto")`, or `time.damping 0.2` where the scene
// gives the number.
std::string damping_words(const Scene& scene);

}  // namespace pdsfem
