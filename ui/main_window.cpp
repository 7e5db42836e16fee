#include "ui/main_window.h"
#include "core/params/presets.hpp"

#include <QAction>
#include <QActionGroup>
#include <QCloseEvent>
#include <QComboBox>
#include <QFileInfo>
#include <QSettings>
#include <QStatusBar>
#include <QStyle>
#include <algorithm>

#include "ui/link/controller_lane.h"
#include "ui/link/link_panel.h"
#include "ui/model/divergence.h"
#include "ui/model/mode_style.h"
#include "ui/model/param_fields.h"
#include "ui/model/realtime_runner.h"
#include "ui/model/simulation_worker.h"
#include "ui/model/studio_document.h"
#include "ui/plots/comparison_plot.h"
#include "ui/plots/nyquist_plot.h"
#include "ui/plots/plot_scene_builder.h"
#include "ui/plots/velocity_locus_plot.h"
#include "ui/plots/workspace_plot.h"
#include "ui/widgets/metrics_table.h"
#include "ui/widgets/param_panel.h"
#include "ui/widgets/studio_status_bar.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

}  // namespace

MainWindow::MainWindow(StudioOptions options, QWidget* parent)
    : QMainWindow(parent), options_(std::move(options)) {
  setObjectName("FivebarStudio");
  setWindowIcon(QIcon(":/icons/fivebar-studio.svg"));
  doc_ = new StudioDocument(this);
  worker_ = new SimulationWorker(this);
  runner_ = new RealtimeRunner(this);
  // Connected before the panels connect theirs: a change starts its study (on the worker's
  // threads) before the panels show it. (Until the status bar exists, no change is acted on,
  // as when this connection was made just after it.)
  connect(doc_, &StudioDocument::paramsChanged, this, [this](const QString& field) {
    if (status_) onParamsChanged(field);
  });

  buildDocks();
  files_ = new DocumentFiles(this, doc_, options_, plots_, [this] {
    // Real time: the lanes' traces so far; instant: the current study.
    DocumentFiles::NamedTraces traces;
    if (runMode_ == RunMode::Realtime) {
      for (const auto& l : runner_->lanes())
        if (l.sim)
          traces.push_back(
              {l.mode, &l.sim->trace(), false, static_cast<long>(l.sim->trace().size())});
    } else if (study_) {
      for (const auto& r : study_->runs)
        if (r.error.empty()) traces.push_back({r.mode, r.trace.get(), r.decimated, r.samples});
    }
    return traces;
  });
  buildActions();
  buildMenus();
  buildToolbars();
  status_ = new StudioStatusBar(statusBar(), runner_);

  connect(doc_, &StudioDocument::modifiedChanged, this, &MainWindow::updateTitle);
  connect(doc_, &StudioDocument::filePathChanged, this, &MainWindow::updateTitle);
  connect(files_, &DocumentFiles::wrote, status_,
          [this](const QString& text) { status_->setRunMessage(text, false); });
  connect(files_, &DocumentFiles::autosaveProblem, this, [this](const QString& text) {
    statusBar()->showMessage(text.section('\n', 0, 0), 30000);
  });
  connect(worker_, &SimulationWorker::finished, this, &MainWindow::onStudyFinished);
  connect(worker_, &SimulationWorker::started, this, [this] {
    if (runMode_ == RunMode::Instant)
      status_->showProgress(tr("Simulating %1 modes…").arg(selectedModes().size()));
  });
  connect(runner_, &RealtimeRunner::lanesReset, this, [this] { buildRealtimeScene(false); });
  connect(runner_, &RealtimeRunner::frame, this, &MainWindow::onRealtimeFrame);
  connect(runner_, &RealtimeRunner::stateChanged, this, &MainWindow::updateRunActions);
  connect(runner_, &RealtimeRunner::runFinished, status_, &StudioStatusBar::showRealtimeFinished);
  for (PlotPanel* p : plots_)
    for (PlotPanel* other : plots_)
      if (p != other) connect(p, &PlotPanel::timeHovered, other, &PlotPanel::setCursorTime);
  connect(nyquist_, &NyquistPlot::sampledLociToggled, this, [this] { requestRun(); });
  connect(ctlLane_, &ControllerLane::sceneOutdated, this, &MainWindow::rebuildScene);
  connect(linkPanel_, &LinkPanel::uploadRefused, this,
          [this](const QStringList& fields, const QStringList& messages) {
            for (int i = 0; i < fields.size(); ++i)
              if (!fields[i].isEmpty())
                panel_->showRunError(fields[i], tr("the controller: %1").arg(messages.value(i)));
          });

  // The default layout is built once, for the width the window is shown at: a layout built for
  // a wider window would keep its least width (1336 px for two columns) as the window's.
  resize(options_.initialSize.isValid() ? options_.initialSize : QSize(1600, 960));
  if (options_.useSettings)
    restoreSettings();
  else
    applyDefaultLayout();
  files_->beginAutosave();
  updateTitle();
  updateRunActions();
  requestRun();
}

