#include "ui/lesson/lesson_session.h"

#include <qcustomplot.h>
#include <QApplication>
#include <QDockWidget>
#include <QFileInfo>
#include <QLabel>
#include <QShortcut>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>

#include "ui/lesson/exercise_cover.h"
#include "ui/lesson/lesson_pane.h"
#include "ui/lesson/presentation.h"
#include "ui/main_window.h"
#include "ui/model/studio_document.h"
#include "ui/plots/plot_panel.h"
#include "ui/plots/workspace_plot.h"

namespace fivebar::ui {
namespace {

const std::vector<std::string> kDefaultModes{"linear", "saturated", "awcs", "awca"};

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

struct ChecksOutcome {
  std::vector<lesson::CheckResult> results;
  std::string error;
};

const QColor kAnnotationColor(0x20, 0x20, 0x20);

}  // namespace

bool LessonSession::equalAxes(const QString& plotId) {
  // The plots drawn to scale (PlotPanel::setEqualAxes in their constructors).
  return plotId == QLatin1String("workspace") || plotId == QLatin1String("velocity_locus") ||
         plotId == QLatin1String("nyquist");
}

namespace {}  // namespace

LessonSession::LessonSession(MainWindow* window) : QObject(window), w_(window) {
  connect(w_, &MainWindow::studyShown, this, &LessonSession::onStudyShown);
  // A file opened over the lesson ends it (the document is the file's then).
  connect(w_->document(), &StudioDocument::paramsChanged, this, [this] {
    if (active() && !w_->document()->inLesson()) close();
  });
}

LessonSession::~LessonSession() {
  if (cancel_) cancel_->store(true);
  for (QFutureWatcherBase* wch : findChildren<QFutureWatcherBase*>()) wch->waitForFinished();
}

const lesson::Lesson* LessonSession::findBuiltin(const QString& name) {
  const std::string n = name.toStdString();
  if (const lesson::Lesson* l = lesson::findBuiltinLesson(n)) return l;
  const lesson::Lesson* found = nullptr;
  for (const lesson::Lesson& l : lesson::builtinLessons()) {
    const auto dash = l.id.find('-');
    if (dash != std::string::npos && l.id.substr(dash + 1) == n) {
      if (found) return nullptr;  // ambiguous
      found = &l;
    }
  }
  return found;
}

bool LessonSession::openNameOrFile(const QString& nameOrFile, int step, QString* error) {
  if (const lesson::Lesson* l = findBuiltin(nameOrFile)) return open(*l, step, error);
  if (!QFileInfo::exists(nameOrFile)) {
    QStringList ids;
    for (const lesson::Lesson& l : lesson::builtinLessons()) ids << q(l.id);
    if (error)
      *error = tr("no built-in lesson \"%1\" and no such file (built-in: %2)")
                   .arg(nameOrFile, ids.join(", "));
    return false;
  }
  try {
    const lesson::Lesson l = lesson::readLessonFile(nameOrFile.toStdString());
    return open(l, step, error);
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

bool LessonSession::open(const lesson::Lesson& l, int step, QString* error) {
  if (step < 0 || step >= static_cast<int>(l.steps.size())) {
    if (error) *error = tr("step: expected 1 to %1, got %2").arg(l.steps.size()).arg(step + 1);
    return false;
  }
  // The step's set first: a refused lesson changes nothing.
  try {
    (void)lesson::applyStep(lesson::lessonBaseSet(), l, step);
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
  if (!active()) enter();
  lesson_ = std::make_shared<const lesson::Lesson>(l);
  updateShortcuts();
  return goTo(step, error);
}

void LessonSession::ensureDock() {
  if (dock_) return;
  pane_ = new LessonPane;
  dock_ = new QDockWidget(tr("Lesson"), w_);
  dock_->setObjectName("dock_lesson");
  dock_->setWidget(pane_);
  dock_->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable |
                     QDockWidget::DockWidgetClosable);
  dock_->installEventFilter(this);
  dock_->hide();
  connect(pane_, &LessonPane::nextRequested, this, &LessonSession::next);
  connect(pane_, &LessonPane::backRequested, this, &LessonSession::back);
  connect(pane_, &LessonPane::resetRequested, this, &LessonSession::resetStep);
  connect(pane_, &LessonPane::closeRequested, this, &LessonSession::close);
  connect(pane_, &LessonPane::answerGiven, this, [this](const QString& given) { answer(given); });
  // Page Down / Page Up while the pane or a plot has the focus (no other shortcut uses them).
  std::vector<QWidget*> scopes{pane_};
  for (PlotPanel* p : w_->plots()) {
    scopes.push_back(p);
    p->plot()->setFocusPolicy(Qt::ClickFocus);
  }
  for (QWidget* scope : scopes) {
    auto* down = new QShortcut(QKeySequence(Qt::Key_PageDown), scope);
    down->setContext(Qt::WidgetWithChildrenShortcut);
    connect(down, &QShortcut::activated, this, &LessonSession::next);
    auto* up = new QShortcut(QKeySequence(Qt::Key_PageUp), scope);
    up->setContext(Qt::WidgetWithChildrenShortcut);
    connect(up, &QShortcut::activated, this, &LessonSession::back);
    shortcuts_.push_back(down);
    shortcuts_.push_back(up);
  }
  // In presentation mode the pane is hidden and the plots seldom have the focus: Page Down /
  // Page Up (a clicker's keys) anywhere in the window then.
  for (Qt::Key key : {Qt::Key_PageDown, Qt::Key_PageUp}) {
    auto* s = new QShortcut(QKeySequence(key), w_);
    s->setContext(Qt::WindowShortcut);
    connect(s, &QShortcut::activated, this,
            key == Qt::Key_PageDown ? &LessonSession::next : &LessonSession::back);
    windowShortcuts_.push_back(s);
  }
  PresentationMode* pm = w_->presentation();
  pm->setViewKeeper([this](PlotPanel* p) { return active() && applyView(p); });
  connect(pm, &PresentationMode::activeChanged, this, [this] {
    updateShortcuts();
    if (active()) setCovers(!revealed_);  // the answer controls on the cover, or in the pane
  });
  updateShortcuts();
}

void LessonSession::updateShortcuts() {
  // Never both sets at once: two shortcuts on one key would be ambiguous and neither fire.
  const bool presenting = w_->presentation()->active();
  for (QShortcut* s : shortcuts_) s->setEnabled(active() && !presenting);
  for (QShortcut* s : windowShortcuts_) s->setEnabled(active() && presenting);
}

void LessonSession::enter() {
  ensureDock();
  savedModes_ = w_->selectedModes();
  savedLayout_ = w_->saveState();
  workspaceWasVisible_ = !w_->workspacePlot()->isHidden();
  userSet_ = w_->document()->params();
  savedViews_.clear();
  for (PlotPanel* p : w_->plots()) {
    const QList<QCPAxisRect*> rects = p->plot()->axisRects();
    for (int r = 0; r < rects.size(); ++r)
      for (int a = 0; a < 2; ++a) {
        QCPAxis* axis = rects[r]->axis(a == 0 ? QCPAxis::atBottom : QCPAxis::atLeft);
        savedViews_.push_back({p->id(), r, a, axis->range().lower, axis->range().upper});
      }
  }
  restoreViewsPending_ = false;
  w_->addDockWidget(Qt::LeftDockWidgetArea, dock_);
  dock_->show();
  if (QDockWidget* params = w_->findChild<QDockWidget*>("dock_params")) {
    w_->splitDockWidget(dock_, params, Qt::Vertical);
    w_->resizeDocks({dock_, params}, {w_->height() * 3 / 5, w_->height() * 2 / 5}, Qt::Vertical);
  }
  w_->setLessonActions(true);
}

void LessonSession::close() {
  if (!active()) return;
  cancelChecks();
  clearAnnotations();
  setCovers(false);
  lesson_.reset();
  updateShortcuts();
  w_->presentation()->setCaption({});
  w_->presentation()->setPlots({});
  w_->presentation()->leave();  // its saved layout is the lesson's
  if (w_->document()->inLesson())
    w_->document()->endLesson();  // the user's set and history; a run of it follows
  w_->setSelectedModes(savedModes_);
  w_->workspacePlot()->setVisible(workspaceWasVisible_);
  dock_->removeEventFilter(this);
  dock_->hide();
  dock_->installEventFilter(this);
  w_->restoreState(savedLayout_);
  restoreViewsPending_ = true;  // once the user's run is on screen
  w_->setLessonActions(false);
  emit closed();
}

bool LessonSession::goTo(int index, QString* error) {
  if (!lesson_ || index < 0 || index >= stepCount()) {
    if (error) *error = tr("step: expected 1 to %1, got %2").arg(stepCount()).arg(index + 1);
    return false;
  }
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(index)];
  ParamSet set;
  try {
    set = lesson::applyStep(lesson::lessonBaseSet(), *lesson_, index);
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    pane_->showChecksError(QString::fromUtf8(e.what()));
    return false;
  }
  // The focus of the views (one for all plots: the studio's focus mode).
  for (const lesson::PlotView& v : s.views)
    if (!v.focus.empty())
      for (AwMode m : allModes())
        if (name(m) == v.focus) set.anti_windup.mode = m;
  cancelChecks();
  clearAnnotations();
  setCovers(false);
  step_ = index;
  stepSet_ = set;
  revealed_ = !s.exercise.has_value();
  verdict_.clear();

  std::vector<std::string> modes;
  for (const std::string& m : s.modes.empty() ? kDefaultModes : s.modes)
    for (AwMode known : allModes())
      if (name(known) == m) modes.push_back(m);
  w_->setSelectedModes(modes.empty() ? kDefaultModes : modes);
  StudioDocument* doc = w_->document();
  if (doc->inLesson())
    doc->setLessonParams(set);
  else
    doc->beginLesson(set);
  arrangePlots(s);
  pane_->showStep(*lesson_, index);
  setCovers(!revealed_);
  startChecks();
  syncPresentation();
  emit stepChanged(index);
  return true;
}

void LessonSession::syncPresentation() {
  PresentationMode* pm = w_->presentation();
  if (!active()) {
    pm->setPlots({});
    pm->setCaption({});
    return;
  }
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(step_)];
  QStringList ids;
  for (const std::string& id : s.plots) ids << q(id);
  pm->setCaption(caption());
  pm->setPlots(ids);
  if (pm->active()) setCovers(!revealed_);  // the covers follow the plots on the stage
}

QString LessonSession::caption() const {
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(step_)];
  const QString c = tr("%1 — step %2 of %3: %4")
                        .arg(q(lesson_->title).toHtmlEscaped())
                        .arg(step_ + 1)
                        .arg(stepCount())
                        .arg(q(s.title).toHtmlEscaped());
  if (verdict_.isEmpty()) return c;
  // Answered in presentation mode: the verdict under the title (the pane is hidden).
  const double pt = QApplication::font().pointSizeF() * w_->presentation()->scale();
  return QStringLiteral("%1<br><span style='font-weight:normal; font-size:%2pt'>%3</span>")
      .arg(c.toHtmlEscaped())
      .arg(std::max(6.0, pt), 0, 'f', 1)
      .arg(verdict_);
}

