// The plots' paint buffers (ui/plots/plot_panel.cpp, StudioPaintBuffer): the lowest one filled
// with the background and copied at the paint, and a buffer whose layers hold nothing visible
// (the cursor's at rest) neither cleared nor drawn. What the screen shows must not change: the
// picture QCustomPlot draws of the same plot without buffers (an export), the cursor drawn when
// shown and gone when hidden.
#include <gtest/gtest.h>
#include <qcustomplot.h>

#include <memory>

#include "tests/ui/ui_test_support.h"
#include "ui/plots/distortion_plot.h"
#include "ui/plots/plot_scene_builder.h"
#include "ui/plots/workspace_plot.h"

namespace fivebar::ui::test {
namespace {

/// What the widget's paint puts on the screen.
QImage screen(PlotPanel& plot) {
  plot.redrawNow();
  return plot.plot()->grab().toImage().convertToFormat(QImage::Format_RGB32);
}

/// Pixels of `a` and `b` (same size) whose colours differ by more than `tol` in a channel.
int differing(const QImage& a, const QImage& b, int tol) {
  int n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const QRgb p = a.pixel(x, y), q = b.pixel(x, y);
      if (std::abs(qRed(p) - qRed(q)) > tol || std::abs(qGreen(p) - qGreen(q)) > tol ||
          std::abs(qBlue(p) - qBlue(q)) > tol)
        ++n;
    }
  return n;
}

/// The study of the paper's set, and two plots of it drawn at 560x420.
struct Plots {
  TestWindow w;
  PlotScene scene;
  DistortionPlot distortion;
  WorkspacePlot workspace;
  bool ready() {
    if (!w.waitCurrent()) return false;
    scene = PlotSceneBuilder::study(*w->currentStudy());
    for (PlotPanel* p : {static_cast<PlotPanel*>(&distortion), static_cast<PlotPanel*>(&workspace)})
      drawScene(*p, scene, 560, 420);
    return true;
  }
};

TEST(PaintBuffers, TheScreenShowsWhatQCustomPlotDrawsWithoutBuffers) {
  Plots plots;
  ASSERT_TRUE(plots.ready());
  for (PlotPanel* plot :
       {static_cast<PlotPanel*>(&plots.distortion), static_cast<PlotPanel*>(&plots.workspace)}) {
    const QImage shown = screen(*plot);
    QCustomPlot* cp = plot->plot();
    // An export draws every layer straight onto one picture over the background.
    const QImage drawn =
        cp->toPixmap(cp->width(), cp->height()).toImage().convertToFormat(QImage::Format_RGB32);
    ASSERT_EQ(shown.size(), drawn.size());
    // The same picture but for antialiasing and text rendering (an export draws the texts
    // without its label cache, the rods as one polyline): a layer lost, a buffer not drawn or
    // drawn over the others would differ over thousands of pixels.
    const int off = differing(shown, drawn, 40);
    EXPECT_LT(off, shown.width() * shown.height() / 200) << plot->id().toStdString();
    // The background is the plot's (white), opaque.
    EXPECT_EQ(QColor(shown.pixel(1, 1)), QColor(Qt::white)) << plot->id().toStdString();
  }
}

TEST(PaintBuffers, ABufferIsDrawnOnlyWhileItsLayersShowSomething) {
  Plots plots;
  ASSERT_TRUE(plots.ready());
  PlotPanel& plot = plots.distortion;
  const QImage rest = screen(plot);
  EXPECT_EQ(plot.buffersDrawn(), 1) << "the static layers only: the cursor's buffer is empty";
  // The cursor at mid-run, through its layer's own replot (as the mouse moves it): its buffer
  // drawn, the cursor on the screen.
  const double t = plots.scene.trajectory->duration() / 2;
  plot.setCursorTime(t);
  const QImage withCursor = plot.plot()->grab().toImage().convertToFormat(QImage::Format_RGB32);
  EXPECT_EQ(plot.buffersDrawn(), 2);
  EXPECT_GT(differing(rest, withCursor, 0), 50) << "the cursor is not shown";
  // And after a full replot.
  EXPECT_EQ(differing(withCursor, screen(plot), 0), 0);
  EXPECT_EQ(plot.buffersDrawn(), 2);
  // Hidden again: the picture at rest, pixel for pixel (nothing left of the cursor in its
  // buffer, which is no longer cleared).
  plot.setCursorTime(std::nan(""));
  const QImage hidden = plot.plot()->grab().toImage().convertToFormat(QImage::Format_RGB32);
  EXPECT_EQ(plot.buffersDrawn(), 1);
  EXPECT_EQ(differing(rest, hidden, 0), 0);
  EXPECT_EQ(differing(rest, screen(plot), 0), 0);

  // The workspace's moving parts have a buffer of their own, drawn with the static one.
  PlotPanel& ws = plots.workspace;
  const QImage wsRest = screen(ws);
  EXPECT_EQ(ws.buffersDrawn(), 2) << "the static layers and the moving parts";
  // The mechanism at another time (the cursor of a time plot moves it): another picture, and
  // back at rest the same one.
  ws.setCursorTime(0.05);
  EXPECT_GT(differing(wsRest, screen(ws), 0), 50);
  EXPECT_EQ(ws.buffersDrawn(), 2);
  ws.setCursorTime(std::nan(""));
  EXPECT_EQ(differing(wsRest, screen(ws), 0), 0);
}

}  // namespace
}  // namespace fivebar::ui::test
