#include "ui/plots/pixel_decimation.h"

#include <qcustomplot.h>
#include <algorithm>
#include <climits>
#include <cmath>

namespace fivebar::ui {

std::optional<std::vector<int>> pixelDecimation(const std::vector<double>& keys,
                                                const std::vector<double>& values,
                                                const QCPAxis& keyAxis) {
  const int n = static_cast<int>(std::min(keys.size(), values.size()));
  if (n < 2 || keyAxis.axisRect()->width() <= 1) return std::nullopt;
  // The visible samples as QCPGraph::getVisibleDataBounds finds them: one beyond each end.
  const QCPRange range = keyAxis.range();
  int b = static_cast<int>(std::lower_bound(keys.begin(), keys.begin() + n, range.lower) -
                           keys.begin());
  if (b > 0) --b;
  int e = static_cast<int>(std::upper_bound(keys.begin(), keys.begin() + n, range.upper) -
                           keys.begin());
  if (e < n) ++e;
  if (e - b < 2) return std::nullopt;
  // From here on the arithmetic of QCPGraph::getOptimizedLineData (QCustomPlot 2.1), step by
  // step: which samples it reads decides the pixels, so any difference would show.
  const auto k = [&](int i) { return keys[static_cast<size_t>(i)]; };
  const auto v = [&](int i) { return values[static_cast<size_t>(i)]; };
  const double keyPixelSpan = qAbs(keyAxis.coordToPixel(k(b)) - keyAxis.coordToPixel(k(e - 1)));
  if (!(2 * keyPixelSpan + 2 < static_cast<double>(INT_MAX))) return std::nullopt;
  const int maxCount = int(2 * keyPixelSpan + 2);
  if (e - b < maxCount) return std::nullopt;  // no adaptive sampling: every sample is drawn
  const int reversedFactor = keyAxis.pixelOrientation();
  const int reversedRound = reversedFactor == -1 ? 1 : 0;
  double start = keyAxis.pixelToCoord(int(keyAxis.coordToPixel(k(b)) + reversedRound));
  double eps =
      qAbs(start - keyAxis.pixelToCoord(keyAxis.coordToPixel(start) + 1.0 * reversedFactor));
  const bool epsVariable = keyAxis.scaleType() == QCPAxis::stLogarithmic;
  std::vector<int> out;
  out.reserve(static_cast<size_t>(4 * keyPixelSpan + 8));
  int first = b, lo = b, hi = b, count = 1;
  // A column of two samples or more is drawn from its first, smallest, largest and last
  // sample: all four are kept (as four entries even where they coincide, so the kept series
  // has at least as many samples as the graph's threshold for sampling it).
  const auto close = [&](int last) {
    if (count >= 2) {
      int idx[4] = {first, lo, hi, last};
      std::sort(idx, idx + 4);
      out.insert(out.end(), idx, idx + 4);
    } else {
      out.push_back(first);
    }
  };
  for (int i = b + 1; i < e; ++i) {
    if (k(i) < start + eps) {
      if (v(i) < v(lo))
        lo = i;
      else if (v(i) > v(hi))
        hi = i;
      ++count;
    } else {
      close(i - 1);
      first = lo = hi = i;
      count = 1;
      start = keyAxis.pixelToCoord(int(keyAxis.coordToPixel(k(i)) + reversedRound));
      if (epsVariable)
        eps =
            qAbs(start - keyAxis.pixelToCoord(keyAxis.coordToPixel(start) + 1.0 * reversedFactor));
    }
  }
  close(e - 1);
  // The kept series must still be sampled by the graph (else it would draw every kept sample).
  if (static_cast<int>(out.size()) < maxCount) return std::nullopt;
  return out;
}

DecimatedSeries::DecimatedSeries(QCPGraph* graph, std::vector<double> keys,
                                 std::vector<double> values)
    : DecimatedSeries(graph, std::make_shared<const std::vector<double>>(std::move(keys)),
                      std::move(values)) {}

DecimatedSeries::DecimatedSeries(QCPGraph* graph, std::shared_ptr<const std::vector<double>> keys,
                                 std::vector<double> values)
    : graph_(graph), keys_(std::move(keys)), values_(std::move(values)) {}

void DecimatedSeries::update() {
  const QCPAxis* ax = graph_->keyAxis();
  if (!ax) return;
  const std::vector<double> grid{ax->range().lower,
                                 ax->range().upper,
                                 ax->coordToPixel(ax->range().lower),
                                 ax->coordToPixel(ax->range().upper),
                                 static_cast<double>(ax->pixelOrientation()),
                                 static_cast<double>(ax->scaleType())};
  if (grid == grid_ && shown_ >= 0) return;
  grid_ = grid;
  const std::vector<double>& keys = *keys_;
  const auto kept = graph_->adaptiveSampling() ? pixelDecimation(keys, values_, *ax) : std::nullopt;
  QVector<QCPGraphData> data;
  if (kept) {
    data.reserve(static_cast<int>(kept->size()));
    for (const int i : *kept)
      data.append(QCPGraphData(keys[static_cast<size_t>(i)], values_[static_cast<size_t>(i)]));
  } else {
    data.reserve(static_cast<int>(keys.size()));
    for (size_t i = 0; i < keys.size() && i < values_.size(); ++i)
      data.append(QCPGraphData(keys[i], values_[i]));
  }
  shown_ = static_cast<int>(data.size());
  graph_->data()->set(data, true);
}

}  // namespace fivebar::ui