void LessonSession::next() {
  if (active() && step_ + 1 < stepCount()) goTo(step_ + 1);
}

void LessonSession::back() {
  if (active() && step_ > 0) goTo(step_ - 1);
}

void LessonSession::resetStep() {
  if (active()) goTo(step_);
}

void LessonSession::arrangePlots(const lesson::Step& s) {
  if (s.plots.empty() || w_->presentation()->active()) return;
  QStringList ids;
  for (const std::string& id : s.plots) ids << q(id);
  // Every plot dock, and the other panels of the right and bottom, out of the way; the
  // step's plots stacked right of the workspace (or filling the window without it), the
  // first one largest.
  for (QDockWidget* d : w_->findChildren<QDockWidget*>(QString(), Qt::FindDirectChildrenOnly)) {
    if (d == dock_ || d->objectName() == "dock_params" || d->objectName() == "dock_link") continue;
    w_->removeDockWidget(d);
    d->hide();
  }
  w_->workspacePlot()->setVisible(ids.contains("workspace"));
  QDockWidget* prev = nullptr;
  QList<QDockWidget*> shown;
  for (const QString& id : ids) {
    QDockWidget* d = w_->plotDock(id);
    if (!d) continue;
    d->setFloating(false);
    if (!prev)
      w_->addDockWidget(Qt::RightDockWidgetArea, d);
    else
      w_->splitDockWidget(prev, d, Qt::Vertical);
    d->show();
    prev = d;
    shown << d;
  }
  if (shown.size() > 1) {
    QList<int> sizes;
    for (int i = 0; i < shown.size(); ++i) sizes << (i == 0 ? 3 : 2);
    w_->resizeDocks(shown, sizes, Qt::Vertical);
  }
  if (!shown.isEmpty()) {
    const int rest = w_->width() - (dock_->isVisible() ? dock_->width() : 0);
    const bool workspace = ids.contains("workspace");
    const int col = workspace ? rest * 45 / 100 : rest;
    w_->resizeDocks({shown.front()}, {col}, Qt::Horizontal);
  }
}

