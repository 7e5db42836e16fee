#pragma once
// Tune... (issue #18): the tuner (tune::runTune, as `fivebar tune`) over the parameters chosen in
// the Sweep panel, with an objective (a metric or a weighted sum, "0.7*cycle_time+300*d_max"),
// constraints, the current scenario and optionally the presets' scenarios (robust tuning: the
// worst case is minimized). It runs on a thread of its own with a progress bar and Cancel; the
// result is compared with the current set side by side (every metric with its unit, in the
// current scenario) and can be applied to the document as one undo step.

#include <QDialog>
#include <QPointer>
#include <atomic>
#include <memory>
#include <optional>

#include "core/params/param_set.hpp"
#include "core/tune/optimizer.hpp"

class QCheckBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTableWidget;
class QThread;

namespace fivebar::ui {

class StudioDocument;

class TuneDialog : public QDialog {
  Q_OBJECT

 public:
  /// over: the dotted paths tuned; mode: "" for the document's.
  TuneDialog(StudioDocument* doc, const QStringList& over, const QString& mode,
             QWidget* parent = nullptr);
  ~TuneDialog() override;

  QLineEdit* objectiveEdit() const { return objective_; }
  QLineEdit* overEdit() const { return over_; }
  QLineEdit* constraintsEdit() const { return constraints_; }
  QSpinBox* budget() const { return budget_; }
  QPushButton* runButton() const { return run_; }
  QPushButton* cancelButton() const { return cancel_; }
  QPushButton* applyButton() const { return apply_; }
  QTableWidget* comparison() const { return table_; }
  /// The last result (none before the first run ends).
  const std::optional<tune::TuneResult>& result() const { return result_; }
  bool running() const { return busy_.load(); }
  /// Starts the tuner; false and why when the input is refused.
  bool start(QString* error = nullptr);
  void cancel() { cancel_flag_ = true; }
  /// Applies the tuned fields to the document (one undo step).
  bool applyResult();

 signals:
  void tuneFinished();

 private:
  struct Outcome;
  void onFinished(const std::shared_ptr<Outcome>& out);
  void join();

  StudioDocument* doc_;
  QString mode_;
  QLineEdit* over_ = nullptr;
  QLineEdit* objective_ = nullptr;
  QLineEdit* constraints_ = nullptr;
  std::vector<QCheckBox*> scenarios_;
  QSpinBox* budget_ = nullptr;
  QPushButton* run_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* apply_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* status_ = nullptr;
  QTableWidget* table_ = nullptr;
  QPointer<QThread> thread_;
  std::atomic<bool> busy_{false}, cancel_flag_{false}, pending_{false};
  std::atomic<long> done_{0}, budgetRuns_{0};
  std::optional<tune::TuneResult> result_;
  std::vector<std::string> tunedPaths_;
};

}  // namespace fivebar::ui