MainWindow::~MainWindow() {
  runner_->pause();
  worker_->cancel();
  worker_->waitForIdle();
}

// ---- document and runs ---------------------------------------------------------------------

PlotPanel* MainWindow::plot(const QString& id) const {
  for (PlotPanel* p : plots_)
    if (p->id() == id) return p;
  return nullptr;
}

int MainWindow::controllerLane() const {
  return ctlLane_->lane();
}
size_t MainWindow::controllerRowsShown() const {
  return ctlLane_->rowsShown();
}

std::vector<std::string> MainWindow::selectedModes() const {
  std::vector<std::string> out;
  for (const auto& m : allModes())
    if (modeActs_.value(name(m)) && modeActs_.value(name(m))->isChecked()) out.push_back(name(m));
  return out;
}

void MainWindow::setSelectedModes(const std::vector<std::string>& modes) {
  for (const auto& m : allModes()) {
    QAction* a = modeActs_.value(name(m));
    const QSignalBlocker block(a);
    a->setChecked(std::find(modes.begin(), modes.end(), name(m)) != modes.end());
  }
  if (runMode_ == RunMode::Instant)
    requestRun();
  else
    configureRealtime();
}

void MainWindow::onParamsChanged(const QString&) {
  if (!doc_->inLesson()) files_->autosave();  // a lesson's sets are not the user's
  updateTitle();
  if (runMode_ == RunMode::Instant) {
    requestRun();
  } else {
    configureRealtime();  // keeps playing if it was
  }
}

void MainWindow::requestRun() {
  SimulationWorker::Options o;
  o.sampledLoci = nyquist_->sampledLoci();
  o.analysisModes = selectedModes();
  // A slider dragged: the study on its way is shown, the newest position runs after it.
  o.coalesce = runMode_ == RunMode::Instant;
  if (runMode_ == RunMode::Instant) {
    if (selectedModes().empty()) {
      status_->setRunMessage(tr("No mode selected: tick at least one under Compare"), true);
      return;
    }
    worker_->submit(doc_->params(), selectedModes(), o);
  } else if (!o.analysisModes.empty()) {
    worker_->submit(doc_->params(), {}, o);  // the analysis only
  }
}

void MainWindow::rerun() {
  requestRun();
}

void MainWindow::setRunMode(RunMode m) {
  if (m == runMode_) return;
  runMode_ = m;
  instantAct_->setChecked(m == RunMode::Instant);
  realtimeAct_->setChecked(m == RunMode::Realtime);
  if (m == RunMode::Instant) {
    runner_->pause();
    requestRun();
  } else {
    worker_->cancel();
    configureRealtime();
  }
  updateRunActions();
}

void MainWindow::onStudyFinished(StudyPtr result) {
  if (!result) return;
  if (runMode_ == RunMode::Realtime) {
    if (result->runs.empty()) showAnalysis(*result);
    return;
  }
  if (result->runs.empty()) return;
  showStudy(result);
}

