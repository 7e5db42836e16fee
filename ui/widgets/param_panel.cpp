#include "ui/widgets/param_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QStyle>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>

#include "core/common/error.hpp"
#include "core/control/trajectory.hpp"
#include "core/io/param_files.hpp"
#include "core/model/fivebar.hpp"
#include "core/params/schema.hpp"
#include "ui/model/mode_style.h"
#include "ui/model/studio_document.h"
#include "ui/widgets/number_editor.h"

namespace fivebar::ui {
namespace {

bool isFriction(const QString& key) {
  return key.startsWith("plant.mismatch.viscous") || key.startsWith("plant.mismatch.coulomb");
}

/// A governor field matters: the governor is on and the field is its method's (or both's).
bool governorFieldActive(const QString& key, const GovernorParams& g) {
  if (!g.enabled) return false;
  if (key == "governor.reserve") return g.method == GovernorMethod::Lookahead;
  if (key == "governor.gain_sat" || key == "governor.gain_err" || key == "governor.error_free")
    return g.method == GovernorMethod::Online;
  return true;
}

QString panelStyleSheet() {
  return QStringLiteral(
      "QFrame[invalid=\"true\"] { border: 2px solid #d62728; border-radius: 4px; background-color: "
      "#fff3f2; }"
      "QGroupBox { font-weight: bold; margin-top: 8px; }"
      "QGroupBox::title { subcontrol-origin: margin; left: 6px; padding: 0 3px; }");
}

}  // namespace

ParamPanel::ParamPanel(StudioDocument* doc, QWidget* parent) : QWidget(parent), doc_(doc) {
  setObjectName("paramPanel");
  setStyleSheet(panelStyleSheet());
  auto* box = new QVBoxLayout(this);
  box->setContentsMargins(4, 4, 4, 4);
  box->setSpacing(4);
  for (const QString& g : paramGroups()) box->addWidget(buildGroup(g));
  box->addStretch(1);
  connect(doc_, &StudioDocument::paramsChanged, this, [this] { syncFromDocument(); });
  setLinkedUmax(doc_->params().saturation.u_max[0] == doc_->params().saturation.u_max[1]);
  syncFromDocument();
}

QWidget* ParamPanel::buildGroup(const QString& group) {
  auto* gb = new QGroupBox(group, this);
  gb->setObjectName("group_" + group);
  auto* v = new QVBoxLayout(gb);
  v->setContentsMargins(4, 6, 4, 4);
  v->setSpacing(0);
  // One label column width for the whole panel.
  int labelWidth = 0;
  for (const ParamField& f : paramFields())
    if (f.kind == FieldKind::Number)
      labelWidth = std::max(labelWidth, fontMetrics().horizontalAdvance(plainLabel(f)));
  labelWidth = std::min(labelWidth + 6, 110);

  for (const ParamField& f : paramFields()) {
    if (f.group != group) continue;
    if (f.kind == FieldKind::Number) {
      auto* ed = new NumberEditor(f, labelWidth, gb);
      numbers_[f.key] = ed;
      rows_[f.key] = ed;
      v->addWidget(ed);
      const QString key = f.key;
      connect(ed, &NumberEditor::edited, this, [this, key](double si, int session) {
        const ParamField* fld = findField(key);
        tryChange(
            key,
            [this, fld, si](ParamSet& p) {
              fld->set(p, si);
              if (linkedUmax() && fld->key == "saturation.u_max[0]") p.saturation.u_max[1] = si;
            },
            tr("Set %1 = %2 %3")
                .arg(plainLabel(*fld))
                .arg(si * fld->scale, 0, 'g', 4)
                .arg(fld->unit),
            session);
      });
      connect(ed, &NumberEditor::committed, this, [this, ed] {
        if (ed->hasError()) return;  // the reason is shown: the user stays to correct it
        QWidget* target = focusTarget_ ? focusTarget_.data() : window();
        target->setFocus(Qt::OtherFocusReason);
      });
      connect(ed, &NumberEditor::fixRequested, this, [this, key] {
        if (!pending_ || pending_->conflict.key != key || !pending_->conflict.fixSi) return;
        const QString partner = pending_->conflict.partner;
        const double fixV = *pending_->conflict.fixSi;
        tryChange(
            partner, [partner, fixV](ParamSet& p) { setNumber(p, partner.toStdString(), fixV); },
            pending_->conflict.fixText);
      });
      if (f.key == "saturation.u_max[1]") {
        linkUmax_ = new QCheckBox(tr("same bound on both axes"), gb);
        linkUmax_->setObjectName("link_umax");
        linkUmax_->setToolTip(tr("Linked: u_max,x sets both axes (the paper: ±25 m/s² on both)"));
        auto* row = new QHBoxLayout;
        row->setContentsMargins(labelWidth + 10, 0, 4, 2);
        row->addWidget(linkUmax_);
        v->addLayout(row);
        connect(linkUmax_, &QCheckBox::toggled, this, [this](bool on) {
          if (on && doc_->params().saturation.u_max[0] != doc_->params().saturation.u_max[1]) {
            const double x = doc_->params().saturation.u_max[0];
            tryChange(
                "saturation.u_max[1]", [x](ParamSet& p) { p.saturation.u_max[1] = x; },
                tr("Link the saturation bounds"));
          }
          if (auto* yEditor = numbers_.value("saturation.u_max[1]")) yEditor->setEnabled(!on);
          emit linkedUmaxChanged(on);
        });
      }
      continue;
    }
    auto* row = new QFrame(gb);
    row->setObjectName("editor_" + f.key);
    row->setProperty("invalid", false);
    row->setToolTip(f.tooltip);
    rows_[f.key] = row;
    auto* grid = new QGridLayout(row);
    grid->setContentsMargins(4, 2, 4, 2);
    grid->setHorizontalSpacing(6);
    grid->setVerticalSpacing(0);
    auto* err = new QLabel(row);
    err->setObjectName("error_" + f.key);
    err->setWordWrap(true);
    err->setStyleSheet(QStringLiteral("color: #b00000; font-size: 8pt;"));
    err->setVisible(false);
    choiceErrors_[f.key] = err;
    const QString key = f.key;
    if (f.kind == FieldKind::Choice) {
      auto* label = new QLabel(f.label, row);
      label->setMinimumWidth(labelWidth);
      auto* combo = new QComboBox(row);
      combo->setObjectName("combo_" + f.key);
      combo->setToolTip(f.tooltip);
      for (int i = 0; i < f.choices.size(); ++i) {
        if (f.key == "anti_windup.mode") {
          const std::string m = f.choices[i].toStdString();
          const QString shown = modeLabel(m) == f.choices[i]
                                    ? modeLabel(m)
                                    : modeLabel(m) + " (" + f.choices[i] + ")";
          combo->addItem(modeIcon(m), shown, f.choices[i]);
          combo->setItemData(i, modeStyle(m).description, Qt::ToolTipRole);
        } else {
          combo->addItem(f.choiceLabels[i], f.choices[i]);
        }
      }
      choices_[f.key] = combo;
      grid->addWidget(label, 0, 0);
      grid->addWidget(combo, 0, 1);
      grid->setColumnStretch(1, 1);
      connect(combo, &QComboBox::activated, this, [this, key, combo] {
        const ParamField* fld = findField(key);
        const QString value = combo->currentData().toString();
        tryChange(
            key, [fld, value](ParamSet& p) { fld->setChoice(p, value); },
            tr("Set %1 = %2").arg(plainLabel(*fld), value));
      });
    } else {
      auto* check = new QCheckBox(f.label, row);
      check->setObjectName("check_" + f.key);
      check->setToolTip(f.tooltip);
      flags_[f.key] = check;
      grid->addWidget(check, 0, 0, 1, 2);
      connect(check, &QCheckBox::clicked, this, [this, key](bool on) {
        const ParamField* fld = findField(key);
        tryChange(
            key, [fld, on](ParamSet& p) { fld->setFlag(p, on); },
            tr("%1 %2").arg(on ? tr("Enable") : tr("Disable"), plainLabel(*fld)));
      });
    }
    grid->addWidget(err, 1, 0, 1, 2);
    v->addWidget(row);

    if (f.key == "scenario.builtin") {
      // A scenario file overrides the built-in trajectory.
      auto* fileRow = new QHBoxLayout;
      fileRow->setContentsMargins(4, 2, 4, 2);
      auto* label = new QLabel(tr("File"), gb);
      label->setMinimumWidth(labelWidth);
      scenarioFile_ = new QLabel(tr("—"), gb);
      scenarioFile_->setObjectName("scenario_file");
      scenarioFile_->setTextInteractionFlags(Qt::TextSelectableByMouse);
      scenarioFile_->setMinimumWidth(60);
      auto* open = new QToolButton(gb);
      open->setText(tr("Open…"));
      open->setToolTip(
          tr("Read a scenario file ({\"format\": \"fivebar-scenario\", ...}); it overrides the "
             "built-in trajectory"));
      connect(open, &QToolButton::clicked, this, &ParamPanel::chooseScenarioFile);
      clearFile_ = new QToolButton(gb);
      clearFile_->setText(tr("✕"));
      clearFile_->setToolTip(tr("Back to the built-in trajectory"));
      connect(clearFile_, &QToolButton::clicked, this, [this] {
        tryChange(
            "scenario.builtin", [](ParamSet& p) { p.scenario.file.clear(); },
            tr("Use the built-in trajectory"));
      });
      fileRow->addWidget(label);
      fileRow->addWidget(scenarioFile_, 1);
      fileRow->addWidget(open);
      fileRow->addWidget(clearFile_);
      v->addLayout(fileRow);
    }
  }
  return gb;
}

void ParamPanel::chooseScenarioFile() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open scenario"), QString(),
                                                    tr("Scenario files (*.json);;All files (*)"));
  if (path.isEmpty()) return;
  const std::string file = path.toStdString();
  tryChange(
      "scenario.builtin", [file](ParamSet& p) { p.scenario.file = file; },
      tr("Scenario file %1").arg(QFileInfo(path).fileName()));
}

