#pragma once

#include <string>

namespace slamlab {

// Numbers as text: the shortest form that reads back to the same double (std::to_chars),
// so every file that carries the record's values (results, run.json, slamlab logs) carries
// them bit for bit. Non-finite values are "nan", "inf", "-inf".
std::string format_double(double value);

}  // namespace slamlab