void MainWindow::showAnalysis(const StudyResult& r, bool toPlot) {
  analysis_ = r.analysis;
  analysisError_ = q(r.analysisError);
  if (toPlot) {
    nyquist_->setAnalysis(analysis_, analysisError_);
    nyquist_->fitAll();
    nyquist_->redraw();
  }
  status_->showVerdict(analysis_.get(), analysisError_, name(doc_->params().anti_windup.mode));
}

void MainWindow::showStudy(const StudyPtr& result, bool keepView) {
  study_ = result;
  const StudyResult& r = *result;
  if (!keepView) panel_->clearRunErrors();
  PlotScene scene = PlotSceneBuilder::study(r);
  ctlLane_->addTo(scene);
  nyquist_->setAnalysis(r.analysis, q(r.analysisError), false);  // drawn by its setScene below
  for (PlotPanel* p : plots_) {
    p->setScene(scene);
    for (size_t l = 0; l < r.runs.size(); ++l)
      if (scene.lanes[l].trace) p->appendRows(static_cast<int>(l), 0, scene.lanes[l].trace->size());
    ctlLane_->showRows(p);
    for (size_t l = 0; l < scene.lanes.size(); ++l)
      if (scene.lanes[l].finished) p->laneFinished(static_cast<int>(l));
  }
  showAnalysis(r, false);  // the Nyquist plot has it already
  metricsTable_->setStudy(r);
  for (PlotPanel* p : plots_) {
    if (!keepView) p->fitAll();
    p->redraw();
  }
  if (keepView) return;

  // The run message: errors first, then divergences, then the timing.
  QStringList problems, details;
  std::vector<std::pair<QString, Metrics>> diverged;
  if (!r.error.empty()) {
    const QString msg = friendlyError(q(r.error));
    problems << msg;
    if (!r.errorField.empty()) panel_->showRunError(q(r.errorField), msg);
  }
  for (const ModeRun& run : r.runs) {
    if (!run.error.empty() && run.error != r.error) {
      problems << modeLabel(run.mode) + ": " + friendlyError(q(run.error));
      if (!run.errorField.empty())
        panel_->showRunError(q(run.errorField), friendlyError(q(run.error)));
    } else if (run.diverged()) {
      diverged.emplace_back(modeLabel(run.mode), run.metrics);
      details << modeLabel(run.mode) + ": " + q(run.metrics.reason);
    }
  }
  if (!diverged.empty()) problems << divergenceMessage(diverged);  // why each run stopped
  if (problems.isEmpty())
    status_->setRunMessage(tr("%1 modes simulated in %2 ms (analysis %3 ms)")
                               .arg(r.runs.size())
                               .arg(r.elapsedMs, 0, 'f', 0)
                               .arg(r.analysisMs, 0, 'f', 0),
                           false);
  else
    status_->setRunMessage(problems.join(QStringLiteral("  ·  ")), true);
  if (!details.isEmpty()) status_->setRunDetails(details.join('\n'));
  updateStatusSaturation();
  updateRunActions();
  ++studiesShown_;
  emit studyShown();
}

void MainWindow::rebuildScene() {
  if (runMode_ == RunMode::Realtime) {
    if (runner_->lanes().empty()) return;
    buildRealtimeScene(true);
  } else if (study_) {
    showStudy(study_, true);
  }
}

void MainWindow::configureRealtime() {
  const bool wasPlaying = runner_->playing();
  runner_->configure(doc_->params(), selectedModes());  // -> lanesReset: buildRealtimeScene
  requestRun();
  if (wasPlaying) runner_->play();
}