void LessonSession::onStudyShown() {
  const auto study = w_->currentStudy();
  if (!study) return;
  if (restoreViewsPending_ && !active() && sameParams(study->params, userSet_)) {
    restoreViewsPending_ = false;
    for (const AxisView& v : savedViews_) {
      PlotPanel* p = w_->plot(v.plot);
      if (!p) continue;
      const QList<QCPAxisRect*> rects = p->plot()->axisRects();
      if (v.rect >= rects.size()) continue;
      rects[v.rect]->axis(v.axis == 0 ? QCPAxis::atBottom : QCPAxis::atLeft)->setRange(v.lo, v.hi);
    }
    for (PlotPanel* p : w_->plots()) p->redraw();
    return;
  }
  if (!active() || !sameParams(study->params, w_->document()->params())) return;
  applyViews();
  clearAnnotations();
  addAnnotations(lesson_->steps[static_cast<size_t>(step_)]);
  for (PlotPanel* p : w_->plots()) p->redraw();
}

void LessonSession::applyViews() {
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(step_)];
  for (const lesson::PlotView& v : s.views)
    if (PlotPanel* p = w_->plot(q(v.plot))) applyView(p);
}

bool LessonSession::applyView(PlotPanel* p) {
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(step_)];
  bool applied = false;
  for (const lesson::PlotView& v : s.views) {
    if (q(v.plot) != p->id() || (!v.x_range && !v.y_range)) continue;
    for (QCPAxisRect* r : p->plot()->axisRects()) {
      QCPAxis* xa = r->axis(QCPAxis::atBottom);
      QCPAxis* ya = r->axis(QCPAxis::atLeft);
      if (v.x_range) xa->setRange(v.x_range->first, v.x_range->second);
      if (v.y_range) ya->setRange(v.y_range->first, v.y_range->second);
      if (v.x_range && v.y_range && equalAxes(p->id())) {
        // 1 m = 1 m (or 1 = 1): the smallest equally scaled view holding both ranges.
        const double w = std::max(1, r->width()), h = std::max(1, r->height());
        const double dx = v.x_range->second - v.x_range->first;
        const double dy = v.y_range->second - v.y_range->first;
        const double k = std::max(dx / w, dy / h);
        const double cx = 0.5 * (v.x_range->first + v.x_range->second);
        const double cy = 0.5 * (v.y_range->first + v.y_range->second);
        xa->setRange(cx - 0.5 * k * w, cx + 0.5 * k * w);
        ya->setRange(cy - 0.5 * k * h, cy + 0.5 * k * h);
      }
    }
    p->holdView();
    applied = true;
  }
  return applied;
}

