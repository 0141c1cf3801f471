// libFuzzer entry point: the run record reader (run.json). See fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "fuzz/checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  slamlab::fuzz::check_run_record({reinterpret_cast<const char*>(data), size});
  return 0;
}
