#pragma once
// A plottable's legend entry that measures its text once. QCPPlottableLegendItem lays out its
// name again (QFontMetrics::boundingRect) every time a layout asks for its size, several times
// per replot through the nested layout grids: ~5 % of a replot's instructions. This entry keeps
// the measured text rectangle until its name, font or icon height change, and returns the very
// size QCPPlottableLegendItem::minimumOuterSizeHint computes (same formula, same metrics).

#include <qcustomplot.h>

namespace fivebar::ui {

class CachedLegendItem : public QCPPlottableLegendItem {
 public:
  CachedLegendItem(QCPLegend* parent, QCPAbstractPlottable* plottable);

  QSize minimumOuterSizeHint() const override;

  /// Text layouts done so far (tests: a replot with nothing changed measures nothing).
  int measurements() const { return measurements_; }

 private:
  mutable QString name_;
  mutable QFont font_;
  mutable int iconHeight_ = -1;
  mutable QRect textRect_;
  mutable int measurements_ = 0;
};

/// Replaces each plain QCPPlottableLegendItem of `legend` by a CachedLegendItem of the same
/// plottable in the same cell, with the same fonts, colours, selectability and selection.
/// Cheap when there is nothing to replace (one pass over the items).
void useCachedLegendItems(QCPLegend* legend);

}  // namespace fivebar::ui
