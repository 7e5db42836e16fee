#pragma once
// Time plots (Fig. 10, 11, 12): one or more stacked axis rects sharing the time axis; each
// channel is one signal of the trace, drawn for every lane (or only the focus lane), plus the
// reference signals of the trajectory. In real time the time axis scrolls.

#include <QPen>
#include <QStringList>
#include <functional>
#include <memory>
#include <vector>

#include "ui/plots/plot_panel.h"

namespace fivebar::ui {

class DecimatedSeries;

class TimeSeriesPlot : public PlotPanel {
  Q_OBJECT

 public:
  using RowFn = std::function<double(const Trace::Row&)>;
  struct Channel {
    int rect = 0;
    RowFn value;
    QString suffix;  ///< appended to the lane label in the legend ("" = the label)
    Qt::PenStyle style = Qt::SolidLine;
    bool laneStyle = true;    ///< use the lane's pen style instead of `style`
    double width = 1.0;       ///< > 1 px takes Qt's slow stroker: keep dense curves at 1
    bool focusOnly = false;   ///< only the focus lane (or the first lane without one)
    bool othersOnly = false;  ///< only the lanes other than the focus lane
    QString name;             ///< non-empty: the legend name instead of the lane's label
    bool legend = true;
    QColor color;        ///< valid: this colour instead of the lane's
    bool extent = true;  ///< counts for the value range (limits do not)
  };

  TimeSeriesPlot(QString id, QString title, QStringList valueLabels, QWidget* parent = nullptr);
  ~TimeSeriesPlot() override;

  void setScene(const PlotScene& scene) override;
  void appendRows(int lane, size_t from, size_t to) override;
  void laneFinished(int lane) override;
  void followTime(double t) override;
  void fitAll() override;

  /// The axis rect of value label `rect` (in the layout or not).
  QCPAxisRect* axisRectAt(int rect) const { return rects_.at(static_cast<size_t>(rect)); }

  /// Seconds of simulated time visible while scrolling.
  static constexpr double kWindow = 0.6;
  /// How far a diverged lane may widen the value axis, in spans of the other curves.
  static constexpr double kDivergedSpan = 2.0;

 protected:
  void addChannel(Channel c) { channels_.push_back(std::move(c)); }
  void clearChannels() { channels_.clear(); }
  /// A reference signal drawn from the trajectory (black), in rect `rect`.
  void addReference(int rect, std::function<double(const fivebar::Reference&)> value, QString name,
                    bool legend = true, QPen pen = QPen(Qt::NoPen));
  void clearReferences() { refs_.clear(); }
  /// Symmetric extra span to keep visible in rect (e.g. the saturation limits).
  void setValueFloor(int rect, double lo, double hi);
  /// Rect `rect` always shows [lo, hi] (instead of following its data).
  void setFixedValueRange(int rect, double lo, double hi);
  /// Shows or hides rect `rect` (out of the layout: the others take its height; the last
  /// shown rect carries the time label). Call before setScene: a hidden rect gets no graphs.
  void setRectShown(int rect, bool shown);
  bool rectShown(int rect) const;
  /// The height of rect `rect` relative to the others (1 by default).
  void setRectStretch(int rect, double factor);
  /// Value labels for rects too low for the full ones (written upwards, they ran into the next
  /// rect's): one per rect, with the unit in brackets as the full ones (the cursor reads it).
  void setShortValueLabels(QStringList labels) { shortLabels_ = std::move(labels); }

 private:
  struct RefSignal {
    int rect;
    std::function<double(const fivebar::Reference&)> value;
    QString name;
    bool legend;
    QPen pen;  ///< Qt::NoPen: the reference's black dashes
  };
  void buildRects();
  int focus() const;

  QStringList valueLabels_;
  QStringList shortLabels_;
  std::vector<Channel> channels_;
  std::vector<RefSignal> refs_;
  std::vector<QCPAxisRect*> rects_;
  std::vector<std::vector<QCPGraph*>> graphs_;  // [channel][lane], null where not drawn
  // A finished scene's whole runs, given to their graphs decimated to the pixel grid.
  std::vector<std::unique_ptr<DecimatedSeries>> series_;
  using Extent = std::pair<double, double>;
  Extent extent(size_t rect) const;        // of the references and the lanes to fit
  std::vector<Extent> refSeen_;            // per rect: the references
  std::vector<std::vector<Extent>> seen_;  // per rect, per lane
  std::vector<Extent> floor_;
  std::vector<Extent> fixed_;    // per rect: a fixed value range (lo < hi) or none
  std::vector<bool> shown_;      // per rect
  std::vector<double> stretch_;  // per rect
  void layoutRects();
  Extent valueRange(size_t rect, double pad) const;
};

}  // namespace fivebar::ui
