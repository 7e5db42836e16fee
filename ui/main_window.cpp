#include "ui/main_window.h"

#include <QActionGroup>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QStyle>
#include <QTimer>
#include <QToolBar>
#include <QUndoView>
#include <algorithm>
#include <set>

#include "core/common/error.hpp"
#include "core/io/export.hpp"
#include "core/io/param_json.hpp"
#include "ui/link/controller_link.h"
#include "ui/link/link_panel.h"
#include "ui/link/telemetry_overlay.h"
#include "ui/model/autosave.h"
#include "ui/model/mode_style.h"
#include "ui/model/param_fields.h"
#include "ui/model/realtime_runner.h"
#include "ui/model/simulation_worker.h"
#include "ui/model/studio_document.h"
#include "ui/plots/actuation_plot.h"
#include "ui/plots/comparison_plot.h"
#include "ui/plots/distortion_plot.h"
#include "ui/plots/nyquist_plot.h"
#include "ui/plots/position_plot.h"
#include "ui/plots/velocity_locus_plot.h"
#include "ui/plots/workspace_plot.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui {
namespace {

constexpr int kMaxRecent = 8;
const std::vector<std::string> kDefaultModes{"linear", "saturated", "awcs", "awca"};

QString q(const std::string& s) { return QString::fromStdString(s); }

QString formatTime(double t) { return QString::number(t, 'f', 3); }

}  // namespace

MainWindow::MainWindow(StudioOptions options, QWidget* parent) : QMainWindow(parent), options_(std::move(options)) {
  setObjectName("FivebarStudio");
  setWindowIcon(QIcon(":/icons/fivebar-studio.svg"));
  doc_ = new StudioDocument(this);
  worker_ = new SimulationWorker(this);
  runner_ = new RealtimeRunner(this);
  if (options_.autosave) autosave_ = std::make_unique<Autosave>(options_.autosaveDir);

  buildDocks();
  buildActions();
  buildMenus();
  buildToolbars();
  buildStatusBar();

  connect(doc_, &StudioDocument::paramsChanged, this, &MainWindow::onParamsChanged);
  connect(doc_, &StudioDocument::modifiedChanged, this, &MainWindow::updateTitle);
  connect(doc_, &StudioDocument::filePathChanged, this, &MainWindow::updateTitle);
  connect(worker_, &SimulationWorker::finished, this, &MainWindow::onStudyFinished);
  connect(worker_, &SimulationWorker::started, this, [this] {
    if (runMode_ == RunMode::Instant) messageLabel_->setText(tr("Simulating %1 modes…").arg(selectedModes().size()));
  });
  connect(runner_, &RealtimeRunner::lanesReset, this, &MainWindow::onRealtimeConfigured);
  connect(runner_, &RealtimeRunner::frame, this, &MainWindow::onRealtimeFrame);
  connect(runner_, &RealtimeRunner::stateChanged, this, &MainWindow::updateRunActions);
  connect(runner_, &RealtimeRunner::runFinished, this, [this] {
    QStringList parts;
    for (const auto& l : runner_->lanes())
      if (l.sim && l.sim->diverged()) parts << q(l.mode) + ": " + q(l.sim->divergeReason());
    setRunMessage(parts.isEmpty() ? tr("Real-time run finished at t = %1 s").arg(formatTime(runner_->simTime()))
                                  : parts.join(QStringLiteral("  ·  ")),
                  !parts.isEmpty());
  });
  for (PlotPanel* p : plots_)
    for (PlotPanel* other : plots_)
      if (p != other) connect(p, &PlotPanel::timeHovered, other, &PlotPanel::setCursorTime);
  connect(nyquist_, &NyquistPlot::sampledLociToggled, this, [this] { requestRun(); });
  ctlFlush_ = new QTimer(this);
  ctlFlush_->setSingleShot(true);
  ctlFlush_->setInterval(40);  // the controller's rows drawn at 25 Hz at most
  connect(ctlFlush_, &QTimer::timeout, this, &MainWindow::flushControllerRows);
  connect(overlay_, &TelemetryOverlay::runStarted, this, &MainWindow::rebuildScene);
  connect(overlay_, &TelemetryOverlay::rowsAppended, this, [this] {
    if (ctlLane_ >= 0 && !ctlFlush_->isActive()) ctlFlush_->start();
  });
  connect(overlay_, &TelemetryOverlay::runFinished, this, &MainWindow::onControllerRunFinished);
  connect(linkPanel_, &LinkPanel::overlayToggled, this, &MainWindow::rebuildScene);
  connect(linkPanel_, &LinkPanel::uploadRefused, this, [this](const QStringList& fields, const QStringList& messages) {
    for (int i = 0; i < fields.size(); ++i)
      if (!fields[i].isEmpty()) panel_->showRunError(fields[i], tr("the controller: %1").arg(messages.value(i)));
  });

  resize(1600, 960);
  if (options_.useSettings) restoreSettings();
  else applyDefaultLayout();
  if (autosave_) {
    if (options_.offerRestore) offerAutosaveRestore();
    autosave_->begin();
  }
  updateTitle();
  updateRunActions();
  requestRun();
}

MainWindow::~MainWindow() {
  runner_->pause();
  worker_->cancel();
  worker_->waitForIdle();
}

// ---- construction --------------------------------------------------------------------------

QDockWidget* MainWindow::addPlotDock(PlotPanel* plot, const QString& title) {
  auto* dock = new QDockWidget(title, this);
  dock->setObjectName("dock_" + plot->id());
  dock->setWidget(plot);
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                    QDockWidget::DockWidgetClosable);
  docks_[plot->id()] = dock;
  return dock;
}

