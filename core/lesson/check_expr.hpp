#pragma once
// The checks of a lesson step (docs/lessons.md, "Checks"), parsed at load time into a small
// tree and evaluated by core/lesson/lesson.cpp. Grammar:
//
//   check   := ["not"] claim
//   claim   := MODE "diverges" | MODE "settles"
//            | MODE "." METRIC OP rhs
//            | "hb" "." MODE "." VIEW "." "limit_cycle"
//            | "max_overload" "(" MODE ")" "in" "[" NUMBER "," NUMBER "]"
//            | "hb" "." MODE "." VIEW "." HBVALUE OP NUMBER
//            | "margins" "." LOOP "." MARGIN OP NUMBER
//            | "norms" "." NORM OP NUMBER
//   rhs     := NUMBER [UNIT] | NUMBER "*" MODE "." METRIC | MODE "." METRIC
//   OP      := "<" | "<=" | ">" | ">="
//
// MODE: an AwMode name (linear, saturated, awcs, awca, clamping, backcalc, vector). METRIC: a
// name of metricNames() or u_peak (SI units: m, m^2, m/s, m/s^2, s). VIEW: velocity | full. UNIT
// (optional, after a number): one of unitSuffixes(), of the metric's dimension ("< 1 mm").
// HBVALUE: uhat_rel (u^/u_max of the limit cycle bounding the region of attraction), w (its
// frequency, rad/s), margin (the closest approach of -L_v to the -1/N ray), min_re (min Re of
// -L_v); a value that does not exist (no limit cycle: no uhat_rel) fails the check. LOOP:
// velocity | position | cascade_u (the nominal loops of `fivebar analyze`); MARGIN:
// phase_margin_deg | gain_margin_db | gain_reduction_margin_db | w_c | w_180 | w_180_low.
// NORM: Hdelta_L1 (eq. 17, s), Hdelta_Hinf (s), Lv_feedthrough (1 - T2/T1), eq21_factor (s).

#include <optional>
#include <string>
#include <vector>

#include "core/params/enums.hpp"

namespace fivebar::lesson {

struct MetricRef {
  AwMode mode = AwMode::Awca;
  std::string metric;
};

struct ParsedCheck {
  enum class Kind { Diverges, Settles, Compare, LimitCycle, MaxOverloadIn, HbValue, Margin, Norm };
  Kind kind = Kind::Diverges;
  bool negated = false;
  AwMode mode = AwMode::Awca;    ///< Diverges, Settles, LimitCycle, MaxOverloadIn
  MetricRef lhs;                 ///< Compare
  std::string op;                ///< Compare: < <= > >=
  double number = 0;             ///< Compare: the bound (SI) or the factor K; MaxOverloadIn: lo
  std::optional<MetricRef> rhs;  ///< Compare: K * rhs (number = K), else the number alone
  std::string unit;              ///< Compare with a number: the suffix as written ("" if none)
  double hi = 0;                 ///< MaxOverloadIn
  std::string view;              ///< LimitCycle, HbValue: "velocity" | "full"; Margin: the loop
  std::string quantity;          ///< HbValue: uhat_rel ...; Margin: phase_margin_deg ...
};

/// Parses a check; throws ParamError(field, the grammar's expectation, the text near the error).
ParsedCheck parseCheck(const std::string& expr, const std::string& field);

/// The values of HbValue and Margin checks.
const std::vector<std::string>& hbValueNames();
const std::vector<std::string>& marginLoops();
const std::vector<std::string>& marginNames();
const std::vector<std::string>& normNames();

/// Every mode the check needs a run of (Diverges, Settles, Compare).
std::vector<AwMode> runModesOf(const ParsedCheck& c);

/// The unit suffixes a number may carry, with their SI unit and factor: "mm" -> ("m", 1e-3).
struct UnitSuffix {
  const char* suffix;
  const char* si;
  double factor;
};
const std::vector<UnitSuffix>& unitSuffixes();

/// The metric's value names of a check: metricNames() and u_peak.
const std::vector<std::string>& checkMetricNames();
/// The SI unit of a check metric ("m", "m/s^2", ...).
std::string checkMetricUnit(const std::string& metric);

}  // namespace fivebar::lesson
