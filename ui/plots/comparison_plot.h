#pragma once
// The comparison of the paper's Fig. 14: one group of bars per metric of section V (d_max,
// Delta_A, lateral distortion, |delta xdot|_max, |delta|_max, cycle time, time in saturation),
// one bar per mode, normalized to a chosen mode.

#include <vector>

#include "ui/plots/plot_panel.h"

class QComboBox;
class QCPTextElement;

namespace fivebar::ui {

class ComparisonPlot : public PlotPanel {
  Q_OBJECT

 public:
  explicit ComparisonPlot(QWidget* parent = nullptr);

  void setScene(const PlotScene& scene) override;
  void appendRows(int lane, size_t from, size_t to) override;
  void laneFinished(int lane) override;
  void fitAll() override;
  bool changedByFrame() const override {
    const bool changed = rebuilt_;
    rebuilt_ = false;
    return changed;
  }

  /// The mode the bars are normalized to (what the combo box asks for).
  QString normalizeTo() const;
  void setNormalizeTo(const QString& mode);
  /// The lane actually used (falls back when the chosen one diverged), -1 if none.
  int referenceLane() const { return refLane_; }
  /// The normalized value drawn for metric m of lane l (NaN when there is none).
  double barValue(int lane, int metric) const;

  /// Bars taller than this are clipped (their label shows the value).
  static constexpr double kCap = 3.0;

 protected:
  QString cursorText(double x, double y) const override;

 private:
  void rebuild();
  /// Tick labels: the metric, and (when there is room) the reference's absolute value.
  void updateTicks();
  void resizeEvent(QResizeEvent* event) override;
  QComboBox* norm_ = nullptr;
  QCPTextElement* caption_ = nullptr;  // what the bars are normalized to, below the plot
  bool valuesInTicks_ = true;
  mutable bool rebuilt_ = true;  // since the last real-time frame
  int refLane_ = -1;
  std::vector<std::vector<double>> values_;  // [lane][metric]
  std::vector<bool> finishedAtBuild_;        // [lane]: finished when the bars were built
  double width_ = 0.2;
};

/// Labels of the metrics for axes ("d_max", "Δ_A", ...).
QString prettyMetricLabel(const std::string& name);
/// `v` with `digits` significant digits, a power of ten typeset on one line with Unicode
/// superscripts: 13500 -> "1.35·10⁴", 2e-5 -> "2·10⁻⁵" (plain between 10⁻³ and 10⁴).
QString numberWithPowerOfTen(double v, int digits);
/// "⁴", "⁻⁵".
QString superscript(int n);

}  // namespace fivebar::ui
