#include "ui/widgets/sweep_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "core/params/param_validate.hpp"
#include "core/params/schema.hpp"
#include "ui/atomic_save.h"
#include "ui/model/mode_style.h"
#include "ui/model/studio_document.h"
#include "ui/plots/sweep_plot.h"
#include "ui/widgets/tune_dialog.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

double finiteOr(double v, double fallback) {
  return std::isfinite(v) ? v : fallback;
}

}  // namespace

QStringList sweepablePaths() {
  QStringList out;
  for (const FieldSpec* f : schemaFields()) {
    if (f->path.find("[]") != std::string::npos) continue;  // list elements
    if (f->type == FieldType::Number) out << q(f->path);
    if (f->type == FieldType::Pair) out << q(f->path + "[0]") << q(f->path + "[1]");
  }
  return out;
}

QString sweepPathTooltip(const std::string& path) {
  const FieldSpec* f = findFieldSpec(path);
  if (!f) return {};
  QString t = q(f->meaning);
  if (!f->unit.empty()) t += QStringLiteral(" [%1]").arg(q(f->unit));
  t += QStringLiteral("\nbound: %1").arg(q(f->boundText()));
  if (!f->equation.empty()) t += QStringLiteral("; %1").arg(q(f->equation));
  if (path == "anti_windup.T1")
    t += QStringLiteral("\nA flat direction: ") + flatDirectionWhy(path) + QStringLiteral(".");
  return t;
}

SweepPanel::SweepPanel(StudioDocument* doc, QWidget* parent)
    : QWidget(parent), doc_(doc), worker_(new SweepWorker(this)), plot_(new SweepPlot(this)) {
  setObjectName("sweep_panel");
  auto* box = new QVBoxLayout(this);
  box->setContentsMargins(4, 4, 4, 4);
  box->setSpacing(3);
  box->addWidget(buildAxis(0));
  axis2Row_ = buildAxis(1);
  box->addWidget(axis2Row_);

  auto* row = new QHBoxLayout;
  row->addWidget(new QLabel(tr("Mode"), this));
  mode_ = new QComboBox(this);
  mode_->setObjectName("sweep_mode");
  mode_->addItem(tr("current"), QString());
  for (AwMode m : allModes()) mode_->addItem(modeIcon(m), modeLabel(m), q(name(m)));
  mode_->setToolTip(tr("The anti-windup mode every point runs in (current: the document's)"));
  row->addWidget(mode_);
  row->addWidget(new QLabel(tr("Metric"), this));
  metric_ = new QComboBox(this);
  metric_->setObjectName("sweep_metric");
  for (const std::string& m : sweepMetrics()) metric_->addItem(metricAxisTitle(m), q(m));
  metric_->setCurrentIndex(metric_->findData(QStringLiteral("cycle_time")));
  metric_->setItemData(metric_->findData(q(kMaxOverload)),
                       tr("Overload map: the largest speed factor of the scenario each point "
                          "survives without diverging (bisection; one run per step)"),
                       Qt::ToolTipRole);
  row->addWidget(metric_);
  run_ = new QPushButton(tr("Run sweep"), this);
  run_->setObjectName("sweep_run");
  run_->setDefault(true);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName("sweep_cancel");
  cancel_->setToolTip(tr("Stop the sweep; the points done are kept"));
  progress_ = new QProgressBar(this);
  progress_->setObjectName("sweep_progress");
  progress_->setTextVisible(true);
  progress_->setMinimumWidth(120);
  tune_ = new QPushButton(tr("Tune…"), this);
  tune_->setObjectName("sweep_tune");
  tune_->setToolTip(
      tr("Minimize an objective over the chosen parameters (the tuner of "
         "`fivebar tune`)"));
  row->addWidget(run_);
  row->addWidget(cancel_);
  row->addWidget(progress_, 1);
  row->addWidget(tune_);
  box->addLayout(row);

  auto* rrow = new QHBoxLayout;
  rrow->addWidget(new QLabel(tr("Results"), this));
  results_ = new QComboBox(this);
  results_->setObjectName("sweep_results");
  results_->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
  results_->setMinimumContentsLength(28);
  results_->setToolTip(
      tr("The sweeps of this session, kept with the parameter set they were "
         "made of"));
  rrow->addWidget(results_, 1);
  csv_ = new QPushButton(tr("CSV…"), this);
  csv_->setToolTip(tr("Export the sweep on screen as CSV (the columns of `fivebar sweep`)"));
  image_ = new QPushButton(tr("PNG/PDF…"), this);
  image_->setToolTip(tr("Export the plot as PNG or PDF"));
  rrow->addWidget(csv_);
  rrow->addWidget(image_);
  box->addLayout(rrow);
  status_ = new QLabel(this);
  status_->setObjectName("sweep_status");
  status_->setWordWrap(true);
  box->addWidget(status_);
  box->addWidget(plot_, 1);

  connect(run_, &QPushButton::clicked, this, [this] {
    QString err;
    if (!startSweep(&err) && !err.isEmpty()) status_->setText(err);
  });
  connect(cancel_, &QPushButton::clicked, this, &SweepPanel::cancelSweep);
  connect(tune_, &QPushButton::clicked, this, &SweepPanel::openTune);
  connect(csv_, &QPushButton::clicked, this, &SweepPanel::exportCsvDialog);
  connect(image_, &QPushButton::clicked, this, &SweepPanel::exportImageDialog);
  connect(second_, &QCheckBox::toggled, this, [this](bool on) {
    for (QWidget* w : {static_cast<QWidget*>(axes_[1].path), static_cast<QWidget*>(axes_[1].lo),
                       static_cast<QWidget*>(axes_[1].hi), static_cast<QWidget*>(axes_[1].n),
                       static_cast<QWidget*>(axes_[1].log)})
      w->setEnabled(on);
  });
  connect(results_, &QComboBox::activated, this, [this](int i) {
    if (i >= 0 && i < static_cast<int>(kept_.size())) plot_->setRun(kept_[i], doc_->params());
  });
  connect(worker_, &SweepWorker::progress, this, [this](qulonglong done, qulonglong total) {
    progress_->setMaximum(static_cast<int>(std::min<qulonglong>(total, 1u << 30)));
    progress_->setValue(static_cast<int>(std::min<qulonglong>(done, 1u << 30)));
  });
  connect(worker_, &SweepWorker::finished, this, &SweepPanel::onFinished);
  connect(worker_, &SweepWorker::failed, this, [this](const QString& msg) {
    status_->setText(tr("The sweep could not run: %1").arg(msg));
    updateButtons();
  });
  connect(plot_, &SweepPlot::pointClicked, this,
          [this](qulonglong i) { applyPoint(static_cast<size_t>(i)); });
  connect(doc_, &StudioDocument::paramsChanged, this, &SweepPanel::onDocumentChanged);

  // Defaults: T2 (the question), then the first axis of saturation.
  const QString first = QStringLiteral("anti_windup.T2");
  const QString second = QStringLiteral("saturation.u_max[0]");
  axes_[0].path->setCurrentIndex(axes_[0].path->findData(first));
  axes_[1].path->setCurrentIndex(axes_[1].path->findData(second));
  pickDefaults(0);
  pickDefaults(1);
  second_->setChecked(true);
  second_->setChecked(false);
  updateButtons();
}

