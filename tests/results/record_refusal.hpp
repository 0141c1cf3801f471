#pragma once

// The run record reader's refusals, shared by the tests of tests/results.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "results/record_io.hpp"

namespace slamlab::testing {

// The message of the refusal of text, or a failure when it is accepted or throws otherwise.
inline std::string record_refusal(const std::string& text) {
  try {
    record_from_json(text, "out/run.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

}  // namespace slamlab::testing
