#pragma once
// The plot of a sweep (issue #18, Sweep panel): a line over the one swept parameter (1-D) or a
// heat map over the two (2-D, a QCPColorMap with its colour scale), for one metric. The
// divergence region is hatched, the region where the harmonic balance predicts a limit cycle
// (eq. 16) is outlined, points refused by a cross-field bound (T2 >= T1) are grey, and the
// document's current set is marked. Hovering shows a point's metrics; clicking a point asks to
// apply it (pointClicked). A swept parameter that changes no metric is named in a visible label
// (a flat direction, flatAxes()).

#include <QString>
#include <vector>

#include "ui/model/sweep_worker.h"
#include "ui/plots/plot_panel.h"

class QLabel;
class QCPColorMap;
class QCPColorScale;

namespace fivebar::ui {

class SweepPlot : public PlotPanel {
  Q_OBJECT

 public:
  explicit SweepPlot(QWidget* parent = nullptr);

  /// Draws `run` (null: empty), marking `current` (the document's set).
  void setRun(SweepRunPtr run, const ParamSet& current);
  /// Moves the marker of the current set.
  void setCurrent(const ParamSet& current);
  const SweepRunPtr& run() const { return run_; }

  void appendRows(int, size_t, size_t) override {}
  void fitAll() override;

  /// The grid point under a pixel of the plot widget, -1 when none (outside the grid).
  long pointAt(const QPointF& pixel) const;
  /// The pixel (plot widget coordinates) of the centre of grid point `index`.
  QPointF pixelOf(size_t index) const;
  /// The row of grid point `index`, null when it has none (skipped, or not run: cancelled).
  const tune::SweepRow* rowOf(size_t index) const;
  /// The values of the axes at grid point `index`.
  std::vector<double> valuesOf(size_t index) const;
  /// What hovering point `index` shows: its values, every metric with its unit, divergence and
  /// the harmonic-balance verdict.
  QString pointText(size_t index) const;

  /// Points drawn with a value (the line's points or the map's cells).
  int drawnPoints() const { return drawn_; }
  int hatchedPoints() const { return hatched_; }
  int outlinedPoints() const { return outlined_; }
  bool flatLabelVisible() const;
  QString flatLabelText() const;
  /// The colour scale's title (2-D), empty otherwise.
  QString colorScaleLabel() const;

 signals:
  /// A click on grid point `index` (one with a row).
  void pointClicked(qulonglong index);

 protected:
  QString cursorText(double x, double y) const override;

 private:
  void rebuild();
  void drawLine();
  void drawMap();
  void drawCurrent();
  /// Cell edges of axis k (n + 1, geometric for a log axis).
  std::vector<double> edges(size_t k) const;
  long cellOf(size_t k, double coord) const;

  SweepRunPtr run_;
  ParamSet current_;
  std::vector<std::vector<double>> values_;  // per axis
  std::vector<long> rowIndex_;               // per grid point: index into rows, -1
  QCPColorMap* map_ = nullptr;
  QCPColorScale* scale_ = nullptr;
  QLabel* flat_ = nullptr;
  QLabel* legendText_ = nullptr;
  int drawn_ = 0, hatched_ = 0, outlined_ = 0;
  QPointF pressPos_;
};

}  // namespace fivebar::ui
