// The furniture of the main window: the docks and their default arrangement, the actions, the
// menus and the toolbars, and the help boxes. What the actions do is the window's (runs) or
// DocumentFiles' (files).

#include "core/params/presets.hpp"
#include "ui/lesson/lesson_session.h"
#include "ui/lesson/presentation.h"
#include "ui/main_window.h"

#include <QAction>
#include <QActionGroup>
#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QScrollArea>
#include <QStatusBar>
#include <QStyle>
#include <QTimer>
#include <QToolBar>
#include <QUndoView>
#include <algorithm>

#include "ui/link/controller_lane.h"
#include "ui/link/controller_link.h"
#include "ui/link/link_panel.h"
#include "ui/link/telemetry_overlay.h"
#include "ui/model/mode_style.h"
#include "ui/model/param_fields.h"
#include "ui/model/realtime_runner.h"
#include "ui/model/studio_document.h"
#include "ui/plots/actuation_plot.h"
#include "ui/plots/comparison_plot.h"
#include "ui/plots/distortion_plot.h"
#include "ui/plots/nyquist_plot.h"
#include "ui/plots/position_plot.h"
#include "ui/plots/velocity_locus_plot.h"
#include "ui/plots/workspace_plot.h"
#include "ui/widgets/governor_action.h"
#include "ui/widgets/metrics_table.h"
#include "ui/widgets/param_panel.h"
#include "ui/widgets/sweep_panel.h"

namespace fivebar::ui {
namespace {

const std::vector<std::string> kDefaultModes{"linear", "saturated", "awcs", "awca"};

// The default layout's width classes: two columns of plots from 1600 px, one below.
constexpr int kTwoColumnWidth = 1600;
int widthClass(int w) {
  return w >= kTwoColumnWidth ? 1 : 0;
}
// Preferred widths at 1920 px (the Fig. 14 bars and the absolute metrics beside them); the
// minimums are for legibility only, so that a 1024 px window still fits.
constexpr int kComparisonWidth = 480;
constexpr int kMetricsWidth = 340;
constexpr int kComparisonHeight = 330;  // the Fig. 14 dock's preferred height
constexpr int kSmallPanelWidth = 220;   // the least width of the panels (they scroll)
constexpr int kLegibleDockWidth = 200;  // a dock beside another is at least this wide

}  // namespace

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
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowNestedDocks |
                 QMainWindow::AllowTabbedDocks | QMainWindow::GroupedDragging);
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
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
  scroll->setMinimumWidth(kSmallPanelWidth);  // applyDefaultLayout() gives it its preferred width

  historyDock_ = new QDockWidget(tr("History"), this);
  historyDock_->setObjectName("dock_history");
  auto* history = new QUndoView(doc_->undoGroup());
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
  panel_->setFocusTarget(workspace_);  // Enter in a number field hands the keys back
  addPlotDock(actuation_, tr("Actuation u, v (Fig. 11)"));
  addPlotDock(distortion_, tr("Distortion d (Fig. 12)"));
  addPlotDock(positions_, tr("Positions (Fig. 10)"));
  addPlotDock(locus_, tr("Velocity locus (Fig. 13)"));
  addPlotDock(nyquist_, tr("Nyquist (Fig. 6)"));
  addPlotDock(comparison_, tr("Comparison (Fig. 14)"));
  ctlLane_ = new ControllerLane(overlay_, linkPanel_, plots_, this);

  sweepPanel_ = new SweepPanel(doc_);
  sweepDock_ = new QDockWidget(tr("Sweep"), this);
  sweepDock_->setObjectName("dock_sweep");
  {
    // In a scroll area: the panel's controls in a row must not set the window's least width
    // (they made a 1280 px window 2249 px wide).
    auto* sweepScroll = new QScrollArea;
    sweepScroll->setWidget(sweepPanel_);
    sweepScroll->setWidgetResizable(true);
    sweepScroll->setFrameShape(QFrame::NoFrame);
    sweepScroll->setMinimumWidth(kSmallPanelWidth);
    sweepDock_->setWidget(sweepScroll);
  }
  metricsTable_ = new MetricsTable;
  metricsTable_->setMinimumWidth(160);  // narrower, it scrolls
  metricsDock_ = new QDockWidget(tr("Metrics (absolute)"), this);
  metricsDock_->setObjectName("dock_metrics");
  metricsDock_->setWidget(metricsTable_);

  // A dock moved, floated or docked by the user ends the automatic default layout.
  for (QDockWidget* d : findChildren<QDockWidget*>()) {
    connect(d, &QDockWidget::topLevelChanged, this, [this] {
      if (!applyingLayout_) layoutCustomised_ = true;
    });
    connect(d, &QDockWidget::dockLocationChanged, this, [this] {
      if (!applyingLayout_) layoutCustomised_ = true;
    });
  }
}

