#pragma once
// Dense time series decimated to the pixel grid before QCustomPlot sees them. A QCPGraph with
// adaptive sampling draws, of every pixel column of its key axis, only the first sample, the
// smallest and the largest value and the last sample (QCPGraph::getOptimizedLineData). The
// decimation keeps exactly those samples (real ones, in time order), grouped into columns by
// the same arithmetic on the same axis, so the graph draws the same line, pixel for pixel, from
// a few samples per column instead of the whole run (a 5 000-sample run in a 230 px wide plot:
// ~900 instead of 5 000). The grid changes with the view (zoom, pan, resize, export size):
// DecimatedSeries keeps the whole series and decimates again after each layout that moved it.

#include <memory>
#include <optional>
#include <vector>

class QCPAxis;
class QCPGraph;

namespace fivebar::ui {

/// The indices (ascending; an index may repeat) of the samples (keys ascending) that `keyAxis`'s
/// adaptive sampling draws in its current geometry, the one sample beyond each end of the
/// visible range included; nullopt when the graph would draw every sample anyway (fewer than
/// two a pixel, or a layout not done yet): then it is to be given them all.
std::optional<std::vector<int>> pixelDecimation(const std::vector<double>& keys,
                                                const std::vector<double>& values,
                                                const QCPAxis& keyAxis);

/// One graph's whole series, given to the graph decimated to its key axis's pixel grid.
class DecimatedSeries {
 public:
  DecimatedSeries(QCPGraph* graph, std::vector<double> keys, std::vector<double> values);
  /// The keys shared by the series of one run (its times).
  DecimatedSeries(QCPGraph* graph, std::shared_ptr<const std::vector<double>> keys,
                  std::vector<double> values);
  /// After a layout: decimates again if the key axis's range or pixel span changed.
  void update();
  QCPGraph* graph() const { return graph_; }
  /// Samples the graph holds now.
  int shown() const { return shown_; }

 private:
  QCPGraph* graph_;
  std::shared_ptr<const std::vector<double>> keys_;
  std::vector<double> values_;
  std::vector<double> grid_;  // lower, upper, their pixels, orientation: the last decimation's
  int shown_ = -1;
};

}  // namespace fivebar::ui
