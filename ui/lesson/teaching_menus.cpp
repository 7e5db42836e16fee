// The teaching entries of the main window (issue #16): File > Open lesson…, Help > Lessons,
// View > Presentation (F5, Escape leaves) and its scale. The lesson and the presentation live in
// LessonSession and PresentationMode; this file only wires them to the window's menus.

#include <QAction>
#include <QActionGroup>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>

#include "ui/lesson/lesson_session.h"
#include "ui/lesson/presentation.h"
#include "ui/main_window.h"

namespace fivebar::ui {
namespace {

/// A refusal quotes the lesson file's text: shown as plain text, never as rich text (an
/// `<img src=...>` in a bad value must not make Qt load a file).
void plainWarning(QWidget* parent, const QString& title, const QString& text) {
  QMessageBox box(QMessageBox::Warning, title, text, QMessageBox::Ok, parent);
  box.setTextFormat(Qt::PlainText);
  box.exec();
}

}  // namespace

void MainWindow::addTeachingMenus(QMenu* file, QMenu* view, QMenu* help) {
  lesson_ = new LessonSession(this);
  presentation_ = new PresentationMode(this);

  auto* openLesson = new QAction(tr("Open &lesson…"), this);
  openLesson->setObjectName("open_lesson");
  openLesson->setToolTip(tr("Open a lesson file (docs/lessons.md)"));
  connect(openLesson, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Open lesson"), QString(),
                                                      tr("Lessons (*.json);;All files (*)"));
    if (path.isEmpty()) return;
    QString err;
    if (!lesson_->openNameOrFile(path, 0, &err))
      plainWarning(this, tr("Cannot open %1").arg(QFileInfo(path).fileName()), err);
  });
  file->insertAction(quitAct_, openLesson);
  file->insertSeparator(quitAct_);

  auto* present = new QAction(tr("&Presentation"), this);
  present->setObjectName("presentation");
  present->setCheckable(true);
  present->setShortcut(QKeySequence(Qt::Key_F5));
  present->setToolTip(
      tr("One or two plots large, the panels hidden, fonts and lines scaled "
         "(F5; Escape leaves)"));
  addAction(present);  // the shortcut works while the menu bar is hidden
  connect(present, &QAction::triggered, this, [this](bool on) {
    if (on) {
      lesson_->syncPresentation();
      presentation_->enter();
      lesson_->syncPresentation();
    } else {
      presentation_->leave();
    }
  });
  auto* escape = new QAction(tr("Leave presentation"), this);
  escape->setShortcut(QKeySequence(Qt::Key_Escape));
  escape->setEnabled(false);  // Escape stays free for dialogs and editors otherwise
  addAction(escape);
  connect(escape, &QAction::triggered, presentation_, &PresentationMode::leave);
  connect(presentation_, &PresentationMode::activeChanged, this, [present, escape](bool on) {
    present->setChecked(on);
    escape->setEnabled(on);
  });
  view->addSeparator();
  view->addAction(present);
  QMenu* scaleMenu = view->addMenu(tr("Presentation &scale"));
  auto* scales = new QActionGroup(this);
  for (double s : {1.0, 1.25, 1.5, 2.0}) {
    QAction* a = scaleMenu->addAction(QStringLiteral("%1×").arg(s));
    a->setCheckable(true);
    a->setChecked(s == presentation_->scale());
    scales->addAction(a);
    connect(a, &QAction::triggered, presentation_, [this, s] { presentation_->setScale(s); });
  }

  QMenu* lessons = help->addMenu(tr("&Lessons"));
  lessons->setObjectName("lessons_menu");
  try {
    for (const lesson::Lesson& l : lesson::builtinLessons()) {
      const QString id = QString::fromStdString(l.id);
      QAction* a = lessons->addAction(QString::fromStdString(l.title));
      a->setObjectName("lesson_" + id);
      a->setToolTip(QString::fromStdString(l.summary));
      connect(a, &QAction::triggered, this, [this, id] {
        QString err;
        if (!lesson_->openNameOrFile(id, 0, &err))
          plainWarning(this, tr("Cannot open the lesson %1").arg(id), err);
      });
    }
  } catch (const std::exception& e) {  // a built-in lesson that does not parse: said, not hidden
    lessons->addAction(tr("(the built-in lessons do not load: %1)").arg(e.what()))
        ->setEnabled(false);
  }
}

void MainWindow::setLessonActions(bool inLesson) {
  // The lesson's sets are not the user's file: opening or saving waits until it is left.
  for (QAction* a : {openAct_, saveAct_, saveAsAct_}) a->setEnabled(!inLesson);
}

void MainWindow::leaveTeaching() {
  if (presentation_) presentation_->leave();
  if (lesson_) lesson_->close();
}

}  // namespace fivebar::ui
