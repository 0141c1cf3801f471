// libFuzzer entry point: the scenario loader. See fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "fuzz/checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  slamlab::fuzz::check_scenario({reinterpret_cast<const char*>(data), size});
  return 0;
}
