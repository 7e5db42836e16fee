#pragma once
// The studio's main window: the parameters panel (left), the workspace with the mechanism
// (centre) and the plots of the paper's Fig. 6 and 9-14 as dock widgets; a toolbar for the run
// modes (instant / real time), presets and the modes to compare; the status bar with the
// real-time factor, the simulated time, the saturated axis and the harmonic-balance verdict.
//
// Model: StudioDocument (the ParamSet and its undo stack) is the document; SimulationWorker
// produces immutable StudyResults on a thread pool (newest request wins); RealtimeRunner steps
// simulations on a 60 Hz timer; the plots only draw what they are given (PlotSceneBuilder).
// The window wires these together and runs them; its parts live elsewhere: the docks, actions,
// menus and toolbars in main_window_layout.cpp, the files and settings in DocumentFiles, the
// status bar in StudioStatusBar, the controller's run on the plots in ControllerLane.

#include <QMainWindow>
#include <QMap>
#include <memory>
#include <string>
#include <vector>

#include "ui/document_files.h"
#include "ui/model/study.h"

class QAction;
class QActionGroup;
class QComboBox;
class QDockWidget;
class QMenu;

namespace fivebar::ui {

class ActuationPlot;
class ComparisonPlot;
class ControllerLane;
class ControllerLink;
class DistortionPlot;
class LessonSession;
class PresentationMode;
class LinkPanel;
class NyquistPlot;
class ParamPanel;
class PlotPanel;
class GovernorAction;
class PositionPlot;
class RealtimeRunner;
class SimulationWorker;
class StudioDocument;
class StudioStatusBar;
class SweepPanel;
class MetricsTable;
class TelemetryOverlay;
class VelocityLocusPlot;
class WorkspacePlot;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  enum class RunMode { Instant, Realtime };

  explicit MainWindow(StudioOptions options = {}, QWidget* parent = nullptr);
  ~MainWindow() override;

  StudioDocument* document() const { return doc_; }
  ParamPanel* paramPanel() const { return panel_; }
  SimulationWorker* worker() const { return worker_; }
  RealtimeRunner* runner() const { return runner_; }
  const std::vector<PlotPanel*>& plots() const { return plots_; }
  PlotPanel* plot(const QString& id) const;
  /// The dock of a plot (null for the workspace, the central widget).
  QDockWidget* plotDock(const QString& id) const { return docks_.value(id); }
  /// Teaching (issue #16): the lesson pane's session and the presentation mode.
  LessonSession* lesson() const { return lesson_; }
  PresentationMode* presentation() const { return presentation_; }
  /// A lesson began or ended: the actions that would touch the user's file follow.
  void setLessonActions(bool inLesson);
  WorkspacePlot* workspacePlot() const { return workspace_; }
  ComparisonPlot* comparisonPlot() const { return comparison_; }
  NyquistPlot* nyquistPlot() const { return nyquist_; }
  /// The link to a fivebar-controller, its panel, and the controller's run as a plot lane.
  ControllerLink* controllerLink() const { return link_; }
  LinkPanel* linkPanel() const { return linkPanel_; }
  TelemetryOverlay* telemetryOverlay() const { return overlay_; }
  /// The Sweep panel (issue #18) and the table of the modes' absolute metrics.
  SweepPanel* sweepPanel() const { return sweepPanel_; }
  MetricsTable* metricsTable() const { return metricsTable_; }
  /// Brings the Sweep panel's tab to the front.
  void showSweepPanel();
  /// Brings the link panel's tab to the front.
  void showLinkPanel();
  /// The plot lane of the controller's run (-1: none on screen).
  int controllerLane() const;
  /// Rows of the controller's run handed to the plots.
  size_t controllerRowsShown() const;

  /// The study on screen (instant mode), null before the first.
  StudyPtr currentStudy() const { return study_; }
  /// Number of studies shown so far.
  int studiesShown() const { return studiesShown_; }
  RunMode runMode() const { return runMode_; }
  void setRunMode(RunMode m);
  /// The modes compared (toolbar check boxes), in allModes() order.
  std::vector<std::string> selectedModes() const;
  void setSelectedModes(const std::vector<std::string>& modes);

  /// Opens a parameter file; on failure shows the error (naming the field) and returns false.
  bool openFile(const QString& path, QString* error = nullptr);
  bool saveFile(const QString& path, QString* error = nullptr);
  /// Writes one CSV per mode on screen (real time: the runs so far): <base>-<mode>.csv.
  /// Returns the files.
  QStringList exportTraces(const QString& basePath, QString* error = nullptr);
  /// Writes the parameter set for a real controller (json, c, octave, yaml).
  bool exportParameters(const QString& path, const QString& format, QString* error = nullptr);
  /// Applies a preset ("paper", "mild", "severe", "nosat") as one undo step.
  void applyPreset(const QString& name);
  /// Starts an instant run of the document now.
  void rerun();

  /// The last run message of the status bar ("4 modes simulated in 23 ms (analysis 5 ms)",
  /// "saturated diverged at t = 1.234 s").
  QString runMessage() const;
  QString statusSaturation() const;
  QString statusVerdict() const;
  QString statusRealtime() const;

  /// The default arrangement of the docks for the window's current size.
  void applyDefaultLayout();