void MainWindow::buildDocks() {
  setDockNestingEnabled(true);
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowNestedDocks | QMainWindow::AllowTabbedDocks |
                 QMainWindow::GroupedDragging);
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);
  setCorner(Qt::TopLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::TopRightCorner, Qt::RightDockWidgetArea);

  // Panels scroll vertically and take the dock's width.
  const auto scrolled = [](QWidget* w) {
    auto* scroll = new QScrollArea;
    scroll->setWidget(w);
    scroll->setWidgetResizable(true);
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    scroll->setFrameShape(QFrame::NoFrame);
    return scroll;
  };
  panel_ = new ParamPanel(doc_);
  QScrollArea* scroll = scrolled(panel_);
  paramsDock_ = new QDockWidget(tr("Parameters"), this);
  paramsDock_->setObjectName("dock_params");
  paramsDock_->setWidget(scroll);
  paramsDock_->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  scroll->setMinimumWidth(panel_->sizeHint().width() + 16);

  historyDock_ = new QDockWidget(tr("History"), this);
  historyDock_->setObjectName("dock_history");
  auto* history = new QUndoView(doc_->undoStack());
  history->setEmptyLabel(tr("<opened parameter set>"));
  historyDock_->setWidget(history);

  link_ = new ControllerLink(this);
  overlay_ = new TelemetryOverlay(link_, this);
  linkPanel_ = new LinkPanel(link_, overlay_, doc_);
  if (options_.useSettings) linkPanel_->restoreSettings();
  linkDock_ = new QDockWidget(tr("Controller link"), this);
  linkDock_->setObjectName("dock_link");
  linkDock_->setWidget(scrolled(linkPanel_));

  workspace_ = new WorkspacePlot;
  actuation_ = new ActuationPlot;
  distortion_ = new DistortionPlot;
  positions_ = new PositionPlot;
  locus_ = new VelocityLocusPlot;
  nyquist_ = new NyquistPlot;
  comparison_ = new ComparisonPlot;
  plots_ = {workspace_, actuation_, distortion_, positions_, locus_, nyquist_, comparison_};
  setCentralWidget(workspace_);
  addPlotDock(actuation_, tr("Actuation u, v (Fig. 11)"));
  addPlotDock(distortion_, tr("Distortion d (Fig. 12)"));
  addPlotDock(positions_, tr("Positions (Fig. 10)"));
  addPlotDock(locus_, tr("Velocity locus (Fig. 13)"));
  addPlotDock(nyquist_, tr("Nyquist (Fig. 6)"));
  addPlotDock(comparison_, tr("Comparison (Fig. 14)"));
}

void MainWindow::applyDefaultLayout() {
  for (QDockWidget* d : docks_) {
    removeDockWidget(d);
    d->setFloating(false);
    d->show();
  }
  removeDockWidget(paramsDock_);
  removeDockWidget(historyDock_);
  addDockWidget(Qt::LeftDockWidgetArea, paramsDock_);
  paramsDock_->show();
  addDockWidget(Qt::LeftDockWidgetArea, historyDock_);
  tabifyDockWidget(paramsDock_, historyDock_);
  historyDock_->hide();
  removeDockWidget(linkDock_);
  addDockWidget(Qt::LeftDockWidgetArea, linkDock_);
  tabifyDockWidget(paramsDock_, linkDock_);
  linkDock_->show();
  paramsDock_->raise();

  QDockWidget* act = docks_["actuation"];
  QDockWidget* dist = docks_["distortion"];
  QDockWidget* pos = docks_["positions"];
  QDockWidget* loc = docks_["velocity_locus"];
  QDockWidget* nyq = docks_["nyquist"];
  QDockWidget* cmp = docks_["comparison"];
  const int w = width();
  addDockWidget(Qt::BottomDockWidgetArea, cmp);
  addDockWidget(Qt::RightDockWidgetArea, act);
  const int panelW = std::clamp(paramsDock_->widget()->minimumWidth(), 300, 380);
  if (w >= 1600) {
    // Two columns of plots right of the workspace.
    splitDockWidget(act, nyq, Qt::Horizontal);
    splitDockWidget(act, dist, Qt::Vertical);
    splitDockWidget(dist, pos, Qt::Vertical);
    splitDockWidget(nyq, loc, Qt::Vertical);
    const int rest = w - panelW;
    const int col = static_cast<int>(rest * 0.31);
    resizeDocks({paramsDock_, act, nyq}, {panelW, col, col}, Qt::Horizontal);
    resizeDocks({act, dist, pos}, {1, 1, 1}, Qt::Vertical);
    resizeDocks({nyq, loc}, {1, 1}, Qt::Vertical);
  } else {
    // One column; plots share it as tabs.
    splitDockWidget(act, nyq, Qt::Vertical);
    tabifyDockWidget(act, pos);
    tabifyDockWidget(act, dist);
    tabifyDockWidget(nyq, loc);
    act->raise();
    nyq->raise();
    const int col = static_cast<int>((w - panelW) * 0.5);
    resizeDocks({paramsDock_, act}, {panelW, col}, Qt::Horizontal);
  }
  resizeDocks({cmp}, {static_cast<int>(height() * 0.30)}, Qt::Vertical);
}

