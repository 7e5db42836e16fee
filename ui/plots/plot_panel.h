#pragma once
// Base of every plot of the studio: a QCustomPlot (zoom with the wheel, pan by dragging,
// double-click to fit, click a legend entry to hide a curve), a header row for the plot's own
// controls, a cursor that reads values under the mouse, and export to PNG, PDF and SVG.
// Plots only draw what they are given (PlotScene, trace rows); they compute nothing of the
// control problem. qcustomplot.h is included only by the .cpp files.

#include <QFont>
#include <QString>
#include <QWidget>
#include <cmath>
#include <vector>

#include "ui/plots/plot_scene.h"

class QCustomPlot;
class QCPAbstractItem;
class QCPAxis;
class QCPAxisRect;
class QCPGraph;
class QCPItemText;
class QCPItemStraightLine;
class QCPItemTracer;
class QHBoxLayout;
class QMouseEvent;
class QToolButton;

namespace fivebar::ui {

class PlotPanel : public QWidget {
  Q_OBJECT

 public:
  PlotPanel(QString id, QString title, QWidget* parent = nullptr);
  ~PlotPanel() override;

  const QString& id() const { return id_; }
  const QString& title() const { return title_; }
  QCustomPlot* plot() const { return plot_; }

  /// A new run: drop the old curves and set up one per lane.
  virtual void setScene(const PlotScene& scene);
  /// Rows [from, to) of lane `lane` are new (the trace is the lane's).
  virtual void appendRows(int lane, size_t from, size_t to) = 0;
  /// Lane `lane` ended (its metrics are final).
  virtual void laneFinished(int lane) { (void)lane; }
  /// Real time: the lanes reached simulated time t; scroll.
  virtual void followTime(double t) { (void)t; }
  /// Fit the view to everything drawn.
  virtual void fitAll() = 0;
  /// A time under the mouse in some plot (NaN: none): show the cursor there.
  virtual void setCursorTime(double t);
  /// Lane `lane` ended with `metrics`: updates the scene and calls laneFinished().
  void finishLane(int lane, const Metrics& metrics);
  /// Replots (queued: several requests in one event-loop pass draw once). A hidden plot (a
  /// background tab) replots when it is shown.
  void redraw();
  /// Replots now (benchmarks, exports).
  void redrawNow();
  /// Real time: whether the last frame changed what the plot shows (plots that only change
  /// when a lane ends are not redrawn every frame).
  virtual bool changedByFrame() const { return true; }
  /// Real time: redraws what a frame changed (plots with a static background redraw only
  /// their moving layer).
  virtual void redrawFrame() { redraw(); }
  /// Number of replots done so far.
  long replotCount() const { return replots_; }
  /// Number of replots that reached the screen: the widget painted after the replot drew its
  /// layers (what the user sees; the redraw benchmarks count these).
  long drawnCount() const { return drawn_; }
  /// Paint buffers the widget's last paint drew (tests: a buffer whose layers hold nothing
  /// visible, the cursor's at rest, is neither cleared nor drawn).
  int buffersDrawn() const;

  /// Writes the plot to `path`; the format follows the suffix (png, pdf, svg). `size` empty:
  /// the plot's current size. The exported picture carries the plot's title.
  bool exportImage(const QString& path, QString* error = nullptr, QSize size = {});

  const PlotScene& scene() const { return scene_; }

  /// The view was set from outside (a lesson's axis ranges): equal-axes plots stop refitting
  /// on resize (until Fit or a double-click); false: they fit again.
  void holdView(bool hold = true) { autoFit_ = !hold; }
  bool viewHeld() const { return !autoFit_; }

 signals:
  /// A replot reached the screen (drawnCount() counted it): emitted after the paint.
  void drawnOnScreen();
  /// The mouse is over time t of a time axis (NaN when it left).
  void timeHovered(double t);

