// libFuzzer harness: path JSON reader, PathProblem, short solve.
#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return slp_fuzz::FuzzPathJson(data, size);
}