bool ParamPanel::linkedUmax() const {
  return linkUmax_ && linkUmax_->isChecked();
}

void ParamPanel::setLinkedUmax(bool on) {
  if (linkUmax_) linkUmax_->setChecked(on);
}

QString ParamPanel::describe(const ParamField& f, const ParamSet& p) const {
  if (f.kind == FieldKind::Number)
    return QString::number(f.get(p) * f.scale, 'g', 4) + " " + f.unit;
  if (f.kind == FieldKind::Choice) return f.getChoice(p);
  return f.getFlag(p) ? tr("on") : tr("off");
}

bool ParamPanel::tryChange(const QString& key, const std::function<void(ParamSet&)>& mutate,
                           const QString& text, int session) {
  if (syncing_) return false;
  ParamSet next = doc_->params();
  mutate(next);
  if (refuseCrossBound(key, next)) return false;
  QString stepText = text;
  foldPending(key, next, stepText);
  try {
    validate(next);
    if (key.startsWith("scenario.")) {
      // The scenario must stay inside the workspace (Trajectory::check names the segment).
      const Trajectory traj = Trajectory::fromScenario(withScenarioInlined(next).scenario);
      traj.check(FiveBar(next.robot));
    }
  } catch (const ParamError& e) {
    const QString reason = friendlyError(QString::fromUtf8(e.what()));
    markError(key, reason);
    const QString other = fieldForError(QString::fromStdString(e.field()));
    if (!other.isEmpty() && other != key) {
      const ParamField* f = findField(key);
      markError(other, tr("in conflict with %1").arg(f ? plainLabel(*f) : key));
    }
    return false;
  } catch (const std::exception& e) {
    markError(key, QString::fromUtf8(e.what()));
    return false;
  }
  // Valid: every mark of a refused edit goes (the panel shows the document again).
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
    if (!runErrors_.contains(it.key()) && !(pending_ && (pending_->conflict.key == it.key() ||
                                                         pending_->conflict.partner == it.key())))
      clearError(it.key());
  applying_ = true;
  doc_->change(next, stepText, key, session);
  applying_ = false;
  return true;
}

