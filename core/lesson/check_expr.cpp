// The parser of a lesson's checks (grammar: check_expr.hpp, docs/lessons.md).
#include "core/lesson/check_expr.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "core/common/error.hpp"
#include "core/common/utf8.hpp"
#include "core/params/param_json.hpp"
#include "core/sim/metrics.hpp"

namespace fivebar::lesson {

const std::vector<UnitSuffix>& unitSuffixes() {
  static const std::vector<UnitSuffix> u{
      {"m", "m", 1},         {"cm", "m", 1e-2},     {"mm", "m", 1e-3},     {"um", "m", 1e-6},
      {"µm", "m", 1e-6},     {"m^2", "m^2", 1},     {"mm^2", "m^2", 1e-6}, {"m/s", "m/s", 1},
      {"mm/s", "m/s", 1e-3}, {"m/s^2", "m/s^2", 1}, {"s", "s", 1},         {"ms", "s", 1e-3}};
  return u;
}

const std::vector<std::string>& checkMetricNames() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v = metricNames();
    v.push_back("u_peak");
    return v;
  }();
  return n;
}

std::string checkMetricUnit(const std::string& m) {
  if (m == "d_max" || m == "d_lat_max" || m == "overshoot") return "m";
  if (m == "area") return "m^2";
  if (m == "dxd_max") return "m/s";
  if (m == "delta_max" || m == "u_peak") return "m/s^2";
  return "s";  // cycle_time, t_sat
}

const std::vector<std::string>& hbValueNames() {
  static const std::vector<std::string> n{"uhat_rel", "w", "re", "margin", "min_re"};
  return n;
}
const std::vector<std::string>& marginLoops() {
  static const std::vector<std::string> n{"velocity", "position", "cascade_u"};
  return n;
}
const std::vector<std::string>& marginNames() {
  static const std::vector<std::string> n{
      "phase_margin_deg", "gain_margin_db", "gain_reduction_margin_db", "w_c", "w_180",
      "w_180_low"};
  return n;
}

const std::vector<std::string>& normNames() {
  static const std::vector<std::string> n{"Hdelta_L1", "Hdelta_Hinf", "Lv_feedthrough",
                                          "eq21_factor"};
  return n;
}

namespace {

/// A piece of the check as a message quotes it: bounded, and its control characters escaped (a
/// NUL would end the message's what() there).
std::string shortText(const std::string& s, std::size_t max = 80) {
  return toPrintableText(fivebar::shortText(s, max));
}

/// A recursive-descent reader over the expression's characters.
class Reader {
 public:
  Reader(const std::string& s, const std::string& field) : s_(s), field_(field) {}

  [[noreturn]] void fail(const std::string& expected) const {
    const std::string near =
        i_ < s_.size() ? "\"" + shortText(s_.substr(i_), 40) + "\"" : "the end";
    throw ParamError(field_, expected + " (check grammar: docs/lessons.md)",
                     near + " in \"" + shortText(s_) + "\"");
  }
  void space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool atEnd() {
    space();
    return i_ == s_.size();
  }
  bool peek(char c) {
    space();
    return i_ < s_.size() && s_[i_] == c;
  }
  bool accept(char c) {
    if (!peek(c)) return false;
    ++i_;
    return true;
  }
  void expect(char c) {
    if (!accept(c)) fail(std::string("'") + c + "'");
  }
  std::string ident() {
    space();
    const std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      ++i_;
    return s_.substr(b, i_ - b);
  }
  /// The next identifier without consuming it.
  std::string peekIdent() {
    const std::size_t at = i_;
    std::string w = ident();
    i_ = at;
    return w;
  }
  bool peekNumber() {
    space();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
  }
  double number() {
    space();
    std::size_t at = i_;
    if (at < s_.size() && s_[at] == '+') ++at;
    double v = 0;
    const auto [p, ec] = std::from_chars(s_.data() + at, s_.data() + s_.size(), v);
    if (ec != std::errc{} || !std::isfinite(v)) fail("a finite number");
    i_ = static_cast<std::size_t>(p - s_.data());
    return v;
  }
  std::string op() {
    space();
    for (const char* o : {"<=", ">=", "<", ">"}) {
      const std::string os(o);
      if (s_.compare(i_, os.size(), os) == 0) {
        i_ += os.size();
        return os;
      }
    }
    fail("one of < <= > >=");
  }
  /// The rest of the text, trimmed.
  std::string rest() {
    space();
    std::string r = s_.substr(i_);
    while (!r.empty() && std::isspace(static_cast<unsigned char>(r.back()))) r.pop_back();
    i_ = s_.size();
    return r;
  }
  AwMode mode() {
    const std::string w = ident();
    if (const auto m = enumFromName<AwMode>(w)) return *m;
    if (w.empty()) fail("a mode (" + enumNameList<AwMode>() + ")");
    throw ParamError(field_, "a mode, one of " + enumNameList<AwMode>(),
                     "\"" + shortText(w) + "\" in \"" + shortText(s_) + "\"");
  }
  std::string metricName() {
    const std::string w = ident();
    const auto& names = checkMetricNames();
    if (std::find(names.begin(), names.end(), w) != names.end()) return w;
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw ParamError(field_, "a metric, one of " + list,
                     "\"" + shortText(w) + "\" in \"" + shortText(s_) + "\"");
  }
  /// An identifier that must be one of `names` (what: "a view").
  std::string oneOf(const std::vector<std::string>& names, const std::string& what) {
    const std::string w = ident();
    if (std::find(names.begin(), names.end(), w) != names.end()) return w;
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw ParamError(field_, what + ", one of " + list,
                     "\"" + shortText(w) + "\" in \"" + shortText(s_) + "\"");
  }
  MetricRef metricRef() {
    MetricRef r;
    r.mode = mode();
    expect('.');
    r.metric = metricName();
    return r;
  }
  const std::string& field() const { return field_; }
  const std::string& text() const { return s_; }

