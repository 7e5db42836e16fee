#pragma once
// Nyquist plot / harmonic balance, the paper's Fig. 6 and eq. (15), (16): the loci -L_v(jw) of
// every analyzed mode in the velocity view (the loop around the saturation, velocity loop only)
// and the full view (position loop closed too), the locus -1/N(u^) of the saturation's
// describing function, the intersections (predicted limit cycles; filled: stable by the Loeb
// criterion, open: unstable), and where on -1/N the running simulation got: u^ = max |u_i|
// reached, relative to u_max.

#include <memory>
#include <vector>

#include "core/analysis/analysis.hpp"
#include "ui/plots/plot_panel.h"

class QCheckBox;
class QCPCurve;
class QCPTextElement;

namespace fivebar::ui {

class NyquistPlot : public PlotPanel {
  Q_OBJECT

 public:
  explicit NyquistPlot(QWidget* parent = nullptr);

  void setScene(const PlotScene& scene) override;
  void appendRows(int lane, size_t from, size_t to) override;
  void laneFinished(int lane) override;
  void fitAll() override;
  bool changedByFrame() const override;

  /// The analysis to draw (null: none, `error` says why). `redraw` false: only keep it, the
  /// next setScene() draws it.
  void setAnalysis(std::shared_ptr<const analysis::AnalysisResult> a, const QString& error = {},
                   bool rebuildNow = true);
  const analysis::AnalysisResult* analysis() const { return analysis_.get(); }
  /// u^/u_max reached by lane (NaN before any data).
  double reachedAmplitude(int lane) const;
  bool sampledLoci() const;

 signals:
  /// The user asked for the sampled loci (they need a new analysis).
  void sampledLociToggled(bool on);

 protected:
  QString cursorText(double x, double y) const override;

 private:
  void rebuild();
  void updateMarkers();
  /// Before each replot: every font grown with the plot (a floated, enlarged Nyquist: tick
  /// labels, axis labels, legend, the -1/N ticks, the caption; up to 1.6 times), the caption
  /// wrapped to the plot's width, the reached-amplitude label kept inside the axis rect.
  void layoutTexts();
  QString captionRaw_;  // the caption before wrapping

  std::shared_ptr<const analysis::AnalysisResult> analysis_;
  QString error_;
  QCheckBox* velocity_ = nullptr;
  QCheckBox* full_ = nullptr;
  QCheckBox* sampled_ = nullptr;
  std::vector<double> reached_;  // per lane: max |u_i| so far (m/s^2)
  std::vector<double> drawn_;    // per lane: the amplitude the markers show
  mutable bool rebuilt_ = true;
  QCPCurve* reachedCurve_ = nullptr;
  QCPTextElement* caption_ = nullptr;  // the harmonic-balance verdicts, below the plot
  std::vector<QCPCurve*> loci_;
};

}  // namespace fivebar::ui
