#pragma once

#include <iosfwd>
#include <string>

#include "record/run_record.hpp"

namespace slamlab {

// The whole run record as JSON (`run.json` in an output folder), so `slamlab render OUT`
// can draw again without simulating. Doubles are written in their shortest round-trip form,
// so a record read back is the same bit for bit.
std::string record_to_json(const RunRecord& record);

// The same bytes, written to `out` piece by piece: memory for one step's values, not the
// whole record's JSON.
void write_record_json(std::ostream& out, const RunRecord& record);

// Throws std::invalid_argument naming file_label and the JSON path of what is wrong.
RunRecord record_from_json(const std::string& text, const std::string& file_label);

}  // namespace slamlab
