// heap.h — process-wide heap settings for the command-line tools.
//
// A solve allocates and frees the LP model, CLP's work areas and the
// KKT factorizations every time; glibc's malloc then grows the heap with
// brk in small steps and gives the top back after each solve, and the next
// solve pays the system calls and the page faults again. On the paper's
// example `pathplan paper --repeat 101` measured 2.4-4.1 ms per trust-
// region solve, or 0.44-0.68 ms, depending only on whether an argument
// string happened to sit at the top of the heap (ninth session, AMD EPYC).
// A 16 MB top pad makes every brk step large enough: 0.45-0.47 ms either
// way. Call once, first thing in main().
#pragma once

namespace pathplan {

/// Sets glibc's M_TOP_PAD to 16 MB (no-op elsewhere).
void TuneHeapForRepeatedSolves();

}  // namespace pathplan