SweepPanel::~SweepPanel() {
  worker_->cancel();
}

QWidget* SweepPanel::buildAxis(int i) {
  auto* w = new QWidget(this);
  auto* row = new QHBoxLayout(w);
  row->setContentsMargins(0, 0, 0, 0);
  AxisRow& a = axes_[i];
  if (i == 0) {
    row->addWidget(new QLabel(tr("Vary"), w));
  } else {
    second_ = new QCheckBox(tr("and"), w);
    second_->setObjectName("sweep_second");
    second_->setToolTip(tr("A second parameter: a 2-D grid drawn as a heat map"));
    row->addWidget(second_);
  }
  a.path = new QComboBox(w);
  a.path->setObjectName(QStringLiteral("sweep_path%1").arg(i));
  a.path->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  for (const QString& p : sweepablePaths()) {
    a.path->addItem(p, p);
    a.path->setItemData(a.path->count() - 1, sweepPathTooltip(p.toStdString()), Qt::ToolTipRole);
  }
  const auto spin = [w] {
    auto* s = new QDoubleSpinBox(w);
    s->setDecimals(6);
    s->setRange(-1e9, 1e9);
    s->setKeyboardTracking(false);
    s->setMinimumWidth(90);
    return s;
  };
  a.lo = spin();
  a.hi = spin();
  a.n = new QSpinBox(w);
  a.n->setRange(1, tune::kMaxAxisPoints);
  a.n->setValue(i == 0 ? 20 : 10);
  a.n->setToolTip(tr("Points on this axis (the grid has the product of both)"));
  a.log = new QCheckBox(tr("log"), w);
  a.log->setToolTip(tr("Geometric spacing (needs a positive range)"));
  row->addWidget(a.path);
  row->addWidget(new QLabel(tr("from"), w));
  row->addWidget(a.lo);
  row->addWidget(new QLabel(tr("to"), w));
  row->addWidget(a.hi);
  row->addWidget(new QLabel(tr("N"), w));
  row->addWidget(a.n);
  row->addWidget(a.log);
  row->addStretch(1);
  connect(a.path, &QComboBox::activated, this, [this, i] { pickDefaults(i); });
  connect(a.path, &QComboBox::currentIndexChanged, this, [this, i] {
    axes_[i].path->setToolTip(
        sweepPathTooltip(axes_[i].path->currentData().toString().toStdString()));
  });
  return w;
}

