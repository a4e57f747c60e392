// fuzz_entries.h — the bodies of the libFuzzer harnesses, callable without
// libFuzzer (tests/reliability feeds every corpus and crasher file through
// them in the normal suite).
//
// Each returns 0. Input the reader rejects must be rejected with its
// documented exception (PathError, NlError); any other exception escapes
// (libFuzzer reports it as a crash) and an internal contradiction — a solve
// that claims a feasible point the independent check rejects — calls
// std::abort() after printing what it found.
#pragma once

#include <cstddef>
#include <cstdint>

namespace slp_fuzz {

/// ParsePathText, PathProblem construction and its feasible start, and for
/// paths of at most 64 segments a short trust-region solve (5 iterations,
/// 1 s) whose returned point must pass PathProblem::MaxRelativeViolation.
int FuzzPathJson(const std::uint8_t* data, std::size_t size);

/// Writes the bytes to a temporary ".nl" file, builds slp::nl::NlProblem,
/// and for models of at most 200 variables evaluates everything at the
/// start point and runs a 3-iteration trust-region solve.
int FuzzNlFile(const std::uint8_t* data, std::size_t size);

}  // namespace slp_fuzz