void MainWindow::buildRealtimeScene(bool keepView) {
  if (runMode_ != RunMode::Realtime) return;
  const auto& lanes = runner_->lanes();
  PlotScene scene = PlotSceneBuilder::realtime(doc_->params(), lanes);
  appended_.assign(lanes.size(), 0);
  laneDone_.assign(lanes.size(), false);
  ctlLane_->addTo(scene);
  const int ctl = ctlLane_->lane();
  for (PlotPanel* p : plots_) {
    p->setScene(scene);
    ctlLane_->showRows(p);
    if (ctl >= 0 && scene.lanes[static_cast<size_t>(ctl)].finished) p->laneFinished(ctl);
    if (!keepView && (p == workspace_ || p == locus_ || p == nyquist_ || p == comparison_))
      p->fitAll();
  }
  if (analysis_) nyquist_->setAnalysis(analysis_, analysisError_);
  if (keepView) {
    onRealtimeFrame();  // the local lanes' rows so far, into the new scene
    return;
  }
  QStringList problems;
  for (const auto& l : lanes)
    if (!l.error.empty()) problems << modeLabel(l.mode) + ": " + friendlyError(q(l.error));
  status_->setRunMessage(problems.isEmpty() ? tr("Real time: ready at t = 0 (Space plays, . steps)")
                                            : problems.join("  ·  "),
                         !problems.isEmpty());
}

void MainWindow::onRealtimeFrame() {
  const auto& lanes = runner_->lanes();
  if (runMode_ != RunMode::Realtime || appended_.size() != lanes.size()) return;
  for (size_t l = 0; l < lanes.size(); ++l) {
    if (!lanes[l].sim) continue;
    const size_t n = lanes[l].sim->trace().size();
    if (n > appended_[l]) {
      for (PlotPanel* p : plots_) p->appendRows(static_cast<int>(l), appended_[l], n);
      appended_[l] = n;
    }
    if (lanes[l].sim->done() && !laneDone_[l]) {
      laneDone_[l] = true;
      const Metrics m = lanes[l].sim->metrics();
      for (PlotPanel* p : plots_) p->finishLane(static_cast<int>(l), m);
    }
  }
  const double t = runner_->simTime();
  for (PlotPanel* p : plots_) {
    p->followTime(t);
    if (p->changedByFrame()) p->redrawFrame();
  }
  status_->showFrame(name(doc_->params().anti_windup.mode), focusTrace());
}

QString MainWindow::runMessage() const {
  return status_->runMessage();
}
QString MainWindow::statusRealtime() const {
  return status_->realtimeText(runMode_ == RunMode::Realtime);
}
QString MainWindow::statusSaturation() const {
  return status_->saturation();
}
QString MainWindow::statusVerdict() const {
  return StudioStatusBar::verdictText(analysis_.get(), analysisError_,
                                      name(doc_->params().anti_windup.mode));
}

const Trace* MainWindow::focusTrace() const {
  const std::string& focus = name(doc_->params().anti_windup.mode);
  const Trace* trace = nullptr;
  if (runMode_ == RunMode::Realtime) {
    for (const auto& l : runner_->lanes())
      if (l.mode == focus && l.sim) trace = &l.sim->trace();
  } else if (study_) {
    const int i = runIndex(*study_, focus);
    if (i >= 0) trace = study_->runs[static_cast<size_t>(i)].trace.get();
  }
  return trace;
}

void MainWindow::updateStatusSaturation() {
  const std::string& focus = name(doc_->params().anti_windup.mode);
  const std::array<double, 2>* axisTimes = nullptr;
  if (runMode_ == RunMode::Instant && study_) {
    const int i = runIndex(*study_, focus);
    if (i >= 0) axisTimes = &study_->runs[static_cast<size_t>(i)].axisSaturation;
  }
  status_->showSaturation(focus, focusTrace(), runMode_ == RunMode::Realtime,
                          doc_->params().controller.Ts, axisTimes);
}