  /// The orphaned autosaves were offered (or there is no autosave): start-up is complete.
  bool restoreOffered() const;
  /// What the user was told about the autosaves (kept aside, not written).
  QStringList autosaveNotices() const;
  /// This instance's autosave file (empty when autosave is off or has no lock).
  QString autosavePath() const;

 signals:
  /// A study is on screen: every plot has its data (the replots are queued).
  void studyShown();

 protected:
  void closeEvent(QCloseEvent* event) override;
  /// Re-applies the default layout when the width class changes, until the user moves a dock.
  void resizeEvent(QResizeEvent* event) override;
  /// At the first show, the two columns' default layout built again (see the .cpp).
  void showEvent(QShowEvent* event) override;

 private:
  /// A lesson step or presentation mode arranges the docks itself (and restores the layout it
  /// found when it ends): the default layout waits for it.
  bool docksArrangedElsewhere() const;
  // main_window_layout.cpp
  void buildDocks();
  QDockWidget* addPlotDock(PlotPanel* plot, const QString& title);
  void buildActions();
  void buildMenus();
  void buildToolbars();
  void showShortcuts();
  // ui/lesson/teaching_menus.cpp: File > Open lesson…, View > Presentation, Help > Lessons.
  void addTeachingMenus(QMenu* file, QMenu* view, QMenu* help);
  /// Leaves the presentation mode and the lesson (the user's set, layout and views back).
  void leaveTeaching();
  void showAbout();

  void onParamsChanged(const QString& field);
  void onStudyFinished(StudyPtr result);
  /// keepView: the same study again with the controller's lane changed (no refit, no new
  /// studyShown()).
  void showStudy(const StudyPtr& result, bool keepView = false);
  void showAnalysis(const StudyResult& r, bool toPlot = true);
  void configureRealtime();
  void buildRealtimeScene(bool keepView);
  void onRealtimeFrame();
  /// The scene on screen again, with the controller's lane as it is now.
  void rebuildScene();
  void updateRunActions();
  void updateTitle();
  void updateStatusSaturation();
  /// The focus mode's trace on screen (real time: so far), null if none.
  const Trace* focusTrace() const;
  void requestRun();
  void restoreSettings();
  void saveSettings();

  StudioOptions options_;
  StudioDocument* doc_ = nullptr;
  SimulationWorker* worker_ = nullptr;
  RealtimeRunner* runner_ = nullptr;
  DocumentFiles* files_ = nullptr;
  StudioStatusBar* status_ = nullptr;
  ParamPanel* panel_ = nullptr;

  WorkspacePlot* workspace_ = nullptr;
  ActuationPlot* actuation_ = nullptr;
  DistortionPlot* distortion_ = nullptr;
  PositionPlot* positions_ = nullptr;
  VelocityLocusPlot* locus_ = nullptr;
  NyquistPlot* nyquist_ = nullptr;
  ComparisonPlot* comparison_ = nullptr;
  std::vector<PlotPanel*> plots_;
  QMap<QString, QDockWidget*> docks_;
  QDockWidget* paramsDock_ = nullptr;
  QDockWidget* historyDock_ = nullptr;
  QDockWidget* linkDock_ = nullptr;
  QDockWidget* sweepDock_ = nullptr;
  QDockWidget* metricsDock_ = nullptr;
  SweepPanel* sweepPanel_ = nullptr;
  MetricsTable* metricsTable_ = nullptr;
  ControllerLink* link_ = nullptr;
  TelemetryOverlay* overlay_ = nullptr;
  LinkPanel* linkPanel_ = nullptr;
  ControllerLane* ctlLane_ = nullptr;
  LessonSession* lesson_ = nullptr;
  PresentationMode* presentation_ = nullptr;
  // The default layout (main_window_layout.cpp): its width class (-1: none yet), whether the
  // user changed it since, and the guards of its re-application.
  int layoutClass_ = -1;
  bool layoutCustomised_ = false;
  bool shownOnce_ = false;  ///< the default layout applied again at the first show
  bool applyingLayout_ = false;
  bool relayoutQueued_ = false;

  StudyPtr study_;
  std::shared_ptr<const analysis::AnalysisResult> analysis_;
  QString analysisError_;
  int studiesShown_ = 0;
  RunMode runMode_ = RunMode::Instant;
  std::vector<size_t> appended_;  // real time: rows handed to the plots, per lane
  std::vector<bool> laneDone_;

  // actions
  QAction* openAct_ = nullptr;
  QAction* saveAct_ = nullptr;
  QAction* saveAsAct_ = nullptr;
  QAction* quitAct_ = nullptr;
  QAction* undoAct_ = nullptr;
  QAction* redoAct_ = nullptr;
  QAction* instantAct_ = nullptr;
  QAction* realtimeAct_ = nullptr;
  QAction* rerunAct_ = nullptr;
  QAction* playAct_ = nullptr;
  QAction* stepAct_ = nullptr;
  QAction* resetAct_ = nullptr;
  GovernorAction* governorAct_ = nullptr;  ///< governor.enabled
  QActionGroup* speedGroup_ = nullptr;
  QMap<std::string, QAction*> modeActs_;
  QComboBox* speedCombo_ = nullptr;
  QComboBox* presetCombo_ = nullptr;
};

}  // namespace fivebar::ui