void MainWindow::resizeEvent(QResizeEvent* event) {
  QMainWindow::resizeEvent(event);
  if (layoutClass_ < 0 || layoutCustomised_ || relayoutQueued_ || docksArrangedElsewhere() ||
      widthClass(width()) == layoutClass_)
    return;
  relayoutQueued_ = true;
  QTimer::singleShot(0, this, [this] {
    relayoutQueued_ = false;
    if (!layoutCustomised_ && !docksArrangedElsewhere() && widthClass(width()) != layoutClass_)
      applyDefaultLayout();
  });
}

void MainWindow::showEvent(QShowEvent* event) {
  QMainWindow::showEvent(event);
  if (shownOnce_) return;
  shownOnce_ = true;
  // The default layout built in the constructor, before the window was ever laid out: there
  // QMainWindow does not honour every resizeDocks (at 1600x960 the parameters came out at
  // their least width, 242 px of their 388, their fields cut). Built again now that it is laid
  // out, before its first paint, unless the user's arrangement was restored or a lesson or
  // presentation mode arranges the docks.
  // (Only the two columns' layout: the one-column layout, below 1600 px, fits as built, and
  // built again it would widen a 1024 px window by the tab bar under the workspace.)
  if (layoutClass_ == 1 && widthClass(width()) == 1 && !layoutCustomised_ &&
      !docksArrangedElsewhere())
    applyDefaultLayout();
}

bool MainWindow::docksArrangedElsewhere() const {
  return (presentation_ && presentation_->active()) || (lesson_ && lesson_->active());
}

