#pragma once

// The noise file: what `slamlab fit` writes and `slamlab replay --noise FILE` reads, the
// replay's noise parameters and calibration (src/replay/README.md, "Noise model").

#include <string>

#include "replay/replay.hpp"

namespace slamlab {

// JSON, every key of MrclamNoiseDefaults and its calibration, plus "format" and a free
// "fitted_on" text.
std::string noise_file_text(const MrclamNoiseDefaults& noise, const std::string& fitted_on);

// Every key is required and checked (a number, in its range); an unknown key is refused.
// Throws ReplayInputError naming the file, the key and what was expected.
MrclamNoiseDefaults read_noise_file(const std::string& path);

}  // namespace slamlab
