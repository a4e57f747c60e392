// heap.cpp — see heap.h.
#include "heap.h"

#include <cstdlib>  // defines __GLIBC__ on glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace pathplan {

void TuneHeapForRepeatedSolves() {
#if defined(__GLIBC__)
  (void)mallopt(M_TOP_PAD, 16 << 20);
#endif
}

}  // namespace pathplan