bool ParamPanel::refuseCrossBound(const QString& key, const ParamSet& next) {
  const auto c = crossConflict(key, doc_->params(), next);
  if (!c) return false;
  if (pending_ && pending_->conflict.key != key) dropPending();
  const ParamField* f = findField(key);
  pending_ =
      Pending{*c, f ? f->get(next) : 0.0, getNumber(doc_->params(), c->partner.toStdString())};
  markError(key, c->message);
  markError(c->partner, c->partnerMessage);
  if (NumberEditor* ed = numbers_.value(key)) ed->setFix(c->fixText);
  return true;
}

void ParamPanel::foldPending(const QString& key, ParamSet& next, QString& text) {
  if (!pending_) return;
  const Pending pend = *pending_;
  if (pend.conflict.key == key) {  // the field itself was edited again
    dropPending();
    return;
  }
  ParamSet with = next;
  findField(pend.conflict.key)->set(with, pend.si);
  bool ok = crossHolds(pend.conflict, with);
  try {
    if (ok) validate(with);
  } catch (const std::exception&) {
    ok = false;
  }
  if (ok) {
    next = with;
    const ParamField* f = findField(pend.conflict.key);
    text +=
        tr(" and %1 = %2 %3").arg(plainLabel(*f)).arg(pend.si * f->scale, 0, 'g', 4).arg(f->unit);
    pending_.reset();
    clearError(pend.conflict.key);
    clearError(pend.conflict.partner);
    return;
  }
  // Still refused: kept while the edit moved the other field towards admitting it.
  const double p1 = getNumber(next, pend.conflict.partner.toStdString());
  const bool towards = key == pend.conflict.partner &&
                       (pend.conflict.keyBelow ? p1 > pend.partner0 : p1 < pend.partner0);
  if (!towards) dropPending();
}

