#include "ui/model/cross_bounds.h"

#include <QObject>
#include <cmath>

#include "core/params/schema.hpp"
#include "ui/model/param_fields.h"

namespace fivebar::ui {
namespace {

struct Bound {
  QString below, above;  // below < above (or <=)
  bool strict = true;
  QString why;
};

QString shown(const ParamField& f, double si) {
  const QString unit = f.unit.isEmpty() ? QString() : " " + f.unit;
  return QString::number(si * f.scale, 'g', 4) + unit;
}

bool holds(const Bound& b, const ParamSet& p) {
  const double lo = getNumber(p, b.below.toStdString()), hi = getNumber(p, b.above.toStdString());
  return b.strict ? lo < hi : lo <= hi;
}

/// The partner's value that keeps the ratio partner/key of `before` at the typed key value,
/// rounded to what the partner's editor shows, nudged until the bound holds.
std::optional<double> fixFor(const Bound& b, const QString& key, const QString& partner,
                             const ParamSet& before, const ParamSet& next) {
  const ParamField* pf = findField(partner);
  if (!pf) return std::nullopt;
  const double k0 = getNumber(before, key.toStdString()),
               p0 = getNumber(before, partner.toStdString());
  const double k1 = getNumber(next, key.toStdString());
  if (!(k0 > 0) || !(p0 > 0) || !(k1 > 0)) return std::nullopt;
  const bool raise = b.below == key;  // key < partner: the partner must rise
  double v = k1 * (p0 / k0);
  const double q = std::pow(10.0, pf->decimals);
  for (int i = 0; i < 40; ++i) {
    const double r = std::round(v * pf->scale * q) / q / pf->scale;
    ParamSet t = next;
    setNumber(t, partner.toStdString(), r);
    if (holds(b, t)) {
      if (r * pf->scale < pf->spinMin || r * pf->scale > pf->spinMax) return std::nullopt;
      try {
        validate(t);
      } catch (const std::exception&) {
        return std::nullopt;
      }
      return r;
    }
    v *= raise ? 1.25 : 0.8;
  }
  return std::nullopt;
}

}  // namespace

bool crossHolds(const CrossConflict& c, const ParamSet& p) {
  Bound b;
  b.below = c.keyBelow ? c.key : c.partner;
  b.above = c.keyBelow ? c.partner : c.key;
  const FieldSpec* s = findFieldSpec(b.below.toStdString());
  if (s)
    for (const CrossBound& cb : s->cross)
      if (QString::fromStdString(cb.other) == b.above) b.strict = cb.strict;
  return holds(b, p);
}

std::optional<CrossConflict> crossConflict(const QString& key, const ParamSet& before,
                                           const ParamSet& next) {
  const ParamField* kf = findField(key);
  if (!kf || kf->kind != FieldKind::Number) return std::nullopt;
  for (const FieldSpec* s : schemaFields())
    for (const CrossBound& cb : s->cross) {
      Bound b{QString::fromStdString(s->path), QString::fromStdString(cb.other), cb.strict,
              QString::fromStdString(cb.why)};
      if (b.below != key && b.above != key) continue;
      const QString partner = b.below == key ? b.above : b.below;
      const ParamField* pf = findField(partner);
      if (!pf || holds(b, next)) continue;
      const double kv = getNumber(next, key.toStdString()),
                   pv = getNumber(next, partner.toStdString());
      CrossConflict c;
      c.key = key;
      c.partner = partner;
      c.keyBelow = b.below == key;
      const QString rel = c.keyBelow ? (b.strict ? "<" : "≤") : (b.strict ? ">" : "≥");
      const QString relPartner = c.keyBelow ? (b.strict ? ">" : "≥") : (b.strict ? "<" : "≤");
      c.message =
          QObject::tr("%1 = %2 must be %3 %4 = %5 (%6)")
              .arg(plainLabel(*kf), shown(*kf, kv), rel, plainLabel(*pf), shown(*pf, pv), b.why);
      c.partnerMessage =
          QObject::tr("%1 = %2 must be %3 %4 = %5 (typed)")
              .arg(plainLabel(*pf), shown(*pf, pv), relPartner, plainLabel(*kf), shown(*kf, kv));
      c.fixSi = fixFor(b, key, partner, before, next);
      if (c.fixSi)
        c.fixText = QObject::tr("%1 %2 to %3")
                        .arg(c.keyBelow ? QObject::tr("Raise") : QObject::tr("Lower"),
                             plainLabel(*pf), shown(*pf, *c.fixSi));
      return c;
    }
  return std::nullopt;
}

}  // namespace fivebar::ui
