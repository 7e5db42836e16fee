#pragma once
// The vectorial velocity error as a locus, the paper's Fig. 13: (xdot_ref - xdot) of every mode
// during one part of the trajectory, against the direction of that part's reference path
// (dashed). Errors along the dashed line keep the path (eq. 18, 22); errors across it distort.

#include <vector>

#include "ui/plots/plot_panel.h"

class QCPCurve;
class QComboBox;

namespace fivebar::ui {

class VelocityLocusPlot : public PlotPanel {
  Q_OBJECT

 public:
  explicit VelocityLocusPlot(QWidget* parent = nullptr);

  void setScene(const PlotScene& scene) override;
  void appendRows(int lane, size_t from, size_t to) override;
  void fitAll() override;
  void setCursorTime(double t) override;
  /// The part shown (0-based), -1 for the whole run.
  int part() const;

 protected:
  QString cursorText(double x, double y) const override;

 private:
  /// New curves; `withData`: filled with the lanes' rows so far (a change of the part).
  void rebuild(bool withData);
  bool inPart(const Trace::Row& r) const;

  QComboBox* part_ = nullptr;
  std::vector<QCPCurve*> loci_;
  std::vector<Vec2> lastKept_;
  QCPCurve* direction_ = nullptr;
  QCPCurve* markers_ = nullptr;
  Vec2 dir_ = Vec2::UnitX();
};

}  // namespace fivebar::ui
