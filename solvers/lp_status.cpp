// solvers/lp_status.cpp — printable names of slp::LpStatus values, for
// logs and error messages (see slp/lp_backend.h).
#include "slp/lp_backend.h"

namespace slp {

const char* ToString(LpStatus status) {
  switch (status) {
    case LpStatus::kOptimal:
      return "optimal";
    case LpStatus::kInfeasible:
      return "infeasible";
    case LpStatus::kUnbounded:
      return "unbounded";
    case LpStatus::kLimit:
      return "limit";
    case LpStatus::kError:
      return "error";
  }
  return "unknown";  // an out-of-range value cast to LpStatus
}

}  // namespace slp
