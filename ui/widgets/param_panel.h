#pragma once
// The parameters panel: groups Controller, Anti-windup, Saturation, Scenario, Plant, one editor
// per field of paramFields(). An edit is validated on a copy of the document's parameter set
// first: an invalid value (T2 >= T1, ...) is marked on its editor with the reason and is not
// applied; a valid one becomes one undo step of the document.

#include <QMap>
#include <QPointer>
#include <QWidget>
#include <optional>

#include "ui/model/cross_bounds.h"
#include "ui/model/param_fields.h"

class QCheckBox;
class QComboBox;
class QFrame;
class QLabel;
class QPushButton;
class QToolButton;

namespace fivebar::ui {

class NumberEditor;
class StudioDocument;

class ParamPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ParamPanel(StudioDocument* doc, QWidget* parent = nullptr);

  /// Every editor shows the document's values; marks of refused edits are cleared.
  void syncFromDocument();
  /// Marks the editor of `errorField` (a ParamError field) with `reason` (a run error: the
  /// value is applied, but the engine refused it). Returns false when no editor shows it.
  bool showRunError(const QString& errorField, const QString& reason);
  void clearRunErrors();

  /// Applies `mutate` to a copy of the document's set, validates it and, if valid, makes it an
  /// undo step. Otherwise marks `key`'s editor (and the field the error names). Returns true
  /// when applied.
  bool tryChange(const QString& key, const std::function<void(ParamSet&)>& mutate,
                 const QString& text, int session = 0);

  NumberEditor* numberEditor(const QString& key) const { return numbers_.value(key); }
  QComboBox* choiceEditor(const QString& key) const { return choices_.value(key); }
  QCheckBox* flagEditor(const QString& key) const { return flags_.value(key); }
  bool hasError(const QString& key) const;
  QString errorText(const QString& key) const;
  bool linkedUmax() const;
  void setLinkedUmax(bool on);
  /// Opens a scenario file dialog and applies the file.
  void chooseScenarioFile();
  /// Where the keyboard focus goes when Enter (or Escape) ends an entry in a number field, so
  /// that the window's single-key shortcuts (Space, '.', Home) work again. Default: the window.
  void setFocusTarget(QWidget* w) { focusTarget_ = w; }
  /// A typed value refused by a cross-field bound (T2 >= T1) and kept until it can be applied:
  /// the next valid change that admits it applies it in the same undo step.
  std::optional<QString> pendingKey() const {
    return pending_ ? std::optional<QString>(pending_->conflict.key) : std::nullopt;
  }

 signals:
  void linkedUmaxChanged(bool on);

 private:
  QWidget* buildGroup(const QString& group);
  void markError(const QString& key, const QString& reason);
  void clearError(const QString& key);
  QString describe(const ParamField& f, const ParamSet& p) const;

  StudioDocument* doc_;
  QMap<QString, NumberEditor*> numbers_;
  QMap<QString, QComboBox*> choices_;
  QMap<QString, QCheckBox*> flags_;
  QMap<QString, QLabel*> choiceErrors_;
  QMap<QString, QWidget*> rows_;
  QCheckBox* linkUmax_ = nullptr;
  QLabel* scenarioFile_ = nullptr;
  QToolButton* clearFile_ = nullptr;
  QMap<QString, QString> runErrors_;
  bool syncing_ = false;
  bool applying_ = false;  // the document changes by tryChange (pending_ survives)
  struct Pending {
    CrossConflict conflict;
    double si = 0;        // the typed value (SI)
    double partner0 = 0;  // the partner's value when it was typed
  };
  std::optional<Pending> pending_;
  QPointer<QWidget> focusTarget_;
  bool refuseCrossBound(const QString& key, const ParamSet& next);
  void foldPending(const QString& key, ParamSet& next, QString& text);
  void dropPending();
};

}  // namespace fivebar::ui
