// libFuzzer entry point: the MRCLAM reader and the event grid, on one input split into the
// dataset's files (fuzz/checks.hpp, split_mrclam_bundle). See fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "fuzz/checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const slamlab::fuzz::ScratchDir scratch;
  slamlab::fuzz::check_mrclam({reinterpret_cast<const char*>(data), size}, scratch.path());
  return 0;
}