void SweepPanel::pickDefaults(int i) {
  AxisRow& a = axes_[i];
  const std::string path = a.path->currentData().toString().toStdString();
  const FieldSpec* f = findFieldSpec(path);
  if (!f) return;
  double v = 1.0;
  try {
    v = getNumber(doc_->params(), path);
  } catch (const std::exception&) {
  }
  // Around the current value: a factor 4 either way for a positive one, within the bounds.
  double lo = v > 0 ? v / 4 : v - 1, hi = v > 0 ? v * 4 : v + 1;
  const double eps = 1e-9 * std::max(1.0, std::abs(v));
  if (std::isfinite(f->lo)) lo = std::max(lo, f->lo + (f->loOpen ? eps : 0.0));
  if (std::isfinite(f->hi)) hi = std::min(hi, f->hi - (f->hiOpen ? eps : 0.0));
  // A cross bound (T2 < T1): stay below the other field's value (strict: by 1 %, which the
  // spin box's six decimals keep).
  for (const CrossBound& c : f->cross) try {
      const double o = getNumber(doc_->params(), c.other);
      if (o > lo) hi = std::min(hi, c.strict ? o * 0.99 : o);
    } catch (const std::exception&) {
    }
  a.lo->setRange(finiteOr(f->lo, -1e9), finiteOr(f->hi, 1e9));
  a.hi->setRange(finiteOr(f->lo, -1e9), finiteOr(f->hi, 1e9));
  a.lo->setValue(lo);
  a.hi->setValue(hi);
  a.log->setChecked(lo > 0 && hi / lo >= 10);
}

void SweepPanel::setAxis(int i, const QString& path, double lo, double hi, int n, bool log) {
  AxisRow& a = axes_[i];
  a.path->setCurrentIndex(a.path->findData(path));
  pickDefaults(i);
  a.lo->setValue(lo);
  a.hi->setValue(hi);
  a.n->setValue(n);
  a.log->setChecked(log);
  if (i == 1) setSecondAxis(true);
}

void SweepPanel::setSecondAxis(bool on) {
  second_->setChecked(on);
}

void SweepPanel::setMode(const QString& mode) {
  mode_->setCurrentIndex(std::max(0, mode_->findData(mode)));
}

void SweepPanel::setMetric(const QString& metric) {
  const int i = metric_->findData(metric);
  if (i >= 0) metric_->setCurrentIndex(i);
}

QString SweepPanel::axisSpec(int i) const {
  const AxisRow& a = axes_[i];
  QString s = QStringLiteral("%1=%2:%3:%4")
                  .arg(a.path->currentData().toString(), q(numberText(a.lo->value())),
                       q(numberText(a.hi->value())))
                  .arg(a.n->value());
  if (a.log->isChecked()) s += QStringLiteral(":log");
  return s;
}

bool SweepPanel::running() const {
  return worker_->busy();
}

SweepRunPtr SweepPanel::shown() const {
  return plot_->run();
}

bool SweepPanel::startSweep(QString* error) {
  if (worker_->busy()) {
    if (error) *error = tr("A sweep is running.");
    return false;
  }
  tune::SweepSpec spec;
  QStringList said;
  try {
    spec.base = withScenarioInlined(doc_->params());
    validate(spec.base);
    const int axes = second_->isChecked() ? 2 : 1;
    for (int i = 0; i < axes; ++i) {
      const AxisRow& a = axes_[i];
      spec.axes.push_back(makeSweepAxis(a.path->currentData().toString().toStdString(),
                                        a.lo->value(), a.hi->value(), a.n->value(),
                                        a.log->isChecked()));
      said << axisSpec(i);
    }
    if (axes == 2 && spec.axes[0].path == spec.axes[1].path)
      throw ParamError("--vary", "two different parameters", spec.axes[1].path + " twice");
  } catch (const std::exception& e) {
    if (error) *error = tr("Not swept: %1").arg(QString::fromLocal8Bit(e.what()));
    return false;
  }
  const QString mode = mode_->currentData().toString();
  if (!mode.isEmpty()) spec.modes = {parseEnum<AwMode>(mode.toStdString(), "mode")};
  const std::string metric = metric_->currentData().toString().toStdString();
  if (metric == kMaxOverload) spec.metric = tune::SweepMetric::MaxOverload;
  const AwMode m = spec.modes.empty() ? spec.base.anti_windup.mode : spec.modes.front();
  const QString label = QStringLiteral("%1  %2, %3 — %4")
                            .arg(QTime::currentTime().toString("HH:mm:ss"), said.join(" × "),
                                 modeLabel(m), metricDisplayLabel(metric));
  if (!worker_->start(std::move(spec), metric, paramsHash(doc_->params()), label)) return false;
  progress_->setRange(0, 0);
  status_->setText(tr("Sweeping %1…").arg(said.join(tr(" × "))));
  updateButtons();
  return true;
}

