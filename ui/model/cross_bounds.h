#pragma once
// The cross-field bounds of the schema (T2 < T1, Ts <= T_el) as the parameters panel explains
// them: in the fields' displayed units, with the other field named, and a fix in one step that
// moves the other field so that the typed value can be applied (it keeps the ratio of the two
// fields from before the edit: T2 = 30 ms typed with T1 = 7 ms, T2 = 1.75 ms before -> "Raise
// T_1 to 120 ms").

#include <QString>
#include <optional>

#include "core/params/param_set.hpp"

namespace fivebar::ui {

struct CrossConflict {
  QString key;                  ///< the edited field
  QString partner;              ///< the other field of the bound
  bool keyBelow = true;         ///< the bound is key < partner (else partner < key)
  QString message;              ///< for the edited field: "T_2 = 30 ms must be < T_1 = 7 ms (why)"
  QString partnerMessage;       ///< for the other field: "T_1 = 7 ms must be > T_2 = 30 ms (typed)"
  std::optional<double> fixSi;  ///< the partner's value (SI) that admits the typed one
  QString fixText;              ///< "Raise T_1 to 120 ms" / "Lower T_2 to 0.5 ms"
};

/// The first cross bound of the numeric field `key` that `next` breaks (`before`: the set the
/// edit started from, valid). None when every cross bound of `key` holds.
std::optional<CrossConflict> crossConflict(const QString& key, const ParamSet& before,
                                           const ParamSet& next);
/// True when the bound `c` names holds in `p`.
bool crossHolds(const CrossConflict& c, const ParamSet& p);

}  // namespace fivebar::ui
