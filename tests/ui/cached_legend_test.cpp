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
};

TEST(CachedLegend, ReplacesEveryEntryInPlaceWithItsSettings) {
  LegendPlot plain(false), cached(true);
  ASSERT_EQ(entries(cached.plot.legend), 3);
  ASSERT_EQ(cached.plot.legend->itemCount(), plain.plot.legend->itemCount());
  for (int i = 0; i < 3; ++i) {
    auto* c = dynamic_cast<CachedLegendItem*>(cached.plot.legend->item(i));
    ASSERT_NE(c, nullptr) << i;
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
  auto* c = dynamic_cast<CachedLegendItem*>(cached.plot.legend->item(0));
  ASSERT_NE(c, nullptr);
  cached.plot.replot();
  const int once = c->measurements();
  EXPECT_GE(once, 1);
  cached.plot.replot();
  cached.plot.replot();
  EXPECT_EQ(c->measurements(), once);
  // A new name, a new font, a new icon height: measured again, as QCustomPlot would.
  auto* p = qobject_cast<QCPPlottableLegendItem*>(plain.plot.legend->item(0));
  for (QCustomPlot* pl : {&cached.plot, &plain.plot})
    pl->graph(0)->setName(QStringLiteral("a longer name\non two lines"));
  EXPECT_EQ(sizeHint(c), sizeHint(p));
  EXPECT_EQ(c->measurements(), once + 1);
  for (QCPAbstractLegendItem* it :
       {static_cast<QCPAbstractLegendItem*>(c), static_cast<QCPAbstractLegendItem*>(p)})
    it->setFont(QFont(cached.plot.font().family(), 13));
  EXPECT_EQ(sizeHint(c), sizeHint(p));
  for (QCustomPlot* pl : {&cached.plot, &plain.plot}) pl->legend->setIconSize(30, 25);
  EXPECT_EQ(sizeHint(c), sizeHint(p));
  EXPECT_EQ(c->measurements(), once + 3);
  EXPECT_TRUE(plain.image() == cached.image());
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
      EXPECT_NE(dynamic_cast<CachedLegendItem*>(lg->item(i)), nullptr) << i;
    }
}

}  // namespace
}  // namespace fivebar::ui::test