void MainWindow::applyDefaultLayout() {
  applyingLayout_ = true;
  // Docked first: a dock removed from the layout cannot be docked again (QDockWidget keeps
  // floating when it has no dock area), which left a floated dock floating.
  for (QDockWidget* d : docks_) d->setFloating(false);
  for (QDockWidget* d : {paramsDock_, historyDock_, linkDock_, sweepDock_, metricsDock_})
    d->setFloating(false);
  for (QDockWidget* d : docks_) {
    removeDockWidget(d);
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
  // The panel's preferred width (its rows unsqueezed), at most 30 % of a narrow window (a
  // quarter clipped its combo boxes at 1280 px).
  const int panelW =
      std::clamp(panel_->sizeHint().width() + 16, 300, std::max(300, std::min(400, w * 3 / 10)));
  const bool twoColumns = widthClass(w) == 1;
  if (twoColumns) {
    // Two columns of plots right of the workspace.
    splitDockWidget(act, nyq, Qt::Horizontal);
    splitDockWidget(act, dist, Qt::Vertical);
    splitDockWidget(dist, pos, Qt::Vertical);
    splitDockWidget(nyq, loc, Qt::Vertical);
    // The columns take what the workspace leaves over the Fig. 14 bars and the metrics.
    const int rest = std::max(2 * 300, w - panelW - kComparisonWidth - kMetricsWidth - 12);
    resizeDocks({paramsDock_, act, nyq}, {panelW, rest * 45 / 100, rest * 55 / 100},
                Qt::Horizontal);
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
    const int col = static_cast<int>((w - panelW) * 0.45);
    resizeDocks({paramsDock_, act}, {panelW, col}, Qt::Horizontal);
  }
  // The absolute metrics beside the normalized bars (in one column: a tab of theirs); the Sweep
  // panel a tab of the same area.
  for (QDockWidget* d : {sweepDock_, metricsDock_}) {
    removeDockWidget(d);
    d->show();
  }
  // Beside them only where the room under the workspace (what the parameters and the two
  // columns' least widths leave) holds the bars and a legible table: at 1600 px it does not,
  // and the table squeezed the parameters to their least width.
  const int room =
      w - panelW - act->minimumSizeHint().width() - nyq->minimumSizeHint().width() - 16;
  const bool metricsBeside = twoColumns && room >= kComparisonWidth + kLegibleDockWidth;
  if (metricsBeside)
    splitDockWidget(cmp, metricsDock_, Qt::Horizontal);
  else
    tabifyDockWidget(cmp, metricsDock_);
  tabifyDockWidget(cmp, sweepDock_);
  cmp->raise();
  if (metricsBeside)
    resizeDocks({cmp, metricsDock_}, {kComparisonWidth, kMetricsWidth}, Qt::Horizontal);
  // The bars need about kComparisonHeight (their legend, rotated labels and caption): a low
  // window gives them up to 42 % of its height (at 800 px 30 % left 40 px for the bars).
  const int h = height();
  resizeDocks({cmp}, {std::max(h * 30 / 100, std::min(h * 42 / 100, kComparisonHeight))},
              Qt::Vertical);
  layoutClass_ = widthClass(w);
  layoutCustomised_ = false;
  applyingLayout_ = false;
}

void MainWindow::showSweepPanel() {
  sweepDock_->show();
  sweepDock_->raise();
  resizeDocks({sweepDock_}, {std::max(sweepDock_->height(), static_cast<int>(height() * 0.62))},
              Qt::Vertical);
}

void MainWindow::showLinkPanel() {
  linkDock_->show();
  linkDock_->raise();
}

void MainWindow::buildActions() {
  QStyle* st = style();
  openAct_ = new QAction(st->standardIcon(QStyle::SP_DialogOpenButton), tr("&Open…"), this);
  openAct_->setShortcut(QKeySequence::Open);
  openAct_->setToolTip(tr("Open a parameter set (Ctrl+O)"));
  connect(openAct_, &QAction::triggered, files_, &DocumentFiles::openDialog);
  saveAct_ = new QAction(st->standardIcon(QStyle::SP_DialogSaveButton), tr("&Save"), this);
  saveAct_->setShortcut(QKeySequence::Save);
  saveAct_->setToolTip(tr("Save the parameter set (Ctrl+S)"));
  connect(saveAct_, &QAction::triggered, files_, [this] { files_->saveDialog(false); });
  saveAsAct_ = new QAction(tr("Save &As…"), this);
  saveAsAct_->setShortcut(QKeySequence::SaveAs);
  connect(saveAsAct_, &QAction::triggered, files_, [this] { files_->saveDialog(true); });
  quitAct_ = new QAction(tr("&Quit"), this);
  quitAct_->setShortcut(QKeySequence::Quit);
  connect(quitAct_, &QAction::triggered, this, &QWidget::close);

  undoAct_ = doc_->undoGroup()->createUndoAction(this, tr("&Undo"));
  undoAct_->setShortcuts({QKeySequence(Qt::CTRL | Qt::Key_Z)});
  undoAct_->setIcon(st->standardIcon(QStyle::SP_ArrowBack));
  redoAct_ = doc_->undoGroup()->createRedoAction(this, tr("&Redo"));
  redoAct_->setShortcuts(
      {QKeySequence(Qt::CTRL | Qt::Key_Y), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z)});
  redoAct_->setIcon(st->standardIcon(QStyle::SP_ArrowForward));

  auto* runGroup = new QActionGroup(this);
  instantAct_ = new QAction(tr("&Instant"), runGroup);
  instantAct_->setCheckable(true);
  instantAct_->setChecked(true);
  instantAct_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
  instantAct_->setToolTip(
      tr("Instant: every change re-simulates the whole scenario for every mode (Ctrl+1)"));
  realtimeAct_ = new QAction(tr("&Real time"), runGroup);
  realtimeAct_->setCheckable(true);
  realtimeAct_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
  realtimeAct_->setToolTip(
      tr("Real time: the simulation runs at the chosen speed, the mechanism moves (Ctrl+2)"));
  connect(instantAct_, &QAction::triggered, this, [this] { setRunMode(RunMode::Instant); });
  connect(realtimeAct_, &QAction::triggered, this, [this] { setRunMode(RunMode::Realtime); });

  rerunAct_ = new QAction(st->standardIcon(QStyle::SP_BrowserReload), tr("Re-&run"), this);
  rerunAct_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));  // F5: presentation mode
  rerunAct_->setToolTip(tr("Simulate again (Ctrl+R)"));
  connect(rerunAct_, &QAction::triggered, this, [this] {
    if (runMode_ == RunMode::Instant)
      rerun();
    else
      configureRealtime();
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

  governorAct_ = new GovernorAction(doc_, this);
  connect(governorAct_, &GovernorAction::refused, this,
          [this](const QString& why) { statusBar()->showMessage(why, 30000); });

  speedGroup_ = new QActionGroup(this);
  for (const auto& [label, speed] :
       std::vector<std::pair<QString, double>>{{tr("0.1×"), 0.1},
                                               {tr("0.5×"), 0.5},
                                               {tr("1×"), 1.0},
                                               {tr("As fast as possible"), 0.0}}) {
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
    a->setChecked(std::find(kDefaultModes.begin(), kDefaultModes.end(), name(m)) !=
                  kDefaultModes.end());
    a->setToolTip(tr("%1: %2").arg(modeLabel(m), modeStyle(m).description));
    a->setObjectName("mode_" + QString::fromStdString(name(m)));
    connect(a, &QAction::toggled, this, [this] {
      if (runMode_ == RunMode::Instant)
        requestRun();
      else
        configureRealtime();
    });
    modeActs_[name(m)] = a;
  }
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(openAct_);
  QMenu* recent = file->addMenu(tr("Open &Recent"));
  file->addAction(saveAct_);
  file->addAction(saveAsAct_);
  file->addSeparator();
  QMenu* plotsMenu = file->addMenu(tr("Export &Plot"));
  for (PlotPanel* p : plots_)
    plotsMenu->addAction(p->title() + QStringLiteral("…"), files_,
                         [this, p] { files_->exportPlotDialog(p); });
  file->addAction(tr("Export &All Plots…"), files_, &DocumentFiles::exportAllPlotsDialog);
  auto* traces =
      file->addAction(tr("Export &Traces (CSV)…"), files_, &DocumentFiles::exportTracesDialog);
  traces->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
  QMenu* exportMenu = file->addMenu(tr("&Export Parameters"));
  exportMenu->setToolTip(tr("The parameter set for a real controller"));
  for (const auto& [fmt, label] :
       std::vector<std::pair<QString, QString>>{{"c", tr("C header (.h)…")},
                                                {"octave", tr("Octave script (.m)…")},
                                                {"yaml", tr("ROS 2 parameters (.yaml)…")},
                                                {"json", tr("JSON with design (.json)…")}})
    exportMenu->addAction(label, files_, [this, fmt] { files_->exportParametersDialog(fmt); });
  file->addSeparator();
  file->addAction(quitAct_);
  files_->setRecentMenu(recent);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  edit->addAction(undoAct_);
  edit->addAction(redoAct_);
  edit->addSeparator();
  QMenu* presets = edit->addMenu(tr("&Presets"));
  for (const Preset& pr : fivebar::presets()) {
    const QString id = QString::fromStdString(pr.name);
    QString title = QString::fromStdString(pr.title);
    title[0] = title[0].toUpper();
    QAction* a = presets->addAction(title, this, [this, id] { applyPreset(id); });
    a->setToolTip(QString::fromStdString(pr.description));
    a->setStatusTip(QString::fromStdString(pr.description));
  }
  edit->addAction(tr("Reset to &Defaults"), this,
                  [this] { doc_->change(ParamSet{}, tr("Reset to defaults")); });

  QMenu* run = menuBar()->addMenu(tr("&Run"));
  run->addAction(instantAct_);
  run->addAction(realtimeAct_);
  run->addSeparator();
  run->addAction(rerunAct_);
  run->addAction(playAct_);
  run->addAction(stepAct_);
  run->addAction(resetAct_);
  run->addSeparator();
  run->addAction(governorAct_);
  QMenu* speed = run->addMenu(tr("&Speed"));
  speed->addActions(speedGroup_->actions());
  run->addSeparator();
  auto* sweepAct = run->addAction(tr("S&weep…"), this, &MainWindow::showSweepPanel);
  sweepAct->setShortcut(QKeySequence(Qt::Key_F6));
  sweepAct->setToolTip(tr("The Sweep panel: one or two parameters over a grid, a metric mapped"));
  run->addSeparator();
  QMenu* modes = run->addMenu(tr("&Modes"));
  for (const auto& m : allModes()) modes->addAction(modeActs_[name(m)]);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->addAction(paramsDock_->toggleViewAction());
  view->addAction(historyDock_->toggleViewAction());
  view->addAction(linkDock_->toggleViewAction());
  view->addAction(sweepDock_->toggleViewAction());
  view->addAction(metricsDock_->toggleViewAction());
  for (QDockWidget* d : docks_) view->addAction(d->toggleViewAction());
  view->addSeparator();
  view->addAction(tr("&Reset Layout"), this, &MainWindow::applyDefaultLayout);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  auto* keys = help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::showShortcuts);
  keys->setShortcut(QKeySequence::HelpContents);
  help->addAction(tr("&About"), this, &MainWindow::showAbout);
  addTeachingMenus(file, view, help);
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
  for (const Preset& pr : fivebar::presets()) {
    QString title = QString::fromStdString(pr.title);
    title[0] = title[0].toUpper();
    presetCombo_->addItem(title, QString::fromStdString(pr.name));
    presetCombo_->setItemData(presetCombo_->count() - 1, QString::fromStdString(pr.description),
                              Qt::ToolTipRole);
  }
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
  tb->addSeparator();
  tb->addAction(governorAct_);

  addToolBarBreak();
  QToolBar* mt = addToolBar(tr("Modes"));
  mt->setObjectName("toolbar_modes");
  mt->setMovable(false);
  mt->setIconSize(QSize(14, 14));
  mt->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  auto* lbl = new QLabel(tr(" Compare: "));
  lbl->setToolTip(tr("The modes simulated and overlaid in every plot (same colour everywhere)"));
  mt->addWidget(lbl);
  for (const auto& m : allModes()) mt->addAction(modeActs_[name(m)]);
}

