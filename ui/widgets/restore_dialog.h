#pragma once
// The offer to restore autosaves at start: every autosave left by a studio that ended without
// saving, each with when it was written, the file it belongs to and what differs from that file
// (or from the defaults). One can be restored into the window; any can be saved to a file of
// its own or discarded; the rest are offered again at the next start.

#include <QDialog>
#include <vector>

#include "ui/document_files.h"

class QLabel;
class QListWidget;
class QPlainTextEdit;
class QPushButton;

namespace fivebar::ui {

class RestoreDialog : public QDialog {
  Q_OBJECT

 public:
  RestoreDialog(std::vector<AutosaveOrphan> orphans, QWidget* parent = nullptr);

  /// What was chosen (after exec()).
  const RestoreChoice& choice() const { return choice_; }
  /// Shows the dialog and returns the choice.
  static RestoreChoice choose(QWidget* parent, const std::vector<AutosaveOrphan>& orphans);

  QListWidget* list() const { return list_; }
  QPlainTextEdit* details() const { return details_; }

 private:
  int current() const;
  void showDetails();
  void restoreSelected();
  void saveSelected();
  void discardSelected();

  std::vector<AutosaveOrphan> orphans_;
  std::vector<bool> handled_;
  QLabel* header_ = nullptr;
  QListWidget* list_ = nullptr;
  QPlainTextEdit* details_ = nullptr;
  QPushButton *restore_ = nullptr, *save_ = nullptr, *discard_ = nullptr, *later_ = nullptr;
  RestoreChoice choice_;
};

}  // namespace fivebar::ui