void LessonSession::clearAnnotations() {
  for (const auto& item : annotations_)
    if (item) item->parentPlot()->removeItem(item.data());
  annotations_.clear();
}

void LessonSession::addAnnotations(const lesson::Step& s) {
  for (const lesson::Annotation& a : s.annotations) {
    PlotPanel* p = w_->plot(q(a.plot));
    if (!p) continue;
    QCustomPlot* cp = p->plot();
    QCPAxisRect* rect = cp->axisRect();
    QCPAxis* xa = rect->axis(QCPAxis::atBottom);
    QCPAxis* ya = rect->axis(QCPAxis::atLeft);
    const QFont font(p->font().family(), 9, QFont::Bold);
    auto text = [&](double x, double y, Qt::Alignment align) {
      auto* t = new QCPItemText(cp);
      t->position->setAxes(xa, ya);
      t->position->setCoords(x, y);
      t->setClipAxisRect(rect);
      t->setPositionAlignment(align);
      t->setText(q(a.text));
      t->setFont(font);
      t->setColor(kAnnotationColor);
      t->setBrush(QColor(255, 255, 255, 210));
      t->setPadding(QMargins(3, 1, 3, 1));
      t->setObjectName("lesson_annotation");
      annotations_.emplace_back(t);
      return t;
    };
    if (a.kind == "arrow") {
      auto* line = new QCPItemLine(cp);
      line->start->setAxes(xa, ya);
      line->end->setAxes(xa, ya);
      line->start->setCoords(a.x0, a.y0);
      line->end->setCoords(a.x1, a.y1);
      line->setClipAxisRect(rect);
      line->setPen(QPen(kAnnotationColor, 1.6));
      line->setHead(QCPLineEnding(QCPLineEnding::esSpikeArrow, 9, 12));
      line->setObjectName("lesson_annotation");
      annotations_.emplace_back(line);
      if (!a.text.empty()) text(a.x0, a.y0, Qt::AlignHCenter | Qt::AlignBottom);
    } else if (a.kind == "label") {
      text(a.x0, a.y0, Qt::AlignLeft | Qt::AlignVCenter);
    } else if (a.kind == "band") {
      auto* band = new QCPItemRect(cp);
      for (QCPItemPosition* pos : {band->topLeft, band->bottomRight}) {
        pos->setAxes(xa, ya);
        pos->setAxisRect(rect);
        if (a.vertical)
          pos->setTypeY(QCPItemPosition::ptAxisRectRatio);
        else
          pos->setTypeX(QCPItemPosition::ptAxisRectRatio);
      }
      if (a.vertical) {
        band->topLeft->setCoords(std::min(a.x0, a.x1), 0);
        band->bottomRight->setCoords(std::max(a.x0, a.x1), 1);
      } else {
        band->topLeft->setCoords(0, std::max(a.y0, a.y1));
        band->bottomRight->setCoords(1, std::min(a.y0, a.y1));
      }
      band->setClipAxisRect(rect);
      band->setPen(QPen(QColor(0xc8, 0x96, 0x00), 1, Qt::DashLine));
      band->setBrush(QColor(0xff, 0xd2, 0x4d, 70));
      band->setObjectName("lesson_annotation");
      annotations_.emplace_back(band);
      if (!a.text.empty()) {
        QCPItemText* t = text(0, 0, Qt::AlignLeft | Qt::AlignTop);
        t->position->setAxisRect(rect);
        if (a.vertical) {
          t->position->setTypeY(QCPItemPosition::ptAxisRectRatio);
          t->position->setCoords(std::min(a.x0, a.x1), 0.02);
        } else {
          t->position->setTypeX(QCPItemPosition::ptAxisRectRatio);
          t->position->setCoords(0.01, std::max(a.y0, a.y1));
        }
      }
    }
  }
}

