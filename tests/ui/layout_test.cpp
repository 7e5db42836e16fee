// Issue #17, item 4: the window takes the size it is given (the default layout follows the
// width: two columns of plots from 1600 px, one column of tabs below; the docks' minimum widths
// are for legibility only), and a floated, enlarged Nyquist grows its fonts and keeps its tick
// labels off the verdicts.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QDockWidget>
#include <QScrollArea>
#include <QScrollBar>
#include <QTest>

#include "tests/ui/ui_test_support.h"
#include "ui/plots/comparison_plot.h"
#include "ui/plots/nyquist_plot.h"

namespace fivebar::ui::test {
namespace {

constexpr int kLegible = 200;  // the least width of a visible dock, px

/// A window shown at `size`: built at 1600x960 (two columns) and resized, or (`builtForIt`)
/// built for the size, as --screenshot --size builds it; an empty size: as the studio starts.
std::unique_ptr<MainWindow> windowOfSize(QSize size, bool builtForIt = false) {
  StudioOptions o;
  o.useSettings = false;
  o.autosave = false;
  o.offerRestore = false;
  o.confirmClose = false;
  if (builtForIt) o.initialSize = size;
  auto w = std::make_unique<MainWindow>(o);
  if (!builtForIt && size.isValid()) w->resize(size);
  w->show();
  EXPECT_TRUE(QTest::qWaitForWindowExposed(w.get()));
  QTest::qWait(300);  // the queued re-layout
  return w;
}

void expectLegibleDocks(const MainWindow& w, const QSize& size) {
  for (QDockWidget* d : w.findChildren<QDockWidget*>()) {
    // A tab behind another is "visible" but placed outside the window.
    if (!d->isVisible() || d->isFloating() || d->x() < 0) continue;
    EXPECT_GE(d->width(), kLegible) << d->objectName().toStdString() << " at " << size.width();
    EXPECT_LE(d->geometry().right(), w.width()) << d->objectName().toStdString();
  }
  EXPECT_GE(w.centralWidget()->width(), 280) << "the workspace at " << size.width();
}

TEST(Layout, TheWindowTakesTheSizeItIsResizedTo) {
  for (const QSize size : {QSize(1280, 800), QSize(1280, 720), QSize(1024, 700)}) {
    // Resized when shown (a window built at 1600 px stops at the two columns' least width,
    // 1336 px, on the first resize; the width class changes there, the one column is narrower).
    auto w = windowOfSize({1920, 1080});
    for (int i = 0; i < 2; ++i) {
      w->resize(size);
      QTest::qWait(50);
    }
    EXPECT_EQ(w->width(), size.width());
    EXPECT_EQ(w->height(), size.height());
    EXPECT_LE(w->minimumSizeHint().width(), size.width());
    EXPECT_LE(w->minimumSizeHint().height(), size.height());
    expectLegibleDocks(*w, size);
    // One column: actuation and Nyquist stacked, not side by side.
    QDockWidget* act = w->findChild<QDockWidget*>("dock_actuation");
    QDockWidget* nyq = w->findChild<QDockWidget*>("dock_nyquist");
    EXPECT_EQ(act->x(), nyq->x()) << size.width();
  }
}

TEST(Layout, AWindowBuiltForASizeIsShownAtExactlyThatSize) {
  // --screenshot --size: the default layout built for the size before the first show (a
  // window resized before its first show stops at the least width of the layout built for
  // 1600 px, 1423 px here).
  for (const QSize size : {QSize(1280, 800), QSize(1024, 700), QSize(1920, 1080)}) {
    auto w = windowOfSize(size, true);  // waits for a queued re-layout too
    EXPECT_EQ(w->size(), size) << w->width() << "x" << w->height();
    expectLegibleDocks(*w, size);
    if (size.width() != 1280) continue;
    // At 1280x800 the parameters are not clipped (no horizontal scrolling) and the Fig. 14
    // bars have room (30 % of the height left them 40 px).
    auto* scroll = qobject_cast<QScrollArea*>(w->findChild<QDockWidget*>("dock_params")->widget());
    ASSERT_NE(scroll, nullptr);
    EXPECT_FALSE(scroll->horizontalScrollBar()->isVisible())
        << scroll->widget()->minimumSizeHint().width() << " in " << scroll->viewport()->width();
    ASSERT_TRUE(waitFor([&] { return showsCurrent(*w); }, 30000));
    QCustomPlot* bars = w->comparisonPlot()->plot();
    bars->replot();
    EXPECT_GE(bars->axisRect()->height(), 90);
  }
}

TEST(Layout, TheDefaultWindowShowsTheParametersWhole) {
  // The studio as started without a size (1600x960, no settings), and that window made wider:
  // the default layout built before the first show had left the parameters at their least
  // width (242 px; their value fields cut, the panel scrolling sideways).
  auto window = windowOfSize(QSize());
  MainWindow& w = *window;
  auto* dock = w.findChild<QDockWidget*>("dock_params");
  auto* scroll = qobject_cast<QScrollArea*>(dock->widget());
  ASSERT_NE(scroll, nullptr);
  for (const int width : {1600, 1920}) {
    if (w.width() != width) {
      w.resize(width, 1050);
      QTest::qWait(300);
    }
    EXPECT_EQ(w.width(), width);
    EXPECT_FALSE(scroll->horizontalScrollBar()->isVisible())
        << width << ": " << scroll->widget()->minimumSizeHint().width() << " in "
        << scroll->viewport()->width();
    EXPECT_GE(dock->width(), 300) << width;
    expectLegibleDocks(w, w.size());
  }
}

TEST(Layout, TwoColumnsAt1920KeepTheFigure14BarsWide) {
  auto w = windowOfSize({1920, 1080});
  EXPECT_EQ(w->width(), 1920);
  expectLegibleDocks(*w, {1920, 1080});
  QDockWidget* act = w->findChild<QDockWidget*>("dock_actuation");
  QDockWidget* nyq = w->findChild<QDockWidget*>("dock_nyquist");
  EXPECT_GT(nyq->x(), act->x() + act->width() - 10) << "two columns";
  EXPECT_GE(w->findChild<QDockWidget*>("dock_comparison")->width(), 460);
  EXPECT_GE(w->findChild<QDockWidget*>("dock_metrics")->width(), 320);
  // Narrower: one column (the first resize stops at the two columns' least width, 1336 px, the
  // width class changes there and the one column's least width is smaller); wider again: two.
  w->resize(1280, 800);
  QTest::qWait(50);
  w->resize(1280, 800);
  QTest::qWait(50);
  EXPECT_EQ(w->width(), 1280);
  EXPECT_EQ(act->x(), nyq->x());
  w->resize(1920, 1080);
  QTest::qWait(50);
  EXPECT_GT(nyq->x(), act->x() + act->width() - 10);
}

TEST(Layout, AUsersArrangementIsKeptOnResize) {
  auto w = windowOfSize({1920, 1080});
  QDockWidget* nyq = w->findChild<QDockWidget*>("dock_nyquist");
  nyq->setFloating(true);
  w->resize(1280, 800);
  QTest::qWait(50);
  EXPECT_TRUE(nyq->isFloating()) << "the default layout docks every plot; it was not re-applied";
}

/// The text elements of a plot's layout (the Nyquist caption: the verdicts).
QCPTextElement* verdictCaption(QCustomPlot* p) {
  for (int i = 0; i < p->plotLayout()->elementCount(); ++i)
    if (auto* t = qobject_cast<QCPTextElement*>(p->plotLayout()->elementAt(i)))
      if (t->text().startsWith("Harmonic balance")) return t;
  return nullptr;
}

/// Where QCustomPlot draws the tick labels of a bottom or left axis (QCPAxisPainterPrivate:
/// tickLengthOut and tickLabelPadding away from the axis rect, centred on the tick).
std::vector<std::pair<QString, QRect>> tickLabelRects(QCPAxis* a) {
  std::vector<std::pair<QString, QRect>> out;
  const QFontMetrics fm(a->tickLabelFont());
  const QRect r = a->axisRect()->rect();
  const int gap = a->offset() + a->tickLengthOut() + a->tickLabelPadding();
  const QVector<double> ticks = a->tickVector();
  const QVector<QString> labels = a->tickVectorLabels();
  for (int i = 0; i < ticks.size() && i < labels.size(); ++i) {
    const QRect box = fm.boundingRect(QRect(), Qt::TextDontClip | Qt::AlignCenter, labels[i]);
    const int px = qRound(a->coordToPixel(ticks[i]));
    QRect at = box;
    if (a->axisType() == QCPAxis::atBottom)
      at.moveTo(px - box.width() / 2, r.bottom() + gap);
    else
      at.moveTo(r.left() - gap - box.width(), px - box.height() / 2);
    out.emplace_back(labels[i], at);
  }
  return out;
}

/// The verdicts' text and the tick labels of the Nyquist plot: none overlaps, and the
/// verdicts lie inside the plot.
void expectVerdictsClear(QCustomPlot* p, const char* where) {
  QCPTextElement* caption = verdictCaption(p);
  ASSERT_NE(caption, nullptr) << where;
  const QRect text = QFontMetrics(caption->font())
                         .boundingRect(caption->rect(), caption->textFlags(), caption->text());
  EXPECT_GE(text.top(), 0) << where;
  EXPECT_LE(text.bottom(), p->height()) << where << ": the verdicts are cut";
  EXPECT_LE(text.right(), p->width()) << where << ": the verdicts are cut";
  for (QCPAxis* a : {p->xAxis, p->yAxis})
    for (const auto& [label, rect] : tickLabelRects(a))
      EXPECT_FALSE(rect.intersects(text))
          << where << ": the tick label " << label.toStdString() << " at (" << rect.x() << ", "
          << rect.y() << ") over the verdicts (" << text.x() << ", " << text.y() << ", "
          << text.width() << "x" << text.height() << ")";
}

TEST(Layout, AFloatedEnlargedNyquistGrowsItsFontsAndKeepsTicksOffTheVerdicts) {
  auto w = windowOfSize({1920, 1080});
  ASSERT_TRUE(waitFor([&] { return showsCurrent(*w) && w->nyquistPlot()->analysis(); }, 30000));
  NyquistPlot* ny = w->nyquistPlot();
  QCustomPlot* p = ny->plot();
  QTest::qWait(100);
  p->replot();
  const double dockedTicks = p->xAxis->tickLabelFont().pointSizeF();
  const double dockedLabels = p->xAxis->labelFont().pointSizeF();
  expectVerdictsClear(p, "docked at 1920x1080");

  QDockWidget* dock = w->findChild<QDockWidget*>("dock_nyquist");
  dock->setFloating(true);
  dock->resize(1400, 1000);
  QTest::qWait(100);
  ASSERT_GE(p->height(), 800) << "enlarged";
  p->replot();
  p->replot();  // the second sees the fonts laid out
  EXPECT_GT(p->xAxis->tickLabelFont().pointSizeF(), dockedTicks + 1);
  EXPECT_GT(p->yAxis->tickLabelFont().pointSizeF(), dockedTicks + 1);
  EXPECT_GT(p->xAxis->labelFont().pointSizeF(), dockedLabels + 1);
  EXPECT_LE(p->xAxis->tickLabelFont().pointSizeF(), 2 * dockedTicks) << "within bounds";
  expectVerdictsClear(p, "floated at 1400x1000");
  // FIVEBAR_TEST_SHOTS=DIR: the floated dock as the user sees it into DIR/nyquist-floated.png
  // (docs/screenshots).
  if (qEnvironmentVariableIsSet("FIVEBAR_TEST_SHOTS"))
    dock->grab().save(qEnvironmentVariable("FIVEBAR_TEST_SHOTS") + "/nyquist-floated.png");
  // Tall and narrow, wide and low: the ticks stay off the verdicts too.
  for (const QSize size : {QSize(600, 1000), QSize(1400, 520), QSize(420, 360)}) {
    dock->resize(size);
    QTest::qWait(100);
    p->replot();
    p->replot();
    const std::string where =
        "floated at " + std::to_string(size.width()) + "x" + std::to_string(size.height());
    expectVerdictsClear(p, where.c_str());
  }

  // Docked again (View > Reset Layout): the docked sizes come back.
  w->applyDefaultLayout();
  QTest::qWait(100);
  EXPECT_FALSE(dock->isFloating()) << "Reset Layout docks a floated plot";
  p->replot();
  p->replot();
  EXPECT_DOUBLE_EQ(p->xAxis->tickLabelFont().pointSizeF(), dockedTicks)
      << p->width() << "x" << p->height() << " floating " << dock->isFloating();
  expectVerdictsClear(p, "docked again");
}

TEST(Layout, TheDockedNyquistShowsItsVerdictsWhole) {
  for (const QSize size : {QSize(1920, 1080), QSize(1280, 800)}) {
    auto w = windowOfSize(size, true);
    ASSERT_TRUE(waitFor([&] { return showsCurrent(*w) && w->nyquistPlot()->analysis(); }, 30000));
    QTest::qWait(100);
    QCustomPlot* p = w->nyquistPlot()->plot();
    p->replot();
    p->replot();
    expectVerdictsClear(p, size.width() == 1920 ? "docked at 1920x1080" : "docked at 1280x800");
  }
}

}  // namespace
}  // namespace fivebar::ui::test
