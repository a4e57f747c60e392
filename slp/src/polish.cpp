// polish.cpp — placeholder until the active-set Newton polish lands: it
// never changes the point, so results are exactly the unpolished ones.
#include "polish.h"

namespace slp::internal {

bool PolishKkt(const NlpModel&, EvaluatedPoint&, const KktEstimate&, const PolishOptions&,
               KktEstimate*) {
  return false;
}

}  // namespace slp::internal
