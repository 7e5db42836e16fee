#include "ui/plots/cached_legend_item.h"

#include <qcustomplot.h>

#include <QHash>
#include <QStaticText>

namespace fivebar::ui {
namespace {

/// QCPAbstractPlottable::drawLegendIcon is protected (QCustomPlot's own entry is a friend); a
/// derived class may name it, and the member pointer applies to any plottable.
struct LegendIcon : QCPAbstractPlottable {
  static void draw(const QCPAbstractPlottable* p, QCPPainter* painter, const QRectF& rect) {
    (p->*(&LegendIcon::drawLegendIcon))(painter, rect);
  }
};

// Defined here, not in the header: qcustomplot.h only in the .cpp files that draw.
class CachedLegendItem : public QCPPlottableLegendItem {
 public:
  CachedLegendItem(QCPLegend* parent, QCPAbstractPlottable* plottable);

  QSize minimumOuterSizeHint() const override;

 protected:
  void draw(QCPPainter* painter) override;
  /// The entry's rectangle (as QCustomPlot's entry); where QCustomPlot's layout had to squeeze
  /// the legend (the plot lower than its rows' least heights: every row shrinks by the same
  /// share, the entry got less than its size), also the font's descent below it, so that the
  /// last line's descenders still show (they were cut off: "diverged" read "diveraed").
  QRect clipRect() const override;

 public:
  /// Text layouts done so far (tests: a replot with nothing changed measures nothing).
  int measurements() const { return measurements_; }
  /// Names drawn from a static text so far (tests: the screen's drawing takes that path).
  int staticDraws() const { return staticDraws_; }

 private:
  mutable QString name_;
  mutable QFont font_;
  mutable int iconHeight_ = -1;
  mutable QRect textRect_;
  mutable int measurements_ = 0;
  int staticDraws_ = 0;
};

}  // namespace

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
    // Shared by every entry (a new scene makes new entries with the same names), by font,
    // icon height and text; the GUI thread's only, bounded.
    static QHash<QString, QRect> rects;
    const QString key = font.key() + QLatin1Char('\x1f') + QString::number(iconHeight_) +
                        QLatin1Char('\x1f') + name_;
    if (const auto it = rects.constFind(key); it != rects.constEnd()) {
      textRect_ = *it;
    } else {
      textRect_ = QFontMetrics(font).boundingRect(0, 0, 0, iconHeight_, Qt::TextDontClip, name_);
      ++measurements_;
      if (rects.size() > 1024) rects.clear();
      rects.insert(key, textRect_);
    }
  }
  // As QCPPlottableLegendItem::minimumOuterSizeHint.
  QSize result(iconSize.width() + mParentLegend->iconTextPadding() + textRect_.width(),
               qMax(textRect_.height(), iconSize.height()));
  result.rwidth() += mMargins.left() + mMargins.right();
  result.rheight() += mMargins.top() + mMargins.bottom();
  return result;
}

QRect CachedLegendItem::clipRect() const {
  if (mOuterRect.height() >= minimumOuterSizeHint().height()) return mOuterRect;  // as QCP
  return mOuterRect.adjusted(0, 0, 0, QFontMetrics(getFont()).descent() + 1);
}

void CachedLegendItem::draw(QCPPainter* painter) {
  if (!mPlottable) return;
  const QString& name = mPlottable->name();
  // Exports (vector or scaled: QCustomPlot sets pmNoCaching) and multi-line names are drawn as
  // QCustomPlot draws them; so is an entry whose size was not measured for this font.
  const QFont font = getFont();
  if (painter->modes().testFlag(QCPPainter::pmNoCaching) ||
      painter->modes().testFlag(QCPPainter::pmVectorized) || name.contains(QLatin1Char('\n')) ||
      name != name_ || font != font_ || mParentLegend->iconSize().height() != iconHeight_) {
    QCPPlottableLegendItem::draw(painter);
    return;
  }
  // The laid-out names, by font and text, shared by every entry (a new scene makes new entries
  // with the same names); the GUI thread's only, bounded.
  static QHash<QString, QStaticText> texts;
  const QString key = font.key() + QLatin1Char('\x1f') + name;
  auto it = texts.find(key);
  if (it == texts.end()) {
    if (texts.size() > 1024) texts.clear();
    QStaticText st(name);
    st.setTextFormat(Qt::PlainText);
    st.setPerformanceHint(QStaticText::AggressiveCaching);
    st.prepare(QTransform(), font);
    it = texts.insert(key, st);
  }
  // As QCPPlottableLegendItem::draw: the text left of the icon, top-aligned, then the icon.
  painter->setFont(font);
  painter->setPen(QPen(getTextColor()));
  const QSize iconSize = mParentLegend->iconSize();
  const QRect iconRect(mRect.topLeft(), iconSize);
  painter->drawStaticText(
      QPointF(mRect.x() + iconSize.width() + mParentLegend->iconTextPadding(), mRect.y()), *it);
  ++staticDraws_;
  painter->save();
  painter->setClipRect(iconRect, Qt::IntersectClip);
  LegendIcon::draw(mPlottable, painter, iconRect);
  painter->restore();
  if (getIconBorderPen().style() != Qt::NoPen) {
    painter->setPen(getIconBorderPen());
    painter->setBrush(Qt::NoBrush);
    const int halfPen = qCeil(painter->pen().widthF() * 0.5) + 1;
    painter->setClipRect(mOuterRect.adjusted(-halfPen, -halfPen, halfPen, halfPen));
    painter->drawRect(iconRect);
  }
}

bool isCachedLegendItem(const QCPAbstractLegendItem* item) {
  return dynamic_cast<const CachedLegendItem*>(item) != nullptr;
}

int cachedLegendMeasurements(const QCPAbstractLegendItem* item) {
  const auto* c = dynamic_cast<const CachedLegendItem*>(item);
  return c ? c->measurements() : -1;
}

int cachedLegendStaticDraws(const QCPAbstractLegendItem* item) {
  const auto* c = dynamic_cast<const CachedLegendItem*>(item);
  return c ? c->staticDraws() : -1;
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