void MainWindow::buildActions() {
  QStyle* st = style();
  openAct_ = new QAction(st->standardIcon(QStyle::SP_DialogOpenButton), tr("&Open…"), this);
  openAct_->setShortcut(QKeySequence::Open);
  openAct_->setToolTip(tr("Open a parameter set (Ctrl+O)"));
  connect(openAct_, &QAction::triggered, this, &MainWindow::openDialog);
  saveAct_ = new QAction(st->standardIcon(QStyle::SP_DialogSaveButton), tr("&Save"), this);
  saveAct_->setShortcut(QKeySequence::Save);
  saveAct_->setToolTip(tr("Save the parameter set (Ctrl+S)"));
  connect(saveAct_, &QAction::triggered, this, [this] { saveDialog(false); });
  saveAsAct_ = new QAction(tr("Save &As…"), this);
  saveAsAct_->setShortcut(QKeySequence::SaveAs);
  connect(saveAsAct_, &QAction::triggered, this, [this] { saveDialog(true); });
  quitAct_ = new QAction(tr("&Quit"), this);
  quitAct_->setShortcut(QKeySequence::Quit);
  connect(quitAct_, &QAction::triggered, this, &QWidget::close);

  undoAct_ = doc_->undoStack()->createUndoAction(this, tr("&Undo"));
  undoAct_->setShortcuts({QKeySequence(Qt::CTRL | Qt::Key_Z)});
  undoAct_->setIcon(st->standardIcon(QStyle::SP_ArrowBack));
  redoAct_ = doc_->undoStack()->createRedoAction(this, tr("&Redo"));
  redoAct_->setShortcuts({QKeySequence(Qt::CTRL | Qt::Key_Y), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)});
  redoAct_->setIcon(st->standardIcon(QStyle::SP_ArrowForward));

  auto* runGroup = new QActionGroup(this);
  instantAct_ = new QAction(tr("&Instant"), runGroup);
  instantAct_->setCheckable(true);
  instantAct_->setChecked(true);
  instantAct_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
  instantAct_->setToolTip(tr("Instant: every change re-simulates the whole scenario for every mode (Ctrl+1)"));
  realtimeAct_ = new QAction(tr("&Real time"), runGroup);
  realtimeAct_->setCheckable(true);
  realtimeAct_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
  realtimeAct_->setToolTip(tr("Real time: the simulation runs at the chosen speed, the mechanism moves (Ctrl+2)"));
  connect(instantAct_, &QAction::triggered, this, [this] { setRunMode(RunMode::Instant); });
  connect(realtimeAct_, &QAction::triggered, this, [this] { setRunMode(RunMode::Realtime); });

  rerunAct_ = new QAction(st->standardIcon(QStyle::SP_BrowserReload), tr("Re-&run"), this);
  rerunAct_->setShortcut(QKeySequence(Qt::Key_F5));
  rerunAct_->setToolTip(tr("Simulate again (F5)"));
  connect(rerunAct_, &QAction::triggered, this, [this] {
    if (runMode_ == RunMode::Instant) rerun();
    else configureRealtime();
  });
  playAct_ = new QAction(st->standardIcon(QStyle::SP_MediaPlay), tr("&Play"), this);
  playAct_->setShortcut(QKeySequence(Qt::Key_Space));
  playAct_->setShortcutContext(Qt::WindowShortcut);
  playAct_->setToolTip(tr("Play / pause the real-time run (Space)"));
  connect(playAct_, &QAction::triggered, this, [this] {
    if (runMode_ != RunMode::Realtime) setRunMode(RunMode::Realtime);
    if (runner_->finished()) configureRealtime();
    runner_->togglePlay();
  });
  stepAct_ = new QAction(st->standardIcon(QStyle::SP_MediaSkipForward), tr("&Step"), this);
  stepAct_->setShortcut(QKeySequence(Qt::Key_Period));
  stepAct_->setToolTip(tr("One controller sample of every mode (.)"));
  connect(stepAct_, &QAction::triggered, this, [this] {
    if (runMode_ != RunMode::Realtime) setRunMode(RunMode::Realtime);
    runner_->stepOnce();
  });
  resetAct_ = new QAction(st->standardIcon(QStyle::SP_MediaSkipBackward), tr("R&eset"), this);
  resetAct_->setShortcut(QKeySequence(Qt::Key_Home));
  resetAct_->setToolTip(tr("Back to t = 0 (Home)"));
  connect(resetAct_, &QAction::triggered, this, [this] {
    if (runMode_ == RunMode::Realtime) configureRealtime();
  });

  speedGroup_ = new QActionGroup(this);
  for (const auto& [label, speed] : std::vector<std::pair<QString, double>>{
           {tr("0.1×"), 0.1}, {tr("0.5×"), 0.5}, {tr("1×"), 1.0}, {tr("As fast as possible"), 0.0}}) {
    auto* a = new QAction(label, speedGroup_);
    a->setCheckable(true);
    a->setData(speed);
    a->setChecked(speed == 1.0);
    connect(a, &QAction::triggered, this, [this, speed] {
      runner_->setSpeed(speed);
      if (speedCombo_) speedCombo_->setCurrentIndex(speedCombo_->findData(speed));
    });
  }

  for (const auto& m : allModes()) {
    auto* a = new QAction(modeIcon(m), modeLabel(m), this);
    a->setCheckable(true);
    a->setChecked(std::find(kDefaultModes.begin(), kDefaultModes.end(), m) != kDefaultModes.end());
    a->setToolTip(tr("%1: %2").arg(modeLabel(m), modeStyle(m).description));
    a->setObjectName("mode_" + q(m));
    connect(a, &QAction::toggled, this, [this] {
      if (runMode_ == RunMode::Instant) requestRun();
      else configureRealtime();
    });
    modeActs_[m] = a;
  }
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(openAct_);
  recentMenu_ = file->addMenu(tr("Open &Recent"));
  file->addAction(saveAct_);
  file->addAction(saveAsAct_);
  file->addSeparator();
  QMenu* plotsMenu = file->addMenu(tr("Export &Plot"));
  for (PlotPanel* p : plots_) plotsMenu->addAction(p->title() + QStringLiteral("…"), this, [this, p] { exportPlotDialog(p); });
  file->addAction(tr("Export &All Plots…"), this, &MainWindow::exportAllPlotsDialog);
  auto* traces = file->addAction(tr("Export &Traces (CSV)…"), this, &MainWindow::exportTracesDialog);
  traces->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
  QMenu* exportMenu = file->addMenu(tr("&Export Parameters"));
  exportMenu->setToolTip(tr("The parameter set for a real controller"));
  for (const auto& [fmt, label] : std::vector<std::pair<QString, QString>>{{"c", tr("C header (.h)…")},
                                                                           {"octave", tr("Octave script (.m)…")},
                                                                           {"yaml", tr("ROS 2 parameters (.yaml)…")},
                                                                           {"json", tr("JSON with design (.json)…")}})
    exportMenu->addAction(label, this, [this, fmt] { exportParametersDialog(fmt); });
  file->addSeparator();
  file->addAction(quitAct_);
  rebuildRecentMenu();

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  edit->addAction(undoAct_);
  edit->addAction(redoAct_);
  edit->addSeparator();
  QMenu* presets = edit->addMenu(tr("&Presets"));
  for (const auto& [id, label] : std::vector<std::pair<QString, QString>>{{"paper", tr("The paper's experiment")},
                                                                          {"mild", tr("Mild (no saturation reached)")},
                                                                          {"severe", tr("Severe overload")},
                                                                          {"nosat", tr("No saturation (u_max huge)")}})
    presets->addAction(label, this, [this, id] { applyPreset(id); });
  edit->addAction(tr("Reset to &Defaults"), this, [this] {
    doc_->change(ParamSet{}, tr("Reset to defaults"));
  });

  QMenu* run = menuBar()->addMenu(tr("&Run"));
  run->addAction(instantAct_);
  run->addAction(realtimeAct_);
  run->addSeparator();
  run->addAction(rerunAct_);
  run->addAction(playAct_);
  run->addAction(stepAct_);
  run->addAction(resetAct_);
  QMenu* speed = run->addMenu(tr("&Speed"));
  speed->addActions(speedGroup_->actions());
  run->addSeparator();
  QMenu* modes = run->addMenu(tr("&Modes"));
  for (const auto& m : allModes()) modes->addAction(modeActs_[m]);

  viewMenu_ = menuBar()->addMenu(tr("&View"));
  viewMenu_->addAction(paramsDock_->toggleViewAction());
  viewMenu_->addAction(historyDock_->toggleViewAction());
  viewMenu_->addAction(linkDock_->toggleViewAction());
  for (QDockWidget* d : docks_) viewMenu_->addAction(d->toggleViewAction());
  viewMenu_->addSeparator();
  viewMenu_->addAction(tr("&Reset Layout"), this, &MainWindow::applyDefaultLayout);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  auto* keys = help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::showShortcuts);
  keys->setShortcut(QKeySequence::HelpContents);
  help->addAction(tr("&About"), this, &MainWindow::showAbout);
}

