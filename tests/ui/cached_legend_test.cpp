// Legend entries that measure their text once (ui/plots/cached_legend_item): the same size as
// QCustomPlot's own entry for every name and font, the same picture, a text layout only when
// the name, the font or the icon changed; the studio's plots use them.
#include <gtest/gtest.h>
#include <qcustomplot.h>

#include "tests/ui/ui_test_support.h"
#include "ui/plots/cached_legend_item.h"
#include "ui/plots/distortion_plot.h"
#include "ui/plots/plot_scene_builder.h"

namespace fivebar::ui::test {
namespace {

/// The size a layout asks of `e` (public in QCPLayoutElement, protected in the legend items).
QSize sizeHint(QCPLayoutElement* e) {
  return e->minimumOuterSizeHint();
}

/// The legend's entries (its grid may hold empty cells).
int entries(QCPLegend* lg) {
  int n = 0;
  for (int i = 0; i < lg->itemCount(); ++i) n += lg->item(i) != nullptr;
  return n;
}

/// A plot with a legend of three graphs; `cached`: its entries replaced.
struct LegendPlot {
  QCustomPlot plot;
  explicit LegendPlot(bool cached) {
    plot.resize(420, 300);
    plot.setAntialiasedElements(QCP::aePlottables | QCP::aeLegendItems);
    plot.legend->setVisible(true);
    plot.legend->setFont(QFont(plot.font().family(), 8));
    plot.legend->setIconSize(22, 10);
    plot.legend->setWrap(2);
    plot.legend->setFillOrder(QCPLegend::foColumnsFirst);
    const char* names[] = {"PI + AWCA", "no AW\n(left the workspace)", "CSC"};
    for (int i = 0; i < 3; ++i) {
      QCPGraph* g = plot.addGraph();
      g->setName(QString::fromUtf8(names[i]));
      g->setPen(QPen(QColor::fromHsv(90 * i, 200, 200), 1.0));
      g->setData({0.0, 1.0, 2.0}, {0.0, 1.0 + i, 0.5});
    }
    plot.legend->item(1)->setTextColor(QColor(170, 170, 170));
    plot.legend->item(2)->setSelected(true);
    if (cached) useCachedLegendItems(plot.legend);
    plot.rescaleAxes();
  }
  QImage image() { return plot.toPixmap(420, 300).toImage(); }
  /// As on the screen: the replot's buffers, composed by the widget's paint (where the entries
  /// draw their names from laid-out static texts; toPixmap is an export, drawn as QCustomPlot
  /// draws it).
  QImage screen() {
    plot.replot(QCustomPlot::rpImmediateRefresh);
    return plot.grab().toImage();
  }
};

TEST(CachedLegend, ReplacesEveryEntryInPlaceWithItsSettings) {
  LegendPlot plain(false), cached(true);
  ASSERT_EQ(entries(cached.plot.legend), 3);
  ASSERT_EQ(cached.plot.legend->itemCount(), plain.plot.legend->itemCount());
  for (int i = 0; i < 3; ++i) {
    auto* c = qobject_cast<QCPPlottableLegendItem*>(cached.plot.legend->item(i));
    ASSERT_TRUE(isCachedLegendItem(c)) << i;
    auto* p = qobject_cast<QCPPlottableLegendItem*>(plain.plot.legend->item(i));
    EXPECT_EQ(c->plottable()->name(), p->plottable()->name());
    EXPECT_EQ(c->textColor(), p->textColor());
    EXPECT_EQ(c->selected(), p->selected());
    EXPECT_EQ(sizeHint(c), sizeHint(p));
    EXPECT_EQ(cached.plot.legend->itemWithPlottable(c->plottable()), c);
  }
  // Nothing left to replace: the same entries stay.
  QCPAbstractLegendItem* first = cached.plot.legend->item(0);
  useCachedLegendItems(cached.plot.legend);
  EXPECT_EQ(cached.plot.legend->item(0), first);
  // The same picture as QCustomPlot's own entries.
  EXPECT_TRUE(plain.image() == cached.image());
  // A graph removed from the legend takes its entry.
  cached.plot.graph(1)->removeFromLegend();
  EXPECT_EQ(entries(cached.plot.legend), 2);
}

TEST(CachedLegend, MeasuresTheTextOnlyWhenItChanged) {
  LegendPlot cached(true), plain(false);
  auto* c = qobject_cast<QCPPlottableLegendItem*>(cached.plot.legend->item(0));
  ASSERT_TRUE(isCachedLegendItem(c));
  // A name no other test measured (the measured sizes are shared by the process's entries).
  for (QCustomPlot* pl : {&cached.plot, &plain.plot})
    pl->graph(0)->setName(QStringLiteral("MeasuresTheTextOnlyWhenItChanged"));
  cached.plot.replot();
  const int once = cachedLegendMeasurements(c);
  EXPECT_EQ(once, 1);
  EXPECT_EQ(sizeHint(c),
            sizeHint(qobject_cast<QCPPlottableLegendItem*>(plain.plot.legend->item(0))));
  cached.plot.replot();
  cached.plot.replot();
  EXPECT_EQ(cachedLegendMeasurements(c), once);
  // Another entry of the same name and font (a new scene's): measured already.
  {
    LegendPlot again(true);
    again.plot.graph(0)->setName(QStringLiteral("MeasuresTheTextOnlyWhenItChanged"));
    again.plot.replot();
    auto* a = qobject_cast<QCPPlottableLegendItem*>(again.plot.legend->item(0));
    ASSERT_TRUE(isCachedLegendItem(a));
    EXPECT_EQ(cachedLegendMeasurements(a), 0);
    EXPECT_EQ(sizeHint(a), sizeHint(c));
  }
  // A new name, a new font, a new icon height: measured again, as QCustomPlot would.
  auto* p = qobject_cast<QCPPlottableLegendItem*>(plain.plot.legend->item(0));
  for (QCustomPlot* pl : {&cached.plot, &plain.plot})
    pl->graph(0)->setName(QStringLiteral("a longer name\non two lines"));
  EXPECT_EQ(sizeHint(c), sizeHint(p));
  EXPECT_EQ(cachedLegendMeasurements(c), once + 1);
  for (QCPAbstractLegendItem* it :
       {static_cast<QCPAbstractLegendItem*>(c), static_cast<QCPAbstractLegendItem*>(p)})
    it->setFont(QFont(cached.plot.font().family(), 13));
  EXPECT_EQ(sizeHint(c), sizeHint(p));
  for (QCustomPlot* pl : {&cached.plot, &plain.plot}) pl->legend->setIconSize(30, 25);
  EXPECT_EQ(sizeHint(c), sizeHint(p));
  EXPECT_EQ(cachedLegendMeasurements(c), once + 3);
  EXPECT_TRUE(plain.image() == cached.image());
}

TEST(CachedLegend, DrawsTheSamePictureOnTheScreen) {
  LegendPlot plain(false), cached(true);
  const QImage a = plain.screen(), b = cached.screen();
  ASSERT_FALSE(a.isNull());
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
  // The one-line names were drawn from their static texts, the two-line one by QCustomPlot.
  QCPAbstractLegendItem* first = cached.plot.legend->item(0);
  QCPAbstractLegendItem* twoLines = cached.plot.legend->item(1);
  ASSERT_TRUE(isCachedLegendItem(first) && isCachedLegendItem(twoLines));
  EXPECT_GE(cachedLegendStaticDraws(first), 1);
  EXPECT_EQ(cachedLegendStaticDraws(twoLines), 0);
  // The one-line names: the same after a rename, in another font (a multi-line name and an
  // export are drawn by QCustomPlot's own code, compared above).
  for (LegendPlot* lp : {&plain, &cached}) {
    lp->plot.graph(2)->setName(QStringLiteral("AWCA u (focus)"));
    lp->plot.legend->setFont(QFont(lp->plot.font().family(), 11));
    for (int i = 0; i < lp->plot.legend->itemCount(); ++i)
      if (QCPAbstractLegendItem* it = lp->plot.legend->item(i))
        it->setFont(QFont(lp->plot.font().family(), 11));
  }
  EXPECT_TRUE(plain.screen() == cached.screen());
}

/// A plot lower than its rows' least heights, its legend in a row above the axis rect (as the
/// studio's plots put it): QCustomPlot shrinks every row by the same share, the legend's too.
struct SqueezedPlot {
  QCustomPlot plot;
  explicit SqueezedPlot(bool cached) {
    plot.resize(300, 110);
    plot.setViewport(QRect(0, 0, 300, 110));  // a hidden widget gets no resize event
    plot.setAntialiasedElements(QCP::aeLegendItems);
    plot.legend->setVisible(true);
    plot.legend->setFont(QFont(plot.font().family(), 8));
    plot.legend->setRowSpacing(0);
    plot.legend->setBorderPen(Qt::NoPen);
    for (const char* name :
         {"linear", "saturated\n(diverged: error grew at t = 0.889 s)", "AWCS"}) {
      QCPGraph* g = plot.addGraph();
      g->setName(QString::fromUtf8(name));
    }
    plot.axisRect()->insetLayout()->take(plot.legend);
    plot.plotLayout()->insertRow(0);
    plot.plotLayout()->addElement(0, 0, plot.legend);
    plot.plotLayout()->setRowStretchFactor(0, 0.001);
    if (cached) useCachedLegendItems(plot.legend);
    plot.replot(QCustomPlot::rpImmediateRefresh);
  }
  /// Dark pixels in the 3 rows below the two-line entry's rectangle.
  int inkBelowEntry() {
    const QRect r = plot.legend->item(1)->outerRect();
    const QImage img = plot.grab().toImage();
    int n = 0;
    for (int y = r.bottom() + 1; y <= r.bottom() + 3; ++y)
      for (int x = r.left(); x <= r.right(); ++x) n += qGray(img.pixel(x, y)) < 160;
    return n;
  }
};

TEST(CachedLegend, ASqueezedLegendStillShowsTheDescenders) {
  SqueezedPlot plain(false), cached(true);
  QCPAbstractLegendItem* entry = cached.plot.legend->item(1);
  ASSERT_LT(entry->outerRect().height(), sizeHint(entry).height()) << "the plot is not squeezed";
  // QCustomPlot clips the entry to its squeezed rectangle: the "g" of "diverged" and "grew"
  // lose their tails; the cached entry lets the last line's descenders show.
  EXPECT_GT(cached.inkBelowEntry(), plain.inkBelowEntry() + 3);
}

TEST(CachedLegend, TheStudiosPlotsUseThem) {
  TestWindow tw;
  MainWindow& w = *tw.window;
  ASSERT_TRUE(waitFor([&] { return showsCurrent(w); }));
  const PlotScene scene = PlotSceneBuilder::study(*w.currentStudy());
  DistortionPlot plot;
  drawScene(plot, scene);
  QCPLegend* lg = plot.plot()->legend;
  ASSERT_GE(lg->itemCount(), 1);
  for (int i = 0; i < lg->itemCount(); ++i)
    if (qobject_cast<QCPPlottableLegendItem*>(lg->item(i))) {
      EXPECT_TRUE(isCachedLegendItem(lg->item(i))) << i;
    }
}

}  // namespace
}  // namespace fivebar::ui::test
