// Issue #17, item 4: the window takes the size it is given (the default layout follows the
// width: two columns of plots from 1600 px, one column of tabs below; the docks' minimum widths
// are for legibility only), and a floated, enlarged Nyquist grows its fonts and keeps its tick
// labels off the verdicts.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QDockWidget>
#include <QTest>

#include "tests/ui/ui_test_support.h"
#include "ui/plots/nyquist_plot.h"

namespace fivebar::ui::test {
namespace {

constexpr int kLegible = 200;  // the least width of a visible dock, px

std::unique_ptr<MainWindow> windowOfSize(QSize size) {
  StudioOptions o;
  o.useSettings = false;
  o.autosave = false;
  o.offerRestore = false;
  o.confirmClose = false;
  auto w = std::make_unique<MainWindow>(o);  // built at 1600x960, two columns
  w->resize(size);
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

}  // namespace
}  // namespace fivebar::ui::test
