#include "config/source.h"

namespace amm::scenario_detail {

Loc blame(std::initializer_list<Loc> locs) {
  Loc best = *locs.begin();
  for (const Loc& l : locs) {
    const bool better = (l.override_index != best.override_index)
                            ? l.override_index > best.override_index
                            : std::pair(l.line, l.col) > std::pair(best.line, best.col);
    if (better) best = l;
  }
  return best;
}

}  // namespace amm::scenario_detail
