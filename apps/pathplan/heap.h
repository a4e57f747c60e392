// heap.h — process-wide heap settings for the command-line tools.
//
// A solve allocates and frees the LP model, CLP's work areas and the KKT
// factorizations every time. With glibc's defaults the heap then grows by
// brk in small steps and is trimmed back after each solve, and blocks over
// the mmap threshold are mapped and unmapped, so the next solve pays the
// system calls and the page faults again. Measured in the ninth session
// (AMD EPYC, 2 cores): the paper's example in `pathplan paper --repeat
// 101` took 2.4-4.1 ms or 0.44-0.68 ms per trust-region solve, depending
// only on whether an argument string happened to sit at the top of the
// heap; with a 32 MB mmap threshold and a 64 MB trim threshold it takes
// 0.43-0.49 ms either way, a 1e3-segment path 0.22 s instead of 0.49 s and
// a 1e4-segment path 3.24 s instead of 3.59 s (peak 86.8 MB against
// 85.9 MB). A top pad alone (which, like any mallopt, also freezes the mmap
// threshold at 128 KB) made the 1e4 path take 7.2 s. Call once, first thing
// in main().
#pragma once

namespace pathplan {

/// Sets glibc's M_MMAP_THRESHOLD to 32 MB and M_TRIM_THRESHOLD to 64 MB
/// (no-op elsewhere).
void TuneHeapForRepeatedSolves();

}  // namespace pathplan
