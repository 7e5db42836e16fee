#include "ui/plots/cached_legend_item.h"

namespace fivebar::ui {

CachedLegendItem::CachedLegendItem(QCPLegend* parent, QCPAbstractPlottable* plottable)
    : QCPPlottableLegendItem(parent, plottable) {}

QSize CachedLegendItem::minimumOuterSizeHint() const {
  if (!mPlottable) return {};
  const QSize iconSize = mParentLegend->iconSize();
  const QFont font = getFont();
  if (iconSize.height() != iconHeight_ || mPlottable->name() != name_ || font != font_) {
    name_ = mPlottable->name();
    font_ = font;
    iconHeight_ = iconSize.height();
    textRect_ = QFontMetrics(font).boundingRect(0, 0, 0, iconHeight_, Qt::TextDontClip, name_);
    ++measurements_;
  }
  // As QCPPlottableLegendItem::minimumOuterSizeHint.
  QSize result(iconSize.width() + mParentLegend->iconTextPadding() + textRect_.width(),
               qMax(textRect_.height(), iconSize.height()));
  result.rwidth() += mMargins.left() + mMargins.right();
  result.rheight() += mMargins.top() + mMargins.bottom();
  return result;
}

void useCachedLegendItems(QCPLegend* legend) {
  for (int i = 0; i < legend->elementCount(); ++i) {
    auto* old = qobject_cast<QCPPlottableLegendItem*>(legend->elementAt(i));
    if (!old || dynamic_cast<CachedLegendItem*>(old)) continue;
    int row = 0, col = 0;
    legend->indexToRowCol(i, row, col);
    auto* item = new CachedLegendItem(legend, old->plottable());
    item->setFont(old->font());
    item->setTextColor(old->textColor());
    item->setSelectedFont(old->selectedFont());
    item->setSelectedTextColor(old->selectedTextColor());
    item->setSelectable(old->selectable());
    item->setSelected(old->selected());
    item->setMargins(old->margins());
    item->setVisible(old->visible());
    item->setLayer(old->layer());
    legend->take(old);
    delete old;
    legend->addElement(row, col, item);
  }
}

}  // namespace fivebar::ui