void ParamPanel::dropPending() {
  if (!pending_) return;
  const CrossConflict c = pending_->conflict;
  pending_.reset();
  if (!runErrors_.contains(c.key)) clearError(c.key);
  if (!runErrors_.contains(c.partner)) clearError(c.partner);
  if (NumberEditor* ed = numbers_.value(c.key)) ed->setValue(findField(c.key)->get(doc_->params()));
}

void ParamPanel::markError(const QString& key, const QString& reason) {
  if (NumberEditor* ed = numbers_.value(key)) {
    ed->setError(reason);
    return;
  }
  QWidget* row = rows_.value(key);
  QLabel* err = choiceErrors_.value(key);
  if (!row || !err) return;
  row->setProperty("invalid", true);
  err->setText(reason);
  err->setVisible(true);
  row->style()->unpolish(row);
  row->style()->polish(row);
}

void ParamPanel::clearError(const QString& key) {
  if (NumberEditor* ed = numbers_.value(key)) {
    ed->setError({});
    return;
  }
  QWidget* row = rows_.value(key);
  QLabel* err = choiceErrors_.value(key);
  if (!row || !err || !row->property("invalid").toBool()) return;
  row->setProperty("invalid", false);
  err->clear();
  err->setVisible(false);
  row->style()->unpolish(row);
  row->style()->polish(row);
}

bool ParamPanel::hasError(const QString& key) const {
  if (NumberEditor* ed = numbers_.value(key)) return ed->hasError();
  QWidget* row = rows_.value(key);
  return row && row->property("invalid").toBool();
}

QString ParamPanel::errorText(const QString& key) const {
  if (NumberEditor* ed = numbers_.value(key)) return ed->errorText();
  QLabel* err = choiceErrors_.value(key);
  return err ? err->text() : QString();
}

bool ParamPanel::showRunError(const QString& errorField, const QString& reason) {
  const QString key = fieldForError(errorField);
  if (key.isEmpty() || !rows_.contains(key)) return false;
  runErrors_[key] = reason;
  markError(key, reason);
  return true;
}

void ParamPanel::clearRunErrors() {
  const auto keys = runErrors_.keys();
  runErrors_.clear();
  for (const QString& k : keys) clearError(k);
}

void ParamPanel::syncFromDocument() {
  syncing_ = true;
  if (!applying_) pending_.reset();  // undo, redo, a file: the typed value is not kept
  const ParamSet& p = doc_->params();
  for (const ParamField& f : paramFields()) {
    const bool kept =
        pending_ && (pending_->conflict.key == f.key || pending_->conflict.partner == f.key);
    if (!runErrors_.contains(f.key) && !kept) clearError(f.key);
    if (pending_ && pending_->conflict.key == f.key) continue;  // shows the typed value
    if (f.kind == FieldKind::Number) {
      if (NumberEditor* ed = numbers_.value(f.key)) ed->setValue(f.get(p));
    } else if (f.kind == FieldKind::Choice) {
      if (QComboBox* c = choices_.value(f.key)) {
        const QSignalBlocker block(c);
        c->setCurrentIndex(c->findData(f.getChoice(p)));
      }
    } else if (QCheckBox* c = flags_.value(f.key)) {
      const QSignalBlocker block(c);
      c->setChecked(f.getFlag(p));
    }
  }
  // Friction is the Bullet plant's only.
  const bool bullet = p.plant.type == PlantType::Bullet;
  for (auto it = numbers_.begin(); it != numbers_.end(); ++it)
    if (isFriction(it.key())) {
      it.value()->setEnabled(bullet);
      it.value()->setToolTip(findField(it.key())->tooltip +
                             (bullet ? QString() : tr("\n(only the Bullet plant has friction)")));
    }
  if (auto* y = numbers_.value("saturation.u_max[1]")) y->setEnabled(!linkedUmax());
  // The governor's fields follow its switch, and each method's own fields its method.
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
    if (it.key().startsWith("governor.") && it.key() != "governor.enabled")
      it.value()->setEnabled(governorFieldActive(it.key(), p.governor));
  const bool file = !p.scenario.file.empty();
  if (scenarioFile_) {
    scenarioFile_->setText(file ? QFileInfo(QString::fromStdString(p.scenario.file)).fileName()
                                : tr("— (built-in)"));
    scenarioFile_->setToolTip(QString::fromStdString(p.scenario.file));
    clearFile_->setEnabled(file);
  }
  if (QComboBox* c = choices_.value("scenario.builtin")) c->setEnabled(!file);
  syncing_ = false;
}

}  // namespace fivebar::ui
