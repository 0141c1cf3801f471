#pragma once

#include <string>

namespace slamlab {

// Numbers as text: the shortest form that reads back to the same double (std::to_chars),
// so every file that carries the record's values (results, run.json, slamlab logs) carries
// them bit for bit. Non-finite values are "nan", "inf", "-inf".
std::string format_double(double value);

// Numbers for a reader (the reports). `digits` significant digits, trailing zeros kept so a
// column reads evenly ("0.01230", "12.30", "1.230e-05" below 1e-4): the stated precision of a
// result.
std::string format_significant(double value, int digits);
// `decimals` digits after the point ("0.400", "-1.250"); "-0.000" is printed "0.000".
std::string format_fixed(double value, int decimals);
// A standard deviation written as such, and a variance as the square of its standard
// deviation ("0.05^2"): the square root of a rounded square is the written number again, so
// the shortest text of it is what the scenario says.
std::string format_variance(double variance);

}  // namespace slamlab
