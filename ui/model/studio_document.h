#pragma once
// The document of the studio: one ParamSet, its file and its undo history. Every change goes
// through a command on the QUndoStack; consecutive changes of one field within one slider drag
// (the same non-zero session) merge into one step, so one drag is one undo step.

#include <QObject>
#include <QString>
#include <QUndoGroup>
#include <QUndoStack>

#include "core/params/param_set.hpp"

namespace fivebar::ui {

class StudioDocument : public QObject {
  Q_OBJECT

 public:
  explicit StudioDocument(QObject* parent = nullptr);

  const ParamSet& params() const { return params_; }
  /// The history changes go to: the user's, or during a lesson the lesson's own.
  QUndoStack* undoStack() { return lesson_ ? &lessonStack_ : &stack_; }
  /// Both histories; its active stack is undoStack() (the undo actions and the History view).
  QUndoGroup* undoGroup() { return &group_; }

  /// A lesson starts (issue #16): the user's set, file and history are kept aside untouched and
  /// `p` becomes the set, with a history of its own (the student's changes, undoable).
  void beginLesson(const ParamSet& p);
  /// A lesson's step: `p` becomes the set, the lesson's history starts over.
  void setLessonParams(const ParamSet& p);
  /// Leaves the lesson: the user's set and history again, exactly as they were.
  void endLesson();
  bool inLesson() const { return lesson_; }

  /// Replaces the parameter set by `next` as one undo step named `text`. `field` is the key of
  /// the edited field (empty for several); `session` != 0 merges with the previous command of
  /// the same field and session (a slider drag). Returns false when nothing changed.
  bool change(const ParamSet& next, const QString& text, const QString& field = {},
              int session = 0);
  /// Starts over with `p` (a file was opened, or a restore): clears the history.
  void reset(const ParamSet& p, const QString& path = {});

  /// Reads a parameter file (throws ParamError / fivebar::Error) and makes it the document.
  void open(const QString& path);
  /// Writes the document atomically to `path` and makes that its file (throws on failure).
  void saveAs(const QString& path);

  const QString& filePath() const { return path_; }
  bool modified() const { return !stack_.isClean(); }

  /// Called by the commands (not for direct use).
  void apply(const ParamSet& p, const QString& field);

 signals:
  /// The parameter set changed; `field` is the edited key or empty.
  void paramsChanged(const QString& field);
  void filePathChanged(const QString& path);
  void modifiedChanged(bool modified);

 private:
  ParamSet params_;
  QUndoStack stack_;
  QUndoStack lessonStack_;
  QUndoGroup group_;
  bool lesson_ = false;
  ParamSet userParams_;
  QString path_;
};

/// Two parameter sets hold the same values (compared through their canonical JSON).
bool sameParams(const ParamSet& a, const ParamSet& b);

}  // namespace fivebar::ui
