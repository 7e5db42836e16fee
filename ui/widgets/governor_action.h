#pragma once
// The governor switch of the toolbar and the Run menu: a checkable action bound to
// governor.enabled of the document (beyond the paper, docs/governor.md). Toggling it is one
// undo step, and the study runs again as after any parameter change; an undo, a file or a
// preset sets the check mark back from the document.

#include <QAction>

namespace fivebar::ui {

class StudioDocument;

class GovernorAction : public QAction {
  Q_OBJECT

 public:
  GovernorAction(StudioDocument* doc, QObject* parent = nullptr);

 signals:
  /// The switch was refused: the set with the governor toggled does not validate (why).
  void refused(const QString& reason);

 private:
  void sync();
  StudioDocument* doc_;
};

}  // namespace fivebar::ui
