#pragma once
// The workspace, the paper's Fig. 8 and 9: the region where the pose is valid (FiveBar::poseOk)
// and its boundary, the reference path, the actual path of every mode, and the mechanism drawn
// to scale (motors A_i, cranks to the elbows B_i, rods to E) at the current time of the focus
// mode (real time) or at the time under the mouse. x and y are scaled equally.

#include <QPixmap>
#include <vector>

#include "ui/plots/plot_panel.h"

class QCPCurve;
class QCPItemPixmap;
class QComboBox;

namespace fivebar::ui {

class WorkspacePlot : public PlotPanel {
  Q_OBJECT

 public:
  explicit WorkspacePlot(QWidget* parent = nullptr);

  void setScene(const PlotScene& scene) override;
  void appendRows(int lane, size_t from, size_t to) override;
  void laneFinished(int lane) override;
  void followTime(double t) override;
  void fitAll() override;
  void setCursorTime(double t) override;
  void redrawFrame() override;

  enum class View { Mechanism, Path, Workspace };
  void setView(View v);
  /// The time at which the mechanism is drawn (NaN: none).
  double mechanismTime() const { return mechTime_; }

 private:
  void drawMechanism(double t);
  double defaultTime() const;
  int mechanismLane() const;

  QComboBox* view_ = nullptr;
  // The shaded workspace, rendered once per geometry (a cached pixmap is a plain blit per
  // frame, where a colour map would be rescaled every replot).
  QPixmap region_;
  const WorkspaceBoundary* regionOf_ = nullptr;
  QCPItemPixmap* shade_ = nullptr;  // kept across scenes (keepItem)
  const WorkspaceBoundary* shadeOf_ = nullptr;
  std::vector<QCPCurve*> paths_;  // per lane
  std::vector<Vec2> lastKept_;    // per lane: decimation
  QCPCurve* links_ = nullptr;     // A0 - B0 - E - B1 - A1
  QCPCurve* joints_ = nullptr;    // B0, B1
  QCPCurve* motors_ = nullptr;    // A0, A1
  QCPCurve* effector_ = nullptr;  // E
  QCPCurve* markers_ = nullptr;   // every lane's position at the cursor time
  QCPCurve* diverged_ = nullptr;  // where lanes diverged
  struct Box {
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    bool operator==(const Box&) const = default;
  };
  Box fitBox() const;
  // The view of the last full replot: while it holds, a frame redraws only the moving layer.
  Box lastFit_;
  QRectF drawnRange_;
  QSize drawnSize_;
  double liveTime_ = std::nan("");
  double hoverTime_ = std::nan("");
  double mechTime_ = std::nan("");
};

}  // namespace fivebar::ui
