#include "ui/widgets/restore_dialog.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>
#include <algorithm>

#include "core/io/param_files.hpp"

namespace fivebar::ui {

RestoreDialog::RestoreDialog(std::vector<AutosaveOrphan> orphans, QWidget* parent)
    : QDialog(parent), orphans_(std::move(orphans)), handled_(orphans_.size(), false) {
  setObjectName("restore_dialog");
  setWindowTitle(tr("Restore autosaved work?"));
  auto* box = new QVBoxLayout(this);
  header_ = new QLabel(this);
  header_->setWordWrap(true);
  header_->setText(
      orphans_.size() == 1
          ? tr("A studio session ended without saving (it crashed or was killed). Its last "
               "autosave is below.")
          : tr("%1 studio sessions ended without saving (they crashed or were killed). Their "
               "last autosaves are below, the oldest first.")
                .arg(orphans_.size()));
  box->addWidget(header_);
  list_ = new QListWidget(this);
  list_->setObjectName("restore_list");
  for (const AutosaveOrphan& o : orphans_) list_->addItem(orphanTitle(o));
  list_->setMaximumHeight(std::min(6, static_cast<int>(orphans_.size())) * 22 + 8);
  box->addWidget(list_);
  details_ = new QPlainTextEdit(this);
  details_->setObjectName("restore_details");
  details_->setReadOnly(true);
  details_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
  details_->setMinimumSize(640, 240);
  box->addWidget(details_, 1);

  auto* buttons = new QDialogButtonBox(this);
  restore_ = buttons->addButton(tr("&Restore"), QDialogButtonBox::AcceptRole);
  restore_->setToolTip(tr("Open this set in the window (unsaved, one undo step)"));
  save_ = buttons->addButton(tr("&Save As…"), QDialogButtonBox::ActionRole);
  save_->setToolTip(tr("Write this set to a file of its own"));
  discard_ = buttons->addButton(tr("&Discard"), QDialogButtonBox::DestructiveRole);
  discard_->setToolTip(tr("Delete this autosave"));
  later_ = buttons->addButton(tr("&Later"), QDialogButtonBox::RejectRole);
  later_->setToolTip(tr("Keep the autosaves not restored or discarded for the next start"));
  restore_->setDefault(true);
  box->addWidget(buttons);

  connect(list_, &QListWidget::currentRowChanged, this, [this] { showDetails(); });
  connect(restore_, &QPushButton::clicked, this, &RestoreDialog::restoreSelected);
  connect(save_, &QPushButton::clicked, this, &RestoreDialog::saveSelected);
  connect(discard_, &QPushButton::clicked, this, &RestoreDialog::discardSelected);
  connect(later_, &QPushButton::clicked, this, &QDialog::reject);
  // The newest is the likeliest to be wanted.
  list_->setCurrentRow(static_cast<int>(orphans_.size()) - 1);
  resize(760, 460);
}

RestoreChoice RestoreDialog::choose(QWidget* parent, const std::vector<AutosaveOrphan>& orphans) {
  RestoreDialog d(orphans, parent);
  d.exec();
  return d.choice();
}

int RestoreDialog::current() const {
  const int i = list_->currentRow();
  return i >= 0 && i < static_cast<int>(orphans_.size()) && !handled_[static_cast<size_t>(i)] ? i
                                                                                              : -1;
}

void RestoreDialog::showDetails() {
  const int i = list_->currentRow();
  const bool open = current() >= 0;
  restore_->setEnabled(open);
  save_->setEnabled(open);
  discard_->setEnabled(open);
  if (i < 0 || i >= static_cast<int>(orphans_.size())) {
    details_->clear();
    return;
  }
  details_->setPlainText(orphanDetails(orphans_[static_cast<size_t>(i)]));
}

void RestoreDialog::restoreSelected() {
  const int i = current();
  if (i < 0) return;
  choice_.restore = orphans_[static_cast<size_t>(i)].id;
  accept();
}

void RestoreDialog::saveSelected() {
  const int i = current();
  if (i < 0) return;
  const AutosaveOrphan& o = orphans_[static_cast<size_t>(i)];
  QString path = QFileDialog::getSaveFileName(
      this, tr("Save the autosaved set"),
      o.documentPath.isEmpty() ? "restored.json" : o.documentPath, tr("Parameter sets (*.json)"));
  if (path.isEmpty()) return;
  if (QFileInfo(path).suffix().isEmpty()) path += ".json";
  try {
    writeParamsFile(path.toStdString(), o.params);
  } catch (const std::exception& e) {
    QMessageBox::warning(this, tr("Cannot save"), QString::fromUtf8(e.what()));
    return;
  }
  // Saved: its autosave is no longer needed.
  handled_[static_cast<size_t>(i)] = true;
  choice_.discard << o.id;
  list_->item(i)->setText(tr("%1 — saved as %2").arg(orphanTitle(o), path));
  showDetails();
}

void RestoreDialog::discardSelected() {
  const int i = current();
  if (i < 0) return;
  const AutosaveOrphan& o = orphans_[static_cast<size_t>(i)];
  handled_[static_cast<size_t>(i)] = true;
  choice_.discard << o.id;
  list_->item(i)->setText(tr("%1 — discarded").arg(orphanTitle(o)));
  QFont f = list_->item(i)->font();
  f.setStrikeOut(true);
  list_->item(i)->setFont(f);
  showDetails();
  if (std::find(handled_.begin(), handled_.end(), false) == handled_.end()) accept();
}

}  // namespace fivebar::ui