void MainWindow::buildToolbars() {
  QToolBar* tb = addToolBar(tr("Main"));
  tb->setObjectName("toolbar_main");
  tb->setMovable(false);
  tb->setIconSize(QSize(18, 18));
  tb->addAction(openAct_);
  tb->addAction(saveAct_);
  tb->addSeparator();
  tb->addAction(undoAct_);
  tb->addAction(redoAct_);
  tb->addSeparator();
  tb->addWidget(new QLabel(tr(" Preset: ")));
  presetCombo_ = new QComboBox;
  presetCombo_->setObjectName("preset_combo");
  presetCombo_->addItem(tr("— choose —"), QString());
  presetCombo_->addItem(tr("Paper's experiment"), "paper");
  presetCombo_->addItem(tr("Mild"), "mild");
  presetCombo_->addItem(tr("Severe overload"), "severe");
  presetCombo_->addItem(tr("No saturation"), "nosat");
  presetCombo_->setToolTip(tr("Presets change the scenario and the saturation (one undo step)"));
  connect(presetCombo_, &QComboBox::activated, this, [this](int i) {
    const QString id = presetCombo_->itemData(i).toString();
    presetCombo_->setCurrentIndex(0);
    if (!id.isEmpty()) applyPreset(id);
  });
  tb->addWidget(presetCombo_);
  tb->addSeparator();
  tb->addWidget(new QLabel(tr(" Run: ")));
  tb->addAction(instantAct_);
  tb->addAction(realtimeAct_);
  tb->addSeparator();
  tb->addAction(rerunAct_);
  tb->addAction(resetAct_);
  tb->addAction(playAct_);
  tb->addAction(stepAct_);
  speedCombo_ = new QComboBox;
  speedCombo_->setObjectName("speed_combo");
  speedCombo_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  speedCombo_->setToolTip(tr("Speed of the real-time run (simulated time per wall-clock time)"));
  for (QAction* a : speedGroup_->actions()) speedCombo_->addItem(a->text(), a->data());
  speedCombo_->setCurrentIndex(speedCombo_->findData(1.0));
  connect(speedCombo_, &QComboBox::activated, this, [this](int i) {
    const double s = speedCombo_->itemData(i).toDouble();
    runner_->setSpeed(s);
    for (QAction* a : speedGroup_->actions())
      if (a->data().toDouble() == s) a->setChecked(true);
  });
  tb->addWidget(speedCombo_);

  addToolBarBreak();
  QToolBar* mt = addToolBar(tr("Modes"));
  mt->setObjectName("toolbar_modes");
  mt->setMovable(false);
  mt->setIconSize(QSize(14, 14));
  mt->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  auto* lbl = new QLabel(tr(" Compare: "));
  lbl->setToolTip(tr("The modes simulated and overlaid in every plot (same colour everywhere)"));
  mt->addWidget(lbl);
  for (const auto& m : allModes()) mt->addAction(modeActs_[m]);
}

void MainWindow::buildStatusBar() {
  messageLabel_ = new QLabel(this);
  messageLabel_->setObjectName("status_message");
  messageLabel_->setMinimumWidth(200);
  messageLabel_->setTextFormat(Qt::PlainText);
  statusBar()->addWidget(messageLabel_, 1);
  const auto add = [this](const QString& name, const QString& tip) {
    auto* l = new QLabel(this);
    l->setObjectName(name);
    l->setToolTip(tip);
    l->setFrameShape(QFrame::StyledPanel);
    l->setContentsMargins(4, 0, 4, 0);
    statusBar()->addPermanentWidget(l);
    return l;
  };
  modeLabel_ = add("status_mode", tr("Run mode"));
  rtfLabel_ = add("status_rtf", tr("Real-time factor: simulated time per wall-clock time (measured)"));
  timeLabel_ = add("status_time", tr("Simulated time"));
  satLabel_ = add("status_saturation",
                  tr("Saturated axis of the focus mode: |u_i| > u_max,i (and k, the axis AWCA schedules on)"));
  verdictLabel_ = add("status_verdict", tr("Harmonic balance, eq. (16), of the focus mode"));
}

// ---- document and runs ---------------------------------------------------------------------

PlotPanel* MainWindow::plot(const QString& id) const {
  for (PlotPanel* p : plots_)
    if (p->id() == id) return p;
  return nullptr;
}

std::vector<std::string> MainWindow::selectedModes() const {
  std::vector<std::string> out;
  for (const auto& m : allModes())
    if (modeActs_.value(m) && modeActs_.value(m)->isChecked()) out.push_back(m);
  return out;
}

void MainWindow::setSelectedModes(const std::vector<std::string>& modes) {
  for (const auto& m : allModes()) {
    QAction* a = modeActs_.value(m);
    const QSignalBlocker block(a);
    a->setChecked(std::find(modes.begin(), modes.end(), m) != modes.end());
  }
  if (runMode_ == RunMode::Instant) requestRun();
  else configureRealtime();
}

void MainWindow::onParamsChanged(const QString&) {
  if (autosave_) autosave_->write(doc_->params());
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
  if (runMode_ == RunMode::Instant) {
    if (selectedModes().empty()) {
      setRunMessage(tr("No mode selected: tick at least one under Compare"), true);
      return;
    }
    worker_->submit(doc_->params(), selectedModes(), o);
  } else if (!o.analysisModes.empty()) {
    worker_->submit(doc_->params(), {}, o);  // the analysis only
  }
}

void MainWindow::rerun() { requestRun(); }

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
  const QString v = statusVerdict();
  verdictLabel_->setText(v);
  QStringList tips;
  if (analysis_)
    for (const auto& vd : analysis_->verdicts)
      if (!vd.sampled) tips << QStringLiteral("%1, %2 view: %3").arg(modeLabel(vd.mode), q(vd.view), q(vd.text));
  if (!analysisError_.isEmpty()) tips << analysisError_;
  verdictLabel_->setToolTip(tr("Harmonic balance, eq. (16):\n") + tips.join('\n'));
}