 protected:
  QHBoxLayout* header() const { return header_; }
  /// An item that outlives scenes (setScene removes every other item): a static background
  /// whose rendering is cached, e.g. the scaled workspace picture.
  void keepItem(QCPAbstractItem* item) { keptItems_.push_back(item); }
  /// Marks the plot as a time plot: the x axis of each axis rect is time, hovering emits
  /// timeHovered and the cursor shows every graph's value at t.
  void setTimeAxis(bool on) { timeAxis_ = on; }
  /// Pointer position -> plot coordinates shown by the cursor for non-time plots.
  virtual QString cursorText(double x, double y) const;
  /// The unit of a value axis in the cursor text.
  QString axisUnit(QCPAxis* axis) const;

  // ---- drawing helpers ----
  /// The point sizes of the axes' tick labels, their labels and the legend at scale 1.
  static constexpr int kTickLabelPt = 8, kAxisLabelPt = 9, kLegendPt = 8;
  void styleAxisRect(QCPAxisRect* rect) const;
  /// Scales the fonts of every axis (tick labels, labels) and of the legend to `scale` times
  /// their sizes above (a plot enlarged in a floating dock); the legend is wrapped again.
  /// False when they already had that scale.
  bool setFontScale(double scale);
  /// `f` at `pt` points.
  static QFont withPointSize(QFont f, double pt) {
    f.setPointSizeF(pt);
    return f;
  }
  QCPGraph* addLaneGraph(QCPAxis* key, QCPAxis* value, int lane, const QString& name,
                         Qt::PenStyle style, double width, bool legend = true);
  QPen lanePen(int lane, double width) const;
  /// Fits `box` into rect with equal scaling of its x and y axes (1 m = 1 m).
  void fitEqual(QCPAxisRect* rect, double x0, double x1, double y0, double y1);
  /// Applies equal scaling to the rect (after a resize).
  void keepEqual(QCPAxisRect* rect);
  void setEqualAxes(QCPAxisRect* rect) { equalRect_ = rect; }
  /// Equal-axes plots: fit again on every resize (until the user zooms or pans).
  void setAutoFit(bool on) { autoFit_ = on; }
  bool autoFitting() const { return autoFit_; }
  /// Moves the legend out of the plot into a row above it, its entries side by side (wrapped
  /// to the width).
  void setLegendOnTop();
  void updateLegendWrap();
  /// The lane's legend name: its label, "(diverged)" once it diverged.
  QString laneName(int lane) const;
  /// Lanes to fit the view to: the finished non-diverged ones (all, if none of them is).
  std::vector<bool> lanesToFit() const;
  /// Drops the points of a polyline that lie within `tolerance` of the line through their
  /// neighbours (Douglas-Peucker): straight stretches cost two points to draw.
  static std::vector<Vec2> simplified(const std::vector<Vec2>& line, double tolerance);
  /// Index of the trace row at time t of lane (clamped), -1 when empty.
  long rowAt(int lane, double t) const;
  static double nan() { return std::nan(""); }

  PlotScene scene_;

 private:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void showEvent(QShowEvent* event) override;
  void onMouseMove(QMouseEvent* event);
  void onLeave();
  void showTimeCursor(double t);
  void hideCursor();

  QString id_, title_;
  QCustomPlot* plot_ = nullptr;
  QHBoxLayout* header_ = nullptr;
  bool timeAxis_ = false;
  QCPAxisRect* equalRect_ = nullptr;
  bool autoFit_ = true;  // equal-axes plots refit on resize until the user zooms or pans
  std::vector<QCPItemStraightLine*> cursorLines_;
  std::vector<QCPItemText*> cursorTexts_;
  std::vector<QCPItemTracer*> tracers_;
  QCPItemText* pointText_ = nullptr;
  std::vector<QCPAbstractItem*> keptItems_;
  long replots_ = 0;
  long drawn_ = 0;
  bool awaitingPaint_ = false;  ///< a replot drew the layers; its paint is still to come
  bool legendOnTop_ = false;
  bool legendDirty_ = true;
  int legendWidth_ = -1, legendItems_ = -1;
  bool dirty_ = false;
};

}  // namespace fivebar::ui
