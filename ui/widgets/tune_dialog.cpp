#include "ui/widgets/tune_dialog.h"

#include <QCheckBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QThread>
#include <QVBoxLayout>
#include <cmath>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_validate.hpp"
#include "core/params/presets.hpp"
#include "core/params/schema.hpp"
#include "ui/model/studio_document.h"
#include "ui/model/sweep_worker.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

QString num(double v) {
  return std::isfinite(v) ? QString::number(v, 'g', 6) : QStringLiteral("–");
}

}  // namespace

struct TuneDialog::Outcome {
  tune::TuneResult result;
  tune::PointResult before, after;  // the current scenario, the chosen mode
  QString error;
};

TuneDialog::TuneDialog(StudioDocument* doc, const QStringList& over, const QString& mode,
                       QWidget* parent)
    : QDialog(parent), doc_(doc), mode_(mode) {
  setObjectName("tune_dialog");
  setWindowTitle(tr("Tune"));
  auto* box = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  over_ = new QLineEdit(over.join(QStringLiteral(",")), this);
  over_->setToolTip(
      tr("The fields tuned (dotted paths, comma-separated), as `fivebar tune "
         "--over`"));
  form->addRow(tr("Over"), over_);
  objective_ = new QLineEdit(QStringLiteral("cycle_time"), this);
  objective_->setObjectName("tune_objective");
  objective_->setToolTip(
      tr("A metric (cycle_time, area, d_max, d_lat_max, dxd_max, delta_max, "
         "t_sat, overshoot; SI units) or a weighted sum: 0.7*cycle_time+300*d_max"));
  form->addRow(tr("Objective"), objective_);
  constraints_ = new QLineEdit(QStringLiteral("no_divergence"), this);
  constraints_->setToolTip(
      tr("Separated by ';': metric bounds (d_max<=0.002), no_limit_cycle, "
         "no_divergence"));
  form->addRow(tr("Constraints"), constraints_);
  auto* scen = new QHBoxLayout;
  scen->addWidget(new QLabel(tr("current"), this));
  for (const Preset& p : presets()) {
    if (!p.patch.contains("scenario")) continue;
    auto* c = new QCheckBox(q(p.name), this);
    c->setToolTip(
        tr("Also the scenario of the preset “%1” (the worst case is minimized)").arg(q(p.title)));
    scen->addWidget(c);
    scenarios_.push_back(c);
  }
  scen->addStretch(1);
  form->addRow(tr("Scenarios"), scen);
  budget_ = new QSpinBox(this);
  budget_->setRange(0, 100000);
  budget_->setSpecialValueText(tr("default"));
  budget_->setToolTip(tr("The most closed-loop runs (points × scenarios); default: the tuner's"));
  form->addRow(tr("Budget (runs)"), budget_);
  box->addLayout(form);

  auto* row = new QHBoxLayout;
  run_ = new QPushButton(tr("Tune"), this);
  run_->setDefault(true);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setEnabled(false);
  progress_ = new QProgressBar(this);
  row->addWidget(run_);
  row->addWidget(cancel_);
  row->addWidget(progress_, 1);
  box->addLayout(row);
  status_ = new QLabel(this);
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  box->addWidget(status_);
  table_ = new QTableWidget(0, 3, this);
  table_->setHorizontalHeaderLabels({tr("current set"), tr("tuned set"), tr("change")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setMinimumHeight(260);
  box->addWidget(table_, 1);
  auto* bottom = new QHBoxLayout;
  apply_ = new QPushButton(tr("Apply tuned set"), this);
  apply_->setEnabled(false);
  apply_->setToolTip(tr("Set the tuned fields in the document (one undo step)"));
  auto* close = new QPushButton(tr("Close"), this);
  bottom->addStretch(1);
  bottom->addWidget(apply_);
  bottom->addWidget(close);
  box->addLayout(bottom);
  resize(620, 560);

  connect(run_, &QPushButton::clicked, this, [this] {
    QString err;
    if (!start(&err)) status_->setText(err);
  });
  connect(cancel_, &QPushButton::clicked, this, &TuneDialog::cancel);
  connect(apply_, &QPushButton::clicked, this, &TuneDialog::applyResult);
  connect(close, &QPushButton::clicked, this, &QDialog::close);
}

TuneDialog::~TuneDialog() {
  cancel_flag_ = true;
  join();
}

void TuneDialog::join() {
  if (thread_) {
    thread_->wait();
    delete thread_.data();
  }
}

bool TuneDialog::start(QString* error) {
  if (busy_.load()) return false;
  tune::TuneSpec spec;
  try {
    const ParamSet p = doc_->params();
    validate(p);
    spec.base = withScenarioInlined(p);
    spec.mode =
        mode_.isEmpty() ? p.anti_windup.mode : parseEnum<AwMode>(mode_.toStdString(), "mode");
    for (const QString& path : over_->text().split(',', Qt::SkipEmptyParts)) {
      const std::string s = path.trimmed().toStdString();
      const FieldSpec* f = findFieldSpec(s);
      if (!f || !f->isNumeric()) throw ParamError("--over", "a numeric field of the schema", s);
      spec.over.push_back(s);
    }
    if (spec.over.empty()) throw ParamError("--over", "at least one field", "none");
    spec.objective = tune::parseObjective(objective_->text().toStdString());
    for (const QString& c : constraints_->text().split(';', Qt::SkipEmptyParts))
      spec.constraints.push_back(tune::parseConstraint(c.trimmed().toStdString()));
    spec.scenarios.push_back(spec.base.scenario);
    spec.scenario_names.emplace_back("current");
    for (QCheckBox* c : scenarios_)
      if (c->isChecked()) {
        spec.scenarios.push_back(
            withScenarioInlined(applyPreset(p, c->text().toStdString())).scenario);
        spec.scenario_names.push_back(c->text().toStdString());
      }
    if (spec.scenarios.size() == 1) {
      spec.scenarios.clear();  // the base set's own
      spec.scenario_names.clear();
    }
    spec.max_runs = budget_->value();
  } catch (const std::exception& e) {
    if (error) *error = tr("Not tuned: %1").arg(QString::fromLocal8Bit(e.what()));
    return false;
  }
  join();
  busy_ = true;
  cancel_flag_ = false;
  pending_ = false;
  tunedPaths_ = spec.over;
  run_->setEnabled(false);
  cancel_->setEnabled(true);
  apply_->setEnabled(false);
  progress_->setRange(0, 0);
  status_->setText(tr("Tuning %1 for %2…").arg(over_->text(), objective_->text()));
  thread_ = QThread::create([this, spec] {
    auto out = std::make_shared<Outcome>();
    tune::TuneCallbacks cb;
    cb.cancel = [this] { return cancel_flag_.load(std::memory_order_relaxed); };
    cb.progress = [this](long done, long budget, const tune::TuneEval&) {
      done_ = done;
      budgetRuns_ = budget;
      if (pending_.exchange(true)) return;
      QMetaObject::invokeMethod(
          this,
          [this] {
            pending_ = false;
            progress_->setRange(0, static_cast<int>(std::max(1L, budgetRuns_.load())));
            progress_->setValue(static_cast<int>(std::min(done_.load(), budgetRuns_.load())));
          },
          Qt::QueuedConnection);
    };
    try {
      out->result = tune::runTune(spec, cb);
      if (!out->result.cancelled) {
        // Side by side in the current scenario: the start set and the tuned one.
        tune::EvalOptions o;
        o.mode = spec.mode;
        o.cancel = cb.cancel;
        out->before = tune::evaluateSet(spec.base, o);
        ParamSet best = spec.base;
        for (size_t k = 0; k < spec.over.size() && k < out->result.optimum.x.size(); ++k)
          setNumber(best, spec.over[k], out->result.optimum.x[k]);
        out->after = tune::evaluateSet(best, o);
        // A Cancel during these two runs leaves their metrics partial: the tuning counts as
        // cancelled then, and nothing is offered to apply.
        if (cb.cancel && cb.cancel()) out->result.cancelled = true;
      }
    } catch (const std::exception& e) {
      out->error = QString::fromLocal8Bit(e.what());
    }
    QMetaObject::invokeMethod(
        this, [this, out] { onFinished(out); }, Qt::QueuedConnection);
  });
  thread_->start(QThread::LowPriority);
  return true;
}

void TuneDialog::onFinished(const std::shared_ptr<Outcome>& out) {
  busy_ = false;
  run_->setEnabled(true);
  cancel_->setEnabled(false);
  progress_->setRange(0, 1);
  progress_->setValue(1);
  table_->setRowCount(0);
  if (!out->error.isEmpty()) {
    status_->setText(tr("The tuner failed: %1").arg(out->error));
    emit tuneFinished();
    return;
  }
  const tune::TuneResult& r = out->result;
  result_ = r;
  if (r.cancelled) {
    status_->setText(tr("Cancelled after %1 runs.").arg(r.runs));
    progress_->setValue(0);
    emit tuneFinished();
    return;
  }
  status_->setText(tr("%1 = %2 at the optimum (start: %3; best grid point: %4), %5 runs%6")
                       .arg(objective_->text(), num(r.optimum.objective), num(r.start.objective),
                            num(r.best_grid.objective))
                       .arg(r.runs)
                       .arg(r.optimum.feasible
                                ? QString()
                                : tr(" — no feasible point: %1").arg(q(r.optimum.why))));
  const auto addRow = [this](const QString& name, double a, double b, const QString& unit) {
    const int i = table_->rowCount();
    table_->insertRow(i);
    table_->setVerticalHeaderItem(
        i, new QTableWidgetItem(unit.isEmpty() ? name : QStringLiteral("%1 [%2]").arg(name, unit)));
    table_->setItem(i, 0, new QTableWidgetItem(num(a)));
    table_->setItem(i, 1, new QTableWidgetItem(num(b)));
    table_->setItem(
        i, 2,
        new QTableWidgetItem(std::isfinite(a) && std::isfinite(b) && a != 0
                                 ? QStringLiteral("%1 %").arg((b / a - 1) * 100, 0, 'f', 1)
                                 : QString()));
  };
  for (size_t k = 0; k < tunedPaths_.size(); ++k)
    addRow(q(tunedPaths_[k]), k < r.start.x.size() ? r.start.x[k] : std::nan(""),
           k < r.optimum.x.size() ? r.optimum.x[k] : std::nan(""), q(unitOf(tunedPaths_[k])));
  addRow(tr("objective (worst case)"), r.start.objective, r.optimum.objective, {});
  for (const std::string& m : metricNames())
    addRow(metricDisplayLabel(m),
           out->before.metrics.diverged
               ? std::nan("")
               : metricValue(out->before.metrics, m) * metricDisplayScale(m),
           out->after.metrics.diverged ? std::nan("")
                                       : metricValue(out->after.metrics, m) * metricDisplayScale(m),
           metricDisplayUnit(m));
  apply_->setEnabled(r.optimum.feasible && r.optimum.x.size() == tunedPaths_.size());
  emit tuneFinished();
}

bool TuneDialog::applyResult() {
  if (!result_ || result_->optimum.x.size() != tunedPaths_.size()) return false;
  ParamSet next = doc_->params();
  QStringList said;
  try {
    for (size_t k = 0; k < tunedPaths_.size(); ++k) {
      setNumber(next, tunedPaths_[k], result_->optimum.x[k]);
      said << QStringLiteral("%1 = %2").arg(q(tunedPaths_[k]),
                                            q(numberText(result_->optimum.x[k])));
    }
    validate(next);
  } catch (const std::exception& e) {
    status_->setText(tr("Not applied: %1").arg(QString::fromLocal8Bit(e.what())));
    return false;
  }
  return doc_->change(next, tr("Tuned %1").arg(said.join(", ")));
}

}  // namespace fivebar::ui