void MainWindow::showStudy(const StudyPtr& result, bool keepView) {
  study_ = result;
  const StudyResult& r = *result;
  if (!keepView) panel_->clearRunErrors();
  PlotScene scene;
  scene.params = r.params;
  scene.trajectory = r.trajectory;
  scene.boundary = r.boundary;
  scene.live = false;
  for (const ModeRun& run : r.runs) {
    PlotLane lane;
    lane.mode = run.mode;
    const ModeStyle& st = modeStyle(run.mode);
    lane.color = st.color;
    lane.pen = st.pen;
    lane.label = st.label;
    lane.trace = run.error.empty() ? run.trace.get() : nullptr;
    lane.finished = true;
    lane.metrics = run.metrics;
    lane.error = run.error;
    scene.lanes.push_back(lane);
  }
  scene.focusLane = runIndex(r, r.params.anti_windup.mode);
  addControllerLane(scene);
  nyquist_->setAnalysis(r.analysis, q(r.analysisError), false);  // drawn by its setScene below
  for (PlotPanel* p : plots_) {
    p->setScene(scene);
    for (size_t l = 0; l < scene.lanes.size(); ++l) {
      if (!scene.lanes[l].trace) continue;
      if (static_cast<int>(l) == ctlLane_)
        appendControllerRows(p, 0, ctlAppended_);
      else
        p->appendRows(static_cast<int>(l), 0, scene.lanes[l].trace->size());
    }
    for (size_t l = 0; l < scene.lanes.size(); ++l)
      if (scene.lanes[l].finished) p->laneFinished(static_cast<int>(l));
  }
  showAnalysis(r, false);  // the Nyquist plot has it already
  for (PlotPanel* p : plots_) {
    if (!keepView) p->fitAll();
    p->redraw();
  }
  if (keepView) return;

  // The run message: errors first, then divergences, then the timing.
  QStringList problems, details;
  if (!r.error.empty()) {
    const QString msg = friendlyError(q(r.error));
    problems << msg;
    if (!r.errorField.empty()) panel_->showRunError(q(r.errorField), msg);
  }
  for (const ModeRun& run : r.runs) {
    if (!run.error.empty() && run.error != r.error) {
      problems << modeLabel(run.mode) + ": " + friendlyError(q(run.error));
      if (!run.errorField.empty()) panel_->showRunError(q(run.errorField), friendlyError(q(run.error)));
    } else if (run.diverged()) {
      problems << tr("%1 diverged at t = %2 s").arg(modeLabel(run.mode)).arg(run.metrics.t_diverged, 0, 'f', 3);
      details << modeLabel(run.mode) + ": " + q(run.metrics.reason);
    }
  }
  if (problems.isEmpty())
    setRunMessage(tr("%1 modes simulated in %2 ms (analysis %3 ms)")
                      .arg(r.runs.size())
                      .arg(r.elapsedMs, 0, 'f', 0)
                      .arg(r.analysisMs, 0, 'f', 0),
                  false);
  else
    setRunMessage(problems.join(QStringLiteral("  ·  ")), true);
  if (!details.isEmpty()) messageLabel_->setToolTip(details.join('\n'));
  updateStatusSaturation();
  updateRunActions();
  ++studiesShown_;
  emit studyShown();
}

void MainWindow::showLinkPanel() {
  linkDock_->show();
  linkDock_->raise();
}

void MainWindow::addControllerLane(PlotScene& scene) {
  ctlLane_ = -1;
  ctlAppended_ = 0;
  ctlTrace_ = overlay_->trace();
  if (!ctlTrace_ || !linkPanel_->overlayEnabled()) return;
  PlotLane lane;
  lane.mode = "controller";
  lane.color = QColor(0x11, 0x11, 0x11);
  lane.pen = Qt::SolidLine;
  // The plots compare like with like only when the controller ran the studio's set.
  const bool same = overlay_->params() && toJson(*overlay_->params()) == toJson(scene.params);
  lane.label = same ? tr("controller") : tr("controller (other set)");
  lane.trace = ctlTrace_.get();
  lane.finished = overlay_->finished();
  lane.metrics = overlay_->metrics();
  // A run stopped before its end is drawn, but not measured against whole runs.
  if (lane.finished && !overlay_->incomplete().isEmpty()) lane.error = overlay_->incomplete().toStdString();
  scene.lanes.push_back(lane);
  ctlLane_ = static_cast<int>(scene.lanes.size()) - 1;
  ctlAppended_ = ctlTrace_->size();
}

void MainWindow::appendControllerRows(PlotPanel* p, size_t from, size_t to) {
  if (ctlLane_ < 0 || to <= from) return;
  // A growing trace goes to the plots in pieces: never as one "whole run" (from 0 to the end),
  // which plots may draw simplified, with no room for rows that follow.
  const bool growing = !overlay_->finished() || overlay_->trace() != ctlTrace_;
  if (from == 0 && growing && to > 1) {
    p->appendRows(ctlLane_, 0, 1);
    from = 1;
  }
  p->appendRows(ctlLane_, from, to);
}

void MainWindow::rebuildScene() {
  if (runMode_ == RunMode::Realtime) {
    if (runner_->lanes().empty()) return;
    buildRealtimeScene(true);
  } else if (study_) {
    showStudy(study_, true);
  }
}

void MainWindow::flushControllerRows() {
  if (ctlLane_ < 0 || !ctlTrace_ || overlay_->trace() != ctlTrace_) return;
  const size_t n = ctlTrace_->size();
  if (n <= ctlAppended_) return;
  for (PlotPanel* p : plots_) {
    appendControllerRows(p, ctlAppended_, n);
    p->redraw();
  }
  ctlAppended_ = n;
}

void MainWindow::onControllerRunFinished() {
  // The lane again, finished: its metrics, and whether it was a whole run.
  rebuildScene();
}

void MainWindow::configureRealtime() {
  const bool wasPlaying = runner_->playing();
  runner_->configure(doc_->params(), selectedModes());  // -> onRealtimeConfigured
  requestRun();
  if (wasPlaying) runner_->play();
}

void MainWindow::onRealtimeConfigured() { buildRealtimeScene(false); }

