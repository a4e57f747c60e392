// libFuzzer harness: AMPL .nl reader (slp::nl::NlProblem through ASL).
#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return slp_fuzz::FuzzNlFile(data, size);
}
