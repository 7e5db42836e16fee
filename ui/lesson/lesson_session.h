#pragma once
// A lesson in the studio (issue #16): opens a lesson in the Lesson dock and walks its steps.
// Opening a step applies its parameters (lesson::applyStep on the lesson base set, as the
// document's lesson set: the user's set, file and undo history are kept aside untouched), the
// modes compared, the plots shown (the first largest, the others hidden), their views (axis
// ranges once the step's run is on screen; the focus mode) and the annotations (an arrow, a
// label, a band; removed when the step changes). The checks are evaluated on a worker thread
// (lesson::evaluateChecks), cancelled when the step changes. An exercise covers the plots with
// "Predict first" and hides the checks until it is answered. Leaving restores the user's set,
// the modes, the layout and the plots' views.

#include <QByteArray>
#include <QFutureWatcher>
#include <QMap>
#include <QObject>
#include <QPointer>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "core/lesson/lesson.hpp"

class QCPAbstractItem;
class QDockWidget;
class QShortcut;

namespace fivebar::ui {

class ExerciseCover;
class LessonPane;
class MainWindow;
class PlotPanel;

class LessonSession : public QObject {
  Q_OBJECT

 public:
  explicit LessonSession(MainWindow* window);
  ~LessonSession() override;

  /// Opens `l` at step `step` (0-based); a lesson already open is replaced (the user's own set
  /// stays aside). False (and why, naming the step and field) when the step's set is refused.
  bool open(const lesson::Lesson& l, int step = 0, QString* error = nullptr);
  /// A built-in lesson by id ("01-windup", or "windup"), or a lesson file.
  bool openNameOrFile(const QString& nameOrFile, int step = 0, QString* error = nullptr);
  /// Leaves the lesson (no-op when none is open).
  void close();

  bool active() const { return lesson_ != nullptr; }
  const lesson::Lesson* currentLesson() const { return lesson_.get(); }
  int step() const { return step_; }
  int stepCount() const { return lesson_ ? static_cast<int>(lesson_->steps.size()) : 0; }
  /// Opens step `index` (0-based) of the open lesson.
  bool goTo(int index, QString* error = nullptr);
  void next();
  void back();
  /// The step's parameters and views again (the student's changes dropped).
  void resetStep();

  /// The presentation mode shows the step's plots with its title as the caption (or, with no
  /// lesson, its own choice).
  void syncPresentation();

  /// The current step's exercise was answered (true when it has none).
  bool revealed() const { return revealed_; }
  /// Judges an answer (a choice's index, or a number in the exercise's unit) and reveals.
  bool answer(const QString& given);
  /// The checks of the current step: done, and their results.
  bool checksDone() const { return checksDone_; }
  const std::vector<lesson::CheckResult>& checkResults() const { return results_; }
  const QString& checksError() const { return checksError_; }
  /// The plots covered by "Predict first" now.
  QStringList coveredPlots() const;
  /// The cover of `plotId` (nullptr: none made yet); in presentation mode the first plot's
  /// cover carries the answer controls.
  ExerciseCover* cover(const QString& plotId) const;
  /// The annotations on screen now.
  int annotationCount() const;

  LessonPane* pane() const { return pane_; }
  QDockWidget* dock() const { return dock_; }

  /// Resolves a built-in id (exact, or without its "NN-" prefix); nullptr when none.
  static const lesson::Lesson* findBuiltin(const QString& name);
  /// The plots drawn with x and y equally scaled: a view's two ranges are both kept in sight.
  static bool equalAxes(const QString& plotId);

  /// The presentation caption of the current step (rich text; the file's strings escaped).
  QString caption() const;

 signals:
  void stepChanged(int step);
  void checksFinished();
  void closed();

 private:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void ensureDock();
  void enter();
  void arrangePlots(const lesson::Step& s);
  void applyViews();
  bool applyView(PlotPanel* p);
  void updateShortcuts();
  void clearAnnotations();
  void addAnnotations(const lesson::Step& s);
  void setCovers(bool on);
  void startChecks();
  void cancelChecks();
  void onStudyShown();

  MainWindow* w_;
  QDockWidget* dock_ = nullptr;
  LessonPane* pane_ = nullptr;
  std::shared_ptr<const lesson::Lesson> lesson_;
  int step_ = 0;
  ParamSet stepSet_;
  bool revealed_ = true;

  // Checks on a worker thread: the newest generation wins, older ones are cancelled.
  QFutureWatcher<void>* watcher_ = nullptr;
  std::shared_ptr<std::atomic<bool>> cancel_;
  int checkGen_ = 0;
  bool checksDone_ = false;
  std::vector<lesson::CheckResult> results_;
  QString checksError_;

  std::vector<QPointer<QCPAbstractItem>> annotations_;
  QMap<QString, QPointer<ExerciseCover>> covers_;
  QString verdict_;                          // the answer's verdict, for the presentation's caption
  std::vector<QShortcut*> shortcuts_;        // the pane's and the plots' (docked)
  std::vector<QShortcut*> windowShortcuts_;  // the window's, in presentation mode

  // The user's state kept aside while the lesson runs.
  std::vector<std::string> savedModes_;
  QByteArray savedLayout_;
  bool workspaceWasVisible_ = true;
  struct AxisView {
    QString plot;
    int rect = 0, axis = 0;
    double lo = 0, hi = 0;
  };
  std::vector<AxisView> savedViews_;
  bool restoreViewsPending_ = false;
  ParamSet userSet_;
};

}  // namespace fivebar::ui
