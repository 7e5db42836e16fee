#pragma once
// The Sweep panel (issue #18): one or two parameters of the schema (numeric fields and pair
// elements, their ranges from the schema's bounds, defaults around the current value), N per
// axis, linear or log, a mode (or the document's) and a metric; Run sweeps on SweepWorker's
// thread with a progress bar and Cancel (the points done are kept). The result is drawn by
// SweepPlot; a click on a point applies it to the document as one undo step. Every result is
// kept in memory with the study it was made of (the document's set, by its hash): the results
// list re-shows any of them, and the newest sweep of a set is shown again when the document
// returns to that set (undo, reopening). Results export as CSV (tune::sweepCsv) and PNG/PDF,
// written atomically. Tune... opens the tuner over the chosen parameters (TuneDialog).

#include <QWidget>
#include <vector>

#include "ui/model/sweep_worker.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace fivebar::ui {

class StudioDocument;
class SweepPlot;

class SweepPanel : public QWidget {
  Q_OBJECT

 public:
  explicit SweepPanel(StudioDocument* doc, QWidget* parent = nullptr);
  ~SweepPanel() override;

  SweepWorker* worker() const { return worker_; }
  SweepPlot* sweepPlot() const { return plot_; }
  QComboBox* parameterPicker(int axis) const { return axes_[axis].path; }
  QPushButton* runButton() const { return run_; }
  QPushButton* cancelButton() const { return cancel_; }
  QProgressBar* progressBar() const { return progress_; }
  QComboBox* resultsList() const { return results_; }

  /// Sets axis `axis` (0 or 1; setting axis 1 turns the second axis on).
  void setAxis(int axis, const QString& path, double lo, double hi, int n, bool log);
  void setSecondAxis(bool on);
  /// "" for the document's own mode.
  void setMode(const QString& mode);
  void setMetric(const QString& metric);
  /// The "PATH=LO:HI:N[:log]" of axis i, as `fivebar sweep --vary` takes it.
  QString axisSpec(int axis) const;

  /// Starts a sweep of the document's set; false (and why) when refused or one runs.
  bool startSweep(QString* error = nullptr);
  void cancelSweep();
  bool running() const;
  /// Every sweep kept, oldest first; the one on screen.
  const std::vector<SweepRunPtr>& results() const { return kept_; }
  SweepRunPtr shown() const;
  /// Applies grid point `index` of the sweep on screen to the document (one undo step).
  bool applyPoint(size_t index);

  bool exportCsv(const QString& path, QString* error = nullptr) const;
  bool exportImage(const QString& path, QString* error = nullptr) const;

  /// The kept results at most (the oldest goes first).
  static constexpr int kKeep = 24;

 signals:
  void sweepFinished(fivebar::ui::SweepRunPtr run);

 private:
  struct AxisRow {
    QComboBox* path = nullptr;
    QDoubleSpinBox* lo = nullptr;
    QDoubleSpinBox* hi = nullptr;
    QSpinBox* n = nullptr;
    QCheckBox* log = nullptr;
  };
  QWidget* buildAxis(int i);
  void pickDefaults(int axis);
  void onFinished(const SweepRunPtr& run);
  void showRun(const SweepRunPtr& run);
  void onDocumentChanged();
  void updateButtons();
  void openTune();
  void exportCsvDialog();
  void exportImageDialog();

  StudioDocument* doc_;
  SweepWorker* worker_;
  SweepPlot* plot_;
  AxisRow axes_[2];
  QWidget* axis2Row_ = nullptr;
  QCheckBox* second_ = nullptr;
  QComboBox* mode_ = nullptr;
  QComboBox* metric_ = nullptr;
  QPushButton* run_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* tune_ = nullptr;
  QPushButton* csv_ = nullptr;
  QPushButton* image_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* status_ = nullptr;
  QComboBox* results_ = nullptr;
  std::vector<SweepRunPtr> kept_;
};

/// The schema paths a sweep can vary: Number fields and the elements of pairs ("[0]", "[1]"),
/// not the elements of lists.
QStringList sweepablePaths();
/// The tooltip of a path in the picker: its meaning, unit, bound, equation and, for a flat
/// direction such as anti_windup.T1, why it changes no metric.
QString sweepPathTooltip(const std::string& path);

}  // namespace fivebar::ui
