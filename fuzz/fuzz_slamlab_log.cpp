// libFuzzer entry point: the slamlab log reader and the event grid. See fuzz/README.md.
#include <cstddef>
#include <cstdint>

#include "fuzz/checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const slamlab::fuzz::ScratchDir scratch;
  slamlab::fuzz::check_slamlab_log({reinterpret_cast<const char*>(data), size}, scratch.path());
  return 0;
}