int LessonSession::annotationCount() const {
  int n = 0;
  for (const auto& item : annotations_)
    if (item) ++n;
  return n;
}

QStringList LessonSession::coveredPlots() const {
  QStringList out;
  for (auto it = covers_.begin(); it != covers_.end(); ++it)
    if (it.value() && !it.value()->isHidden()) out << it.key();
  return out;
}

ExerciseCover* LessonSession::cover(const QString& plotId) const {
  return covers_.value(plotId);
}

void LessonSession::setCovers(bool on) {
  for (auto it = covers_.begin(); it != covers_.end(); ++it)
    if (it.value()) it.value()->hide();
  if (!on || !lesson_) return;
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(step_)];
  if (!s.exercise) return;
  QStringList ids;
  for (const std::string& id : s.plots) ids << q(id);
  if (ids.isEmpty())
    for (PlotPanel* p : w_->plots()) ids << p->id();
  // The question on the plots too: in presentation mode the class reads it there, and the
  // Lesson pane being hidden, the first plot on the stage carries the answer controls.
  PresentationMode* pm = w_->presentation();
  const bool presenting = pm->active();
  const double f = presenting ? pm->scale() : 1.0;
  QString withControls;
  for (const QString& id : presenting ? pm->shownPlots() : QStringList())
    if (withControls.isEmpty() && ids.contains(id)) withControls = id;
  const QString hint = presenting ? tr("Answer on the larger plot: the result is shown then.")
                                  : tr("Answer in the Lesson pane: the result is shown then.");
  for (const QString& id : ids) {
    PlotPanel* p = w_->plot(id);
    if (!p) continue;
    QPointer<ExerciseCover>& cover = covers_[id];
    if (!cover) {
      cover = new ExerciseCover(p);
      p->installEventFilter(this);
      connect(cover.data(), &ExerciseCover::answerGiven, this,
              [this, c = cover.data()](const QString& given) {
                pane_->setInput(c->choiceIndex(), c->numberText());  // the pane shows it too
                answer(given);
              });
    }
    const bool controls = id == withControls;
    cover->setExercise(*s.exercise, f, controls, hint);
    if (controls) cover->setInput(pane_->choiceIndex(), pane_->numberText());
    cover->setGeometry(p->rect());
    cover->show();
    cover->raise();
  }
}