void MainWindow::buildRealtimeScene(bool keepView) {
  if (runMode_ != RunMode::Realtime) return;
  const auto& lanes = runner_->lanes();
  PlotScene scene;
  scene.params = doc_->params();
  scene.live = true;
  scene.boundary = workspaceBoundary(doc_->params().robot);
  QStringList problems;
  for (const auto& l : lanes) {
    PlotLane lane;
    lane.mode = l.mode;
    const ModeStyle& st = modeStyle(l.mode);
    lane.color = st.color;
    lane.pen = st.pen;
    lane.label = st.label;
    lane.trace = l.sim ? &l.sim->trace() : nullptr;
    lane.error = l.error;
    if (l.sim && !scene.trajectory) scene.trajectory = std::make_shared<const Trajectory>(l.sim->trajectory());
    if (!l.error.empty()) problems << modeLabel(l.mode) + ": " + friendlyError(q(l.error));
    scene.lanes.push_back(lane);
  }
  for (size_t i = 0; i < lanes.size(); ++i)
    if (lanes[i].mode == doc_->params().anti_windup.mode) scene.focusLane = static_cast<int>(i);
  appended_.assign(lanes.size(), 0);
  laneDone_.assign(lanes.size(), false);
  addControllerLane(scene);
  for (PlotPanel* p : plots_) {
    p->setScene(scene);
    if (ctlLane_ >= 0) {
      appendControllerRows(p, 0, ctlAppended_);
      if (scene.lanes[static_cast<size_t>(ctlLane_)].finished) p->laneFinished(ctlLane_);
    }
    if (!keepView && (p == workspace_ || p == locus_ || p == nyquist_ || p == comparison_)) p->fitAll();
  }
  if (analysis_) nyquist_->setAnalysis(analysis_, analysisError_);
  if (keepView) {
    onRealtimeFrame();  // the local lanes' rows so far, into the new scene
    return;
  }
  setRunMessage(problems.isEmpty() ? tr("Real time: ready at t = 0 (Space plays, . steps)") : problems.join("  ·  "),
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
  // The status bar at 10 Hz: its labels are text to lay out, and nobody reads 60 Hz.
  if (!statusClock_.isValid() || statusClock_.elapsed() >= 100 || !runner_->playing()) {
    statusClock_.start();
    rtfLabel_->setText(statusRealtime());
    timeLabel_->setText(tr("t = %1 / %2 s").arg(formatTime(t), formatTime(runner_->endTime())));
    updateStatusSaturation();
  }
}

QString MainWindow::statusRealtime() const {
  if (runMode_ != RunMode::Realtime) return tr("RTF —");
  if (!runner_->playing()) return tr("RTF — (paused)");
  return tr("RTF %1× · %2 fps").arg(runner_->realTimeFactor(), 0, 'f', 2).arg(runner_->frameRate(), 0, 'f', 0);
}

QString MainWindow::statusSaturation() const { return satLabel_->text(); }
QString MainWindow::statusVerdict() const {
  if (!analysis_) return analysisError_.isEmpty() ? tr("HB: —") : tr("HB: analysis failed");
  std::string focus = doc_->params().anti_windup.mode;
  bool present = false;
  for (const auto& v : analysis_->verdicts) present = present || v.mode == focus;
  if (!present && !analysis_->verdicts.empty()) focus = analysis_->verdicts.front().mode;
  // Short: "no limit cycle" when both views agree, else the predicted cycle (details: tooltip).
  QStringList margins, cycles;
  for (const auto& v : analysis_->verdicts) {
    if (v.mode != focus || v.sampled || !v.applicable) continue;
    if (!v.limit_cycle) {
      margins << QString::number(v.margin, 'f', 2);
    } else {
      const auto& is = v.intersections.front();
      cycles << tr("%1: ω = %2 rad/s, û = %3 u_max, %4")
                    .arg(q(v.view))
                    .arg(is.w, 0, 'f', 0)
                    .arg(is.uhat_rel, 0, 'f', 2)
                    .arg(is.stable ? tr("stable") : tr("unstable"));
    }
  }
  if (cycles.isEmpty() && margins.isEmpty()) return tr("HB %1: not applicable").arg(modeLabel(focus));
  if (cycles.isEmpty()) return tr("HB %1: no limit cycle (margin %2)").arg(modeLabel(focus), margins.join(" / "));
  return tr("HB %1: limit cycle %2").arg(modeLabel(focus), cycles.join("; "));
}

void MainWindow::updateStatusSaturation() {
  // The focus lane's trace (real time: its last sample; instant: the whole run).
  const std::string focus = doc_->params().anti_windup.mode;
  const Trace* tr_ = nullptr;
  if (runMode_ == RunMode::Realtime) {
    for (const auto& l : runner_->lanes())
      if (l.mode == focus && l.sim) tr_ = &l.sim->trace();
  } else if (study_) {
    const int i = runIndex(*study_, focus);
    if (i >= 0) tr_ = study_->runs[static_cast<size_t>(i)].trace.get();
  }
  QString text = tr("sat: —");
  if (tr_ && !tr_->rows.empty()) {
    const auto sat = [](const Trace::Row& r, int axis) {
      return axis == 0 ? std::abs(r[kUx]) > r[kUmaxX] : std::abs(r[kUy]) > r[kUmaxY];
    };
    const QString axisName[2] = {QStringLiteral("x"), QStringLiteral("y")};
    if (runMode_ == RunMode::Realtime) {
      const Trace::Row& r = tr_->rows.back();
      QStringList axes;
      for (int a = 0; a < 2; ++a)
        if (sat(r, a)) axes << axisName[a];
      const int k = static_cast<int>(r[kK]);
      text = axes.isEmpty() ? tr("%1 not saturated").arg(modeLabel(focus))
                            : tr("%1 saturated: %2").arg(modeLabel(focus), axes.join('+'));
      if (k >= 0) text += tr(" · k = %1").arg(axisName[k & 1]);
    } else {
      const double Ts = doc_->params().controller.Ts;
      double ts[2] = {0, 0};
      for (const auto& r : tr_->rows)
        for (int a = 0; a < 2; ++a)
          if (sat(r, a)) ts[a] += Ts;
      text = (ts[0] == 0 && ts[1] == 0)
                 ? tr("%1 never saturated").arg(modeLabel(focus))
                 : tr("%1 saturated x %2 ms, y %3 ms").arg(modeLabel(focus)).arg(ts[0] * 1e3, 0, 'f', 0).arg(ts[1] * 1e3, 0, 'f', 0);
    }
  }
  satLabel_->setText(text);
}

void MainWindow::setRunMessage(const QString& text, bool error) {
  runMessage_ = text;
  runMessageError_ = error;
  messageLabel_->setText(text);
  messageLabel_->setToolTip(text);
  messageLabel_->setStyleSheet(error ? QStringLiteral("color: #b00000;") : QString());
}

void MainWindow::updateRunActions() {
  const bool rt = runMode_ == RunMode::Realtime;
  const bool playing = runner_->playing();
  playAct_->setIcon(style()->standardIcon(playing ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  playAct_->setText(playing ? tr("&Pause") : tr("&Play"));
  stepAct_->setEnabled(!playing);
  resetAct_->setEnabled(rt);
  modeLabel_->setText(rt ? (playing ? tr("Real time ▶") : tr("Real time ❚❚")) : tr("Instant"));
  // The run message follows play and pause unless it reports a problem.
  if (rt && !runMessageError_ && !runner_->finished()) {
    const double s = runner_->speed();
    setRunMessage(playing ? tr("Real time: playing at %1").arg(s > 0 ? QString::number(s) + "×" : tr("full speed"))
                          : tr("Real time: paused at t = %1 s (Space plays, . steps)").arg(formatTime(runner_->simTime())),
                  false);
  }
  rtfLabel_->setText(statusRealtime());
  if (!rt) {
    const double T = study_ && study_->trajectory ? study_->trajectory->duration() : 0.0;
    timeLabel_->setText(T > 0 ? tr("t = 0 … %1 s").arg(formatTime(T)) : tr("t = —"));
  }
}

void MainWindow::updateTitle() {
  const QString name = doc_->filePath().isEmpty() ? tr("untitled") : QFileInfo(doc_->filePath()).fileName();
  setWindowTitle(tr("%1%2 — FIVEBAR Anti-Windup Studio").arg(name, doc_->modified() ? QStringLiteral(" *") : QString()));
}

void MainWindow::applyPreset(const QString& name) {
  ParamSet p = doc_->params();
  QString label;
  if (name == "paper" || name == "mild" || name == "severe") {
    p.scenario.builtin = name.toStdString();
    p.scenario.file.clear();
    p.scenario.speed_factor = 1.0;
    p.saturation.u_max = {25.0, 25.0};
    p.saturation.mode = "static";
    p.robot.tau_max = ParamSet{}.robot.tau_max;
    label = name == "paper" ? tr("Preset: the paper's experiment")
                            : (name == "mild" ? tr("Preset: mild") : tr("Preset: severe overload"));
  } else if (name == "nosat") {
    p.saturation.u_max = {1e6, 1e6};
    p.saturation.mode = "static";
    p.robot.tau_max = {1e6, 1e6};
    label = tr("Preset: no saturation");
  } else {
    return;
  }
  doc_->change(p, label);
}

// ---- files ----------------------------------------------------------------------------------

bool MainWindow::openFile(const QString& path, QString* error) {
  try {
    doc_->open(path);
    addRecent(path);
    return true;
  } catch (const ParamError& e) {
    const QString msg = tr("%1\n\nField %2: expected %3, got %4.")
                            .arg(friendlyError(QString::fromUtf8(e.what())), q(e.field()), q(e.bound()), q(e.value()));
    if (error) *error = QString::fromUtf8(e.what());
    else QMessageBox::critical(this, tr("Cannot open %1").arg(QFileInfo(path).fileName()), msg);
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    else QMessageBox::critical(this, tr("Cannot open %1").arg(QFileInfo(path).fileName()), QString::fromUtf8(e.what()));
  }
  return false;
}

bool MainWindow::saveFile(const QString& path, QString* error) {
  try {
    doc_->saveAs(path);
    addRecent(path);
    updateTitle();
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    else QMessageBox::critical(this, tr("Cannot save"), QString::fromUtf8(e.what()));
    return false;
  }
}

void MainWindow::openDialog() {
  if (!confirmDiscard()) return;
  const QString path = QFileDialog::getOpenFileName(this, tr("Open parameter set"), QString(),
                                                    tr("Parameter sets (*.json);;All files (*)"));
  if (!path.isEmpty()) openFile(path);
}

bool MainWindow::saveDialog(bool saveAs) {
  QString path = doc_->filePath();
  if (saveAs || path.isEmpty()) {
    path = QFileDialog::getSaveFileName(this, tr("Save parameter set"), path.isEmpty() ? "fivebar.json" : path,
                                        tr("Parameter sets (*.json)"));
    if (path.isEmpty()) return false;
    if (QFileInfo(path).suffix().isEmpty()) path += ".json";
  }
  return saveFile(path);
}

void MainWindow::exportPlotDialog(PlotPanel* p) {
  const QString path = QFileDialog::getSaveFileName(this, tr("Export %1").arg(p->title()), p->id() + ".png",
                                                    tr("PNG image (*.png);;PDF document (*.pdf);;SVG drawing (*.svg)"));
  if (path.isEmpty()) return;
  QString err;
  if (!p->exportImage(path, &err)) QMessageBox::warning(this, tr("Export failed"), err);
  else setRunMessage(tr("Wrote %1").arg(path), false);
}

void MainWindow::exportAllPlotsDialog() {
  const QString dir = QFileDialog::getExistingDirectory(this, tr("Export all plots (PNG, PDF, SVG) to"));
  if (dir.isEmpty()) return;
  QStringList failed;
  for (PlotPanel* p : plots_)
    for (const char* ext : {"png", "pdf", "svg"}) {
      const QString path = QDir(dir).filePath(p->id() + "." + ext);
      if (!p->exportImage(path)) failed << path;
    }
  if (failed.isEmpty()) setRunMessage(tr("Wrote %1 plots to %2").arg(plots_.size() * 3).arg(dir), false);
  else QMessageBox::warning(this, tr("Export failed"), failed.join('\n'));
}

QStringList MainWindow::exportTraces(const QString& basePath, QString* error) {
  QStringList files;
  QString base = basePath;
  if (base.endsWith(".csv", Qt::CaseInsensitive)) base.chop(4);
  // Real time: the lanes' traces so far; instant: the current study.
  std::vector<std::pair<std::string, const Trace*>> traces;
  if (runMode_ == RunMode::Realtime) {
    for (const auto& l : runner_->lanes())
      if (l.sim) traces.emplace_back(l.mode, &l.sim->trace());
  } else if (study_) {
    for (const auto& r : study_->runs)
      if (r.error.empty()) traces.emplace_back(r.mode, r.trace.get());
  }
  if (traces.empty()) {
    if (error) *error = tr("No trace to export yet");
    return files;
  }
  try {
    for (const auto& [mode, tr_] : traces) {
      const QString path = base + "-" + q(mode) + ".csv";
      tr_->writeCsv(path.toStdString());
      files << path;
    }
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
  }
  return files;
}

void MainWindow::exportTracesDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Export traces: one CSV per mode (<name>-<mode>.csv)"),
                                                    "trace.csv", tr("CSV files (*.csv)"));
  if (path.isEmpty()) return;
  QString err;
  const QStringList files = exportTraces(path, &err);
  if (!err.isEmpty()) QMessageBox::warning(this, tr("Export failed"), err);
  else setRunMessage(tr("Wrote %1").arg(files.join(", ")), false);
}

bool MainWindow::exportParameters(const QString& path, const QString& format, QString* error) {
  try {
    writeFileAtomic(path.toStdString(), exportParams(doc_->params(), format.toStdString()));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

void MainWindow::exportParametersDialog(const QString& format) {
  const QMap<QString, QString> ext{{"c", "h"}, {"octave", "m"}, {"yaml", "yaml"}, {"json", "json"}};
  const QString suffix = ext.value(format);
  const QString path = QFileDialog::getSaveFileName(this, tr("Export parameters (%1)").arg(format),
                                                    "fivebar_aw." + suffix, tr("%1 files (*.%2)").arg(format, suffix));
  if (path.isEmpty()) return;
  QString err;
  if (!exportParameters(path, format, &err)) QMessageBox::warning(this, tr("Export failed"), friendlyError(err));
  else setRunMessage(tr("Wrote %1").arg(path), false);
}

void MainWindow::addRecent(const QString& path) {
  if (!options_.useSettings) return;
  QSettings s;
  QStringList recent = s.value("files/recent").toStringList();
  const QString abs = QFileInfo(path).absoluteFilePath();
  recent.removeAll(abs);
  recent.prepend(abs);
  while (recent.size() > kMaxRecent) recent.removeLast();
  s.setValue("files/recent", recent);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = options_.useSettings ? QSettings().value("files/recent").toStringList() : QStringList();
  for (int i = 0; i < recent.size(); ++i) {
    const QString path = recent[i];
    auto* a = recentMenu_->addAction(QStringLiteral("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()), this,
                                     [this, path] {
                                       if (confirmDiscard()) openFile(path);
                                     });
    a->setToolTip(path);
  }
  if (recent.isEmpty()) recentMenu_->addAction(tr("(none)"))->setEnabled(false);
}

bool MainWindow::confirmDiscard() {
  if (!options_.confirmClose || !doc_->modified()) return true;
  const auto b = QMessageBox::question(this, tr("Unsaved changes"),
                                       tr("The parameter set has unsaved changes. Save them?"),
                                       QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (b == QMessageBox::Save) return saveDialog(false);
  return b == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!confirmDiscard()) {
    event->ignore();
    return;
  }
  runner_->pause();
  worker_->cancel();
  if (options_.useSettings) saveSettings();
  if (autosave_) autosave_->cleanExit();
  event->accept();
}

void MainWindow::restoreSettings() {
  QSettings s;
  const bool haveLayout = s.contains("window/state");
  if (s.contains("window/geometry")) restoreGeometry(s.value("window/geometry").toByteArray());
  applyDefaultLayout();
  if (haveLayout) restoreState(s.value("window/state").toByteArray());
  if (s.contains("params/last")) {
    try {
      doc_->reset(paramsFromText(s.value("params/last").toString().toStdString(), "settings"));
    } catch (const std::exception&) {
      // An unreadable last set: start from the defaults.
    }
  }
  if (s.contains("run/modes")) {
    std::vector<std::string> modes;
    for (const QString& m : s.value("run/modes").toStringList()) modes.push_back(m.toStdString());
    for (const auto& m : allModes()) {
      const QSignalBlocker block(modeActs_[m]);
      modeActs_[m]->setChecked(std::find(modes.begin(), modes.end(), m) != modes.end());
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
  s.setValue("params/last", q(toJson(doc_->params()).dump()));
  QStringList modes;
  for (const auto& m : selectedModes()) modes << q(m);
  s.setValue("run/modes", modes);
  s.setValue("run/speed", runner_->speed());
  s.setValue("ui/linkUmax", panel_->linkedUmax());
}

void MainWindow::offerAutosaveRestore() {
  if (!autosave_->hasRecoverable()) return;
  QString err;
  const auto p = autosave_->recover(&err);
  if (!p) return;
  const auto b = QMessageBox::question(
      this, tr("Restore autosave?"),
      tr("The studio did not exit cleanly last time. Restore the parameter set autosaved at %1?")
          .arg(QFileInfo(autosave_->autosavePath()).lastModified().toString(Qt::TextDate)),
      QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes);
  if (b == QMessageBox::Yes) doc_->change(*p, tr("Restore autosave"));
}

void MainWindow::showShortcuts() {
  QMessageBox::information(
      this, tr("Keyboard shortcuts"),
      tr("<table cellspacing='4'>"
         "<tr><td><b>Ctrl+O</b></td><td>open a parameter set</td></tr>"
         "<tr><td><b>Ctrl+S</b> / <b>Ctrl+Shift+S</b></td><td>save / save as</td></tr>"
         "<tr><td><b>Ctrl+Z</b> / <b>Ctrl+Y</b></td><td>undo / redo (one slider drag is one step)</td></tr>"
         "<tr><td><b>Ctrl+T</b></td><td>export the traces (CSV)</td></tr>"
         "<tr><td><b>Ctrl+1</b> / <b>Ctrl+2</b></td><td>instant / real-time runs</td></tr>"
         "<tr><td><b>F5</b></td><td>run again</td></tr>"
         "<tr><td><b>Space</b></td><td>play / pause (real time)</td></tr>"
         "<tr><td><b>.</b></td><td>single step (one controller sample)</td></tr>"
         "<tr><td><b>Home</b></td><td>back to t = 0</td></tr>"
         "<tr><td><b>F1</b></td><td>this list</td></tr>"
         "<tr><td>wheel / drag / double-click</td><td>zoom / pan / fit a plot</td></tr>"
         "</table>"));
}

void MainWindow::showAbout() {
  QMessageBox::about(this, tr("About FIVEBAR Anti-Windup Studio"),
                     tr("<b>FIVEBAR Anti-Windup Studio</b><br>Anti-windup design for trajectory tracking of a "
                        "planar parallel robot, after F. Wobbe, D. H. Nguyen, W. Schumacher: <i>Anti-Windup Design "
                        "for Trajectory Tracking of a Parallel Robot – an Holistic Approach</i>.<br><br>"
                        "Qt %1, QCustomPlot 2.1.")
                         .arg(QString::fromLatin1(qVersion())));
}

}  // namespace fivebar::ui