void MainWindow::updateRunActions() {
  const bool rt = runMode_ == RunMode::Realtime;
  const bool playing = runner_->playing();
  // Only when it changes: the style draws the icon anew at each call (0.16 ms a study), and a
  // changed action updates every menu and tool button showing it.
  if (playAct_->property("playing") != QVariant(playing)) {
    playAct_->setIcon(
        style()->standardIcon(playing ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
    playAct_->setText(playing ? tr("&Pause") : tr("&Play"));
    playAct_->setProperty("playing", playing);
  }
  stepAct_->setEnabled(!playing);
  resetAct_->setEnabled(rt);
  status_->showRunState(rt, study_ && study_->trajectory ? study_->trajectory->duration() : 0.0);
}

void MainWindow::updateTitle() {
  const QString name =
      doc_->filePath().isEmpty() ? tr("untitled") : QFileInfo(doc_->filePath()).fileName();
  setWindowTitle(tr("%1%2 — FIVEBAR Anti-Windup Studio")
                     .arg(name, doc_->modified() ? QStringLiteral(" *") : QString()));
}

void MainWindow::applyPreset(const QString& presetName) {
  // Presets are named partial sets of the core (core/params/presets.cpp), the same as
  // `fivebar params --preset NAME`.
  const Preset* preset = findPreset(presetName.toStdString());
  if (!preset) return;
  ParamSet p;
  try {
    p = fivebar::applyPreset(doc_->params(), preset->name);
  } catch (const ParamError& e) {
    statusBar()->showMessage(
        tr("Preset %1 not applied: %2").arg(presetName, QString::fromUtf8(e.what())), 8000);
    return;
  }
  const QString label = tr("Preset: %1").arg(QString::fromStdString(preset->title));
  doc_->change(p, label);
}

// ---- files and settings --------------------------------------------------------------------

bool MainWindow::restoreOffered() const {
  return !options_.autosave || !options_.offerRestore || files_->restoreOffered();
}
QStringList MainWindow::autosaveNotices() const {
  return files_->autosaveNotices();
}
QString MainWindow::autosavePath() const {
  const Autosave* a = files_->autosaveFiles();
  return a && a->active() ? a->autosavePath() : QString();
}

bool MainWindow::openFile(const QString& path, QString* error) {
  return files_->openFile(path, error);
}
bool MainWindow::saveFile(const QString& path, QString* error) {
  return files_->saveFile(path, error);
}
QStringList MainWindow::exportTraces(const QString& basePath, QString* error) {
  return files_->exportTraces(basePath, error);
}
bool MainWindow::exportParameters(const QString& path, const QString& format, QString* error) {
  return files_->exportParameters(path, format, error);
}

void MainWindow::closeEvent(QCloseEvent* event) {
  leaveTeaching();  // the user's set, layout and views first: those are what is kept
  if (!files_->confirmDiscard()) {
    event->ignore();
    return;
  }
  runner_->pause();
  worker_->cancel();
  if (options_.useSettings) saveSettings();
  files_->cleanExit();
  event->accept();
}

void MainWindow::restoreSettings() {
  QSettings s;
  const bool haveLayout = s.contains("window/state");
  if (s.contains("window/geometry")) restoreGeometry(s.value("window/geometry").toByteArray());
  applyDefaultLayout();
  if (haveLayout) {
    restoreState(s.value("window/state").toByteArray());
    layoutCustomised_ = true;  // the user's arrangement, kept at any width
  }
  files_->restoreLastParams(s);
  if (s.contains("run/modes")) {
    std::vector<std::string> modes;
    for (const QString& m : s.value("run/modes").toStringList()) modes.push_back(m.toStdString());
    for (const auto& m : allModes()) {
      const QSignalBlocker block(modeActs_[name(m)]);
      modeActs_[name(m)]->setChecked(std::find(modes.begin(), modes.end(), name(m)) != modes.end());
    }
  }
  const double speed = s.value("run/speed", 1.0).toDouble();
  runner_->setSpeed(speed);
  speedCombo_->setCurrentIndex(std::max(0, speedCombo_->findData(speed)));
  panel_->setLinkedUmax(s.value("ui/linkUmax", true).toBool());
}

void MainWindow::saveSettings() {
  QSettings s;
  s.setValue("window/geometry", saveGeometry());
  s.setValue("window/state", saveState());
  files_->saveLastParams(s);
  QStringList modes;
  for (const auto& m : selectedModes()) modes << q(m);
  s.setValue("run/modes", modes);
  s.setValue("run/speed", runner_->speed());
  s.setValue("ui/linkUmax", panel_->linkedUmax());
}

}  // namespace fivebar::ui