void SweepPanel::cancelSweep() {
  worker_->cancel();
  status_->setText(tr("Cancelling…"));
}

void SweepPanel::onFinished(const SweepRunPtr& run) {
  kept_.push_back(run);
  if (static_cast<int>(kept_.size()) > kKeep) {
    kept_.erase(kept_.begin());
    results_->removeItem(0);
  }
  results_->addItem(run->label);
  results_->setCurrentIndex(results_->count() - 1);
  const tune::SweepResult& r = run->result;
  QString text = tr("%1 of %2 points run in %3 s")
                     .arg(r.rows.size())
                     .arg(r.points)
                     .arg(run->elapsedMs * 1e-3, 0, 'f', 2);
  if (r.cancelled) text += tr(" — cancelled, the points done are kept");
  if (r.skipped > 0) {
    text += tr("; %1 left out by a cross-field bound").arg(r.skipped);
    if (!r.skipped_why.empty()) text += QStringLiteral(" (%1)").arg(q(r.skipped_why.front()));
  }
  status_->setText(text);
  progress_->setRange(0, 1);
  progress_->setValue(r.cancelled ? 0 : 1);
  plot_->setRun(run, doc_->params());
  updateButtons();
  emit sweepFinished(run);
}

void SweepPanel::onDocumentChanged() {
  // Back on a set that was swept (undo, reopened): its newest sweep again. (No hash of the
  // set while nothing was swept: it is computed at every parameter change.)
  const std::string h = kept_.empty() ? std::string() : paramsHash(doc_->params());
  for (size_t i = kept_.size(); i-- > 0;)
    if (kept_[i]->baseHash == h) {
      if (plot_->run() != kept_[i]) {
        results_->setCurrentIndex(static_cast<int>(i));
        plot_->setRun(kept_[i], doc_->params());
        return;
      }
      break;
    }
  plot_->setCurrent(doc_->params());
}

bool SweepPanel::applyPoint(size_t index) {
  const SweepRunPtr run = plot_->run();
  if (!run || !plot_->rowOf(index)) return false;
  const std::vector<double> v = plot_->valuesOf(index);
  ParamSet next = doc_->params();
  QStringList said;
  try {
    for (size_t k = 0; k < v.size(); ++k) {
      setNumber(next, run->spec.axes[k].path, v[k]);
      said << QStringLiteral("%1 = %2").arg(q(run->spec.axes[k].path), q(numberText(v[k])));
    }
    validate(next);
  } catch (const std::exception& e) {
    status_->setText(tr("Not applied: %1").arg(QString::fromLocal8Bit(e.what())));
    return false;
  }
  return doc_->change(next, tr("Sweep point %1").arg(said.join(", ")));
}

void SweepPanel::updateButtons() {
  const bool busy = worker_->busy();
  run_->setEnabled(!busy);
  cancel_->setEnabled(busy);
  const bool has = plot_->run() != nullptr;
  csv_->setEnabled(has);
  image_->setEnabled(has);
}

bool SweepPanel::exportCsv(const QString& path, QString* error) const {
  const SweepRunPtr run = plot_->run();
  if (!run) {
    if (error) *error = tr("No sweep on screen.");
    return false;
  }
  return saveAtomically(path, QByteArray::fromStdString(tune::sweepCsv(run->result)), error);
}

bool SweepPanel::exportImage(const QString& path, QString* error) const {
  return plot_->exportImage(path, error, QSize(1000, 700));
}

void SweepPanel::exportCsvDialog() {
  const QString path =
      QFileDialog::getSaveFileName(this, tr("Export sweep"), "sweep.csv", tr("CSV (*.csv)"));
  if (path.isEmpty()) return;
  QString err;
  if (!exportCsv(path, &err)) QMessageBox::warning(this, tr("Export failed"), err);
}

void SweepPanel::exportImageDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Export sweep plot"), "sweep.png",
                                                    tr("PNG (*.png);;PDF (*.pdf)"));
  if (path.isEmpty()) return;
  QString err;
  if (!exportImage(path, &err)) QMessageBox::warning(this, tr("Export failed"), err);
}

void SweepPanel::openTune() {
  QStringList over{axes_[0].path->currentData().toString()};
  if (second_->isChecked()) over << axes_[1].path->currentData().toString();
  auto* dlg = new TuneDialog(doc_, over, mode_->currentData().toString(), this);
  dlg->setAttribute(Qt::WA_DeleteOnClose);
  dlg->show();
}

}  // namespace fivebar::ui
