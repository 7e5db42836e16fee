#include "ui/widgets/governor_action.h"

#include <QSignalBlocker>

#include "ui/model/param_fields.h"
#include "ui/model/studio_document.h"

namespace fivebar::ui {

GovernorAction::GovernorAction(StudioDocument* doc, QObject* parent)
    : QAction(tr("&Governor"), parent), doc_(doc) {
  setObjectName("governor_action");
  setCheckable(true);
  const QString tip =
      tr("Path-speed governor (beyond the paper, docs/governor.md): the reference runs along the "
         "same path, slowed down (ṡ < 1) where the drives could not follow it, so that the "
         "position loop does not wind up under overload. Switches governor.enabled; its "
         "parameters are in the Parameters panel, ṡ(t) is plotted under the positions.");
  setToolTip(tip);
  setStatusTip(tip);
  connect(this, &QAction::triggered, this, [this](bool on) {
    ParamSet next = doc_->params();
    next.governor.enabled = on;
    try {
      validate(next);
    } catch (const std::exception& e) {
      sync();  // the set as it is cannot take the governor: the document stays as it is
      emit refused(friendlyError(QString::fromUtf8(e.what())));
      return;
    }
    doc_->change(next, on ? tr("Enable the governor") : tr("Disable the governor"),
                 "governor.enabled");
  });
  connect(doc_, &StudioDocument::paramsChanged, this, [this] { sync(); });
  sync();
}

void GovernorAction::sync() {
  const QSignalBlocker block(this);
  setChecked(doc_->params().governor.enabled);
}

}  // namespace fivebar::ui
