// Dense series decimated to the pixel grid before QCustomPlot sees them (ui/plots/
// pixel_decimation): every kept sample is a real one, every pixel column keeps its first, last,
// smallest and largest sample, and the graph draws exactly the same pixels as from the whole
// series, at any size, zoom and pan.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include "tests/ui/ui_test_support.h"
#include "ui/model/mode_style.h"
#include "ui/plots/distortion_plot.h"
#include "ui/plots/pixel_decimation.h"
#include "ui/plots/plot_scene_builder.h"

namespace fivebar::ui::test {
namespace {

/// A dense series (20 000 samples of 0.25 ms): waves, noise, single-sample spikes, a flat stretch
/// and a ramp (columns where first, smallest, largest and last coincide).
void series(std::vector<double>& k, std::vector<double>& v, int n = 20000) {
  k.resize(static_cast<size_t>(n));
  v.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 31;
    const double t = 0.00025 * i;
    double y =
        std::sin(3 * t) + 0.4 * std::sin(170 * t) + 0.02 * (static_cast<double>(h % 1000) / 1000);
    if (h % 3001 == 5) y += 2.5;
    if (i > 6000 && i < 7000) y = 0.5;
    if (i > 12000 && i < 13000) y = 1e-4 * (i - 12000);
    k[static_cast<size_t>(i)] = t;
    v[static_cast<size_t>(i)] = y;
  }
}

struct TwoPlots {
  QCustomPlot full, decimated;
  QCPGraph* fullGraph;
  std::unique_ptr<DecimatedSeries> series_;
  TwoPlots(const std::vector<double>& k, const std::vector<double>& v, QSize size) {
    for (QCustomPlot* p : {&full, &decimated}) {
      p->resize(size);
      p->setAntialiasedElements(QCP::aePlottables);
      p->xAxis->setRange(k.front(), k.back());
      p->yAxis->setRange(-2, 4);
    }
    fullGraph = full.addGraph();
    fullGraph->setAdaptiveSampling(true);
    fullGraph->setData(QVector<double>(k.begin(), k.end()), QVector<double>(v.begin(), v.end()),
                       true);
    QCPGraph* g = decimated.addGraph();
    g->setAdaptiveSampling(true);
    series_ = std::make_unique<DecimatedSeries>(g, k, v);
    QObject::connect(&decimated, &QCustomPlot::afterLayout, [this] { series_->update(); });
    for (QCPGraph* gr : {fullGraph, g}) gr->setPen(QPen(modeStyle("awca").color, 1.0));
  }
  void setRange(double lo, double hi) {
    full.xAxis->setRange(lo, hi);
    decimated.xAxis->setRange(lo, hi);
  }
  /// Both rendered at `size` (the decimation follows the export's pixel grid).
  std::pair<QImage, QImage> render(QSize size) {
    return {full.toPixmap(size.width(), size.height()).toImage(),
            decimated.toPixmap(size.width(), size.height()).toImage()};
  }
};

TEST(PixelDecimation, KeepsRealSamplesAndEveryColumnsExtremes) {
  std::vector<double> k, v;
  series(k, v);
  QCustomPlot plot;
  plot.resize(300, 200);
  plot.xAxis->setRange(k.front(), k.back());
  plot.replot();  // the layout: the axis has its pixels
  const QCPAxis& ax = *plot.xAxis;
  const auto kept = pixelDecimation(k, v, ax);
  ASSERT_TRUE(kept.has_value());
  EXPECT_LT(kept->size(), k.size() / 4);
  EXPECT_TRUE(std::is_sorted(kept->begin(), kept->end()));
  EXPECT_EQ(kept->front(), 0);
  EXPECT_EQ(kept->back(), static_cast<int>(k.size()) - 1);
  // Per pixel column: the first, last, smallest and largest value of the whole series are kept.
  struct Col {
    double lo = 1e300, hi = -1e300;
    int first = -1, last = -1;
  };
  std::map<int, Col> whole, part;
  const auto add = [&](std::map<int, Col>& m, int i) {
    Col& c = m[static_cast<int>(ax.coordToPixel(k[static_cast<size_t>(i)]))];
    c.lo = std::min(c.lo, v[static_cast<size_t>(i)]);
    c.hi = std::max(c.hi, v[static_cast<size_t>(i)]);
    if (c.first < 0) c.first = i;
    c.last = i;
  };
  for (int i = 0; i < static_cast<int>(k.size()); ++i) add(whole, i);
  for (const int i : *kept) add(part, i);
  ASSERT_EQ(whole.size(), part.size());
  for (const auto& [px, c] : whole) {
    ASSERT_TRUE(part.count(px)) << px;
    EXPECT_EQ(part[px].lo, c.lo) << "column " << px;
    EXPECT_EQ(part[px].hi, c.hi) << "column " << px;
    EXPECT_EQ(part[px].first, c.first) << "column " << px;
    EXPECT_EQ(part[px].last, c.last) << "column " << px;
  }
}

TEST(PixelDecimation, TheCurveIsTheSameToThePixel) {
  std::vector<double> k, v;
  series(k, v);
  TwoPlots two(k, v, {300, 200});
  for (const QSize size : {QSize(300, 200), QSize(1200, 300), QSize(231, 157)}) {
    const auto [a, b] = two.render(size);
    ASSERT_FALSE(a.isNull());
    EXPECT_TRUE(a == b) << size.width() << "x" << size.height();
    EXPECT_LT(two.series_->shown(), static_cast<int>(k.size()) / 2) << size.width();
  }
  // Zoomed and panned: the samples beyond the range are dropped, the ones at its ends kept.
  two.setRange(1.234, 2.0);
  {
    const auto [a, b] = two.render({640, 240});
    EXPECT_TRUE(a == b);
  }
  two.setRange(4.1, 4.3);  // 800 samples over 600 px: drawn whole, not decimated
  {
    const auto [a, b] = two.render({640, 240});
    EXPECT_TRUE(a == b);
    EXPECT_GE(two.series_->shown(), static_cast<int>(k.size()));
  }
}

TEST(PixelDecimation, AStudyPlotDrawsTheSamePixelsAsFromTheWholeRun) {
  TestWindow tw;
  MainWindow& w = *tw.window;
  ASSERT_TRUE(waitFor([&] { return showsCurrent(w); }));
  const StudyPtr study = w.currentStudy();
  const PlotScene scene = PlotSceneBuilder::study(*study);
  DistortionPlot plot;
  drawScene(plot, scene);
  const QImage decimated = plot.plot()->toPixmap(420, 260).toImage();
  // The same graphs given every sample.
  int graphsDecimated = 0;
  for (int i = 0; i < plot.plot()->graphCount(); ++i) {
    QCPGraph* g = plot.plot()->graph(i);
    for (size_t l = 0; l < scene.lanes.size(); ++l) {
      if (!scene.lanes[l].trace || g->name() != scene.lanes[l].label) continue;
      graphsDecimated += g->data()->size() < static_cast<int>(scene.lanes[l].trace->size());
      QVector<double> t, d;
      for (const Trace::Row& r : scene.lanes[l].trace->rows) {
        t << r[kT];
        d << r[kD] * 1e3;
      }
      g->setData(t, d, true);
    }
  }
  EXPECT_GE(graphsDecimated, 1);
  QObject::disconnect(plot.plot(), &QCustomPlot::afterLayout, nullptr, nullptr);
  const QImage whole = plot.plot()->toPixmap(420, 260).toImage();
  EXPECT_TRUE(decimated == whole);
}

}  // namespace
}  // namespace fivebar::ui::test