void MainWindow::showShortcuts() {
  QMessageBox::information(
      this, tr("Keyboard shortcuts"),
      tr("<table cellspacing='4'>"
         "<tr><td><b>Ctrl+O</b></td><td>open a parameter set</td></tr>"
         "<tr><td><b>Ctrl+S</b> / <b>Ctrl+Shift+S</b></td><td>save / save as</td></tr>"
         "<tr><td><b>Ctrl+Z</b> / <b>Ctrl+Y</b></td><td>undo / redo (one slider drag is one "
         "step)</td></tr>"
         "<tr><td><b>Ctrl+T</b></td><td>export the traces (CSV)</td></tr>"
         "<tr><td><b>Ctrl+1</b> / <b>Ctrl+2</b></td><td>instant / real-time runs</td></tr>"
         "<tr><td><b>Ctrl+R</b></td><td>run again</td></tr>"
         "<tr><td><b>F5</b> / <b>Esc</b></td><td>presentation mode / leave it</td></tr>"
         "<tr><td><b>Page Down</b> / <b>Page Up</b></td><td>a lesson's next / previous step "
         "(the lesson pane or a plot focused)</td></tr>"
         "<tr><td><b>F6</b></td><td>the Sweep panel</td></tr>"
         "<tr><td><b>Space</b></td><td>play / pause (real time)</td></tr>"
         "<tr><td><b>.</b></td><td>single step (one controller sample)</td></tr>"
         "<tr><td><b>Home</b></td><td>back to t = 0</td></tr>"
         "<tr><td><b>F1</b></td><td>this list</td></tr>"
         "<tr><td>wheel / drag / double-click</td><td>zoom / pan / fit a plot</td></tr>"
         "</table>"));
}

void MainWindow::showAbout() {
  QMessageBox::about(
      this, tr("About FIVEBAR Anti-Windup Studio"),
      tr("<b>FIVEBAR Anti-Windup Studio</b><br>Anti-windup design for trajectory tracking of a "
         "planar parallel robot, after F. Wobbe, D. H. Nguyen, W. Schumacher: <i>Anti-Windup "
         "Design "
         "for Trajectory Tracking of a Parallel Robot – an Holistic Approach</i>.<br><br>"
         "Qt %1, QCustomPlot 2.1.")
          .arg(QString::fromLatin1(qVersion())));
}

}  // namespace fivebar::ui