 private:
  const std::string& s_;
  const std::string& field_;
  std::size_t i_ = 0;
};

/// A metric on the right compares with the left one only in the same unit (d_max against
/// cycle_time is refused: metres are not seconds).
void sameUnitOrRefuse(const Reader& r, const ParsedCheck& c) {
  const std::string lu = checkMetricUnit(c.lhs.metric), ru = checkMetricUnit(c.rhs->metric);
  if (lu != ru)
    throw ParamError(r.field(), "a metric in " + lu + " on the right of " + c.lhs.metric,
                     c.rhs->metric + " (in " + ru + ") in \"" + shortText(r.text()) + "\"");
}

void parseCompareRhs(Reader& r, ParsedCheck& c) {
  if (!r.peekNumber()) {
    c.number = 1;
    c.rhs = r.metricRef();
    sameUnitOrRefuse(r, c);
    return;
  }
  c.number = r.number();
  if (r.accept('*')) {
    c.rhs = r.metricRef();
    sameUnitOrRefuse(r, c);
    return;
  }
  c.unit = r.rest();
  const std::string si = checkMetricUnit(c.lhs.metric);
  if (c.unit.empty()) return;
  for (const UnitSuffix& u : unitSuffixes())
    if (c.unit == u.suffix) {
      if (si != u.si)
        throw ParamError(r.field(), "a unit of " + si + " for " + c.lhs.metric,
                         "\"" + shortText(c.unit) + "\" in \"" + shortText(r.text()) + "\"");
      c.number *= u.factor;
      return;
    }
  std::string list;
  for (const UnitSuffix& u : unitSuffixes())
    list += (list.empty() ? "" : ", ") + std::string(u.suffix);
  throw ParamError(r.field(), "nothing or a unit (" + list + ") after the number",
                   "\"" + shortText(c.unit) + "\" in \"" + shortText(r.text()) + "\"");
}

}  // namespace

ParsedCheck parseCheck(const std::string& expr, const std::string& field) {
  Reader r(expr, field);
  ParsedCheck c;
  if (r.peekIdent() == "not") {
    r.ident();
    c.negated = true;
  }
  const std::string head = r.peekIdent();
  if (head == "hb") {
    r.ident();
    r.expect('.');
    c.kind = ParsedCheck::Kind::LimitCycle;
    c.mode = r.mode();
    r.expect('.');
    c.view = r.oneOf({"velocity", "full"}, "a view");
    r.expect('.');
    std::vector<std::string> values = hbValueNames();
    values.insert(values.begin(), "limit_cycle");
    c.quantity = r.oneOf(values, "limit_cycle or a value");
    if (c.quantity != "limit_cycle") {
      c.kind = ParsedCheck::Kind::HbValue;
      c.op = r.op();
      c.number = r.number();
    }
  } else if (head == "margins") {
    r.ident();
    r.expect('.');
    c.kind = ParsedCheck::Kind::Margin;
    c.view = r.oneOf(marginLoops(), "a loop");
    r.expect('.');
    c.quantity = r.oneOf(marginNames(), "a margin");
    c.op = r.op();
    c.number = r.number();
  } else if (head == "norms") {
    r.ident();
    r.expect('.');
    c.kind = ParsedCheck::Kind::Norm;
    c.quantity = r.oneOf(normNames(), "a norm");
    c.op = r.op();
    c.number = r.number();
  } else if (head == "max_overload") {
    r.ident();
    c.kind = ParsedCheck::Kind::MaxOverloadIn;
    r.expect('(');
    c.mode = r.mode();
    r.expect(')');
    if (r.ident() != "in") r.fail("in [LO, HI]");
    r.expect('[');
    c.number = r.number();
    r.expect(',');
    c.hi = r.number();
    r.expect(']');
    if (!(c.number <= c.hi))
      throw ParamError(field, "an interval [LO, HI] with LO <= HI", "\"" + shortText(expr) + "\"");
  } else {
    const std::string word = head;
    const AwMode m = r.mode();
    if (r.accept('.')) {
      c.kind = ParsedCheck::Kind::Compare;
      c.lhs = {m, r.metricName()};
      c.op = r.op();
      parseCompareRhs(r, c);
    } else {
      c.mode = m;
      const std::string verb = r.ident();
      if (verb == "diverges")
        c.kind = ParsedCheck::Kind::Diverges;
      else if (verb == "settles")
        c.kind = ParsedCheck::Kind::Settles;
      else
        r.fail("\"diverges\", \"settles\" or \"." + std::string("METRIC OP ...\" after ") + word);
    }
  }
  if (!r.atEnd()) r.fail("the end of the check");
  return c;
}

std::vector<AwMode> runModesOf(const ParsedCheck& c) {
  switch (c.kind) {
    case ParsedCheck::Kind::Diverges:
    case ParsedCheck::Kind::Settles:
      return {c.mode};
    case ParsedCheck::Kind::Compare:
      if (c.rhs) return {c.lhs.mode, c.rhs->mode};
      return {c.lhs.mode};
    default:
      return {};
  }
}

}  // namespace fivebar::lesson