bool LessonSession::eventFilter(QObject* watched, QEvent* event) {
  if (watched == dock_ && event->type() == QEvent::Close && active()) {
    close();
    return false;
  }
  if (event->type() == QEvent::Resize)
    for (auto it = covers_.begin(); it != covers_.end(); ++it)
      if (it.value() && it.value()->parentWidget() == watched)
        it.value()->setGeometry(static_cast<QWidget*>(watched)->rect());
  return QObject::eventFilter(watched, event);
}

bool LessonSession::answer(const QString& given) {
  if (!active()) return false;
  const lesson::Step& s = lesson_->steps[static_cast<size_t>(step_)];
  if (!s.exercise) return true;
  const lesson::Exercise& e = *s.exercise;
  const bool right = e.isRight(given.toStdString());
  QString rightAnswer;
  if (e.kind == "choice") {
    if (e.answer_index >= 0 && e.answer_index < static_cast<int>(e.choices.size()))
      rightAnswer = q(e.choices[static_cast<size_t>(e.answer_index)]);
  } else {
    rightAnswer = QStringLiteral("%1 ± %2 %3").arg(e.answer).arg(e.tolerance).arg(q(e.unit));
  }
  revealed_ = true;
  pane_->showVerdict(right, rightAnswer, q(e.explanation));
  pane_->setChecksRevealed(true);
  setCovers(false);
  verdict_ = LessonPane::verdictHtml(right, rightAnswer, q(e.explanation));
  if (w_->presentation()->active()) w_->presentation()->setCaption(caption());
  return right;
}

void LessonSession::cancelChecks() {
  if (cancel_) cancel_->store(true);
  cancel_.reset();
  ++checkGen_;
  checksDone_ = false;
  results_.clear();
  checksError_.clear();
}

void LessonSession::startChecks() {
  cancelChecks();
  pane_->showChecksRunning();
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  cancel_ = cancel;
  const int gen = checkGen_;
  auto out = std::make_shared<ChecksOutcome>();
  const std::shared_ptr<const lesson::Lesson> l = lesson_;
  const int step = step_;
  auto* watcher = new QFutureWatcher<void>(this);
  connect(watcher, &QFutureWatcherBase::finished, this, [this, watcher, gen, out] {
    watcher->deleteLater();
    if (gen != checkGen_) return;  // an older step's checks
    checksDone_ = true;
    results_ = out->results;
    checksError_ = q(out->error);
    if (!checksError_.isEmpty())
      pane_->showChecksError(checksError_);
    else
      pane_->showChecks(results_);
    emit checksFinished();
  });
  watcher->setFuture(QtConcurrent::run([l, step, cancel, out] {
    try {
      out->results = lesson::evaluateChecks(lesson::lessonBaseSet(), *l, step,
                                            [cancel] { return cancel->load(); });
    } catch (const std::exception& e) {
      out->error = e.what();
    }
  }));
}

}  // namespace fivebar::ui
