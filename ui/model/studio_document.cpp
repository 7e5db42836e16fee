#include "ui/model/studio_document.h"

#include <QHash>
#include <QUndoCommand>

#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::ui {
namespace {

class ChangeParams : public QUndoCommand {
 public:
  ChangeParams(StudioDocument* doc, ParamSet before, ParamSet after, const QString& text,
               QString field, int session)
      : QUndoCommand(text),
        doc_(doc),
        before_(std::move(before)),
        after_(std::move(after)),
        field_(std::move(field)),
        session_(session) {}

  void undo() override { doc_->apply(before_, field_); }
  void redo() override { doc_->apply(after_, field_); }
  // Commands that may merge share id 1; mergeWith decides by field and session.
  int id() const override { return session_ != 0 ? 1 : -1; }
  bool mergeWith(const QUndoCommand* other) override {
    const auto* o = dynamic_cast<const ChangeParams*>(other);
    if (!o || o->session_ != session_ || o->field_ != field_) return false;
    after_ = o->after_;
    setText(o->text());
    // A drag that ends where it began leaves no step behind.
    setObsolete(sameParams(before_, after_));
    return true;
  }

 private:
  StudioDocument* doc_;
  ParamSet before_, after_;
  QString field_;
  int session_;
};

}  // namespace

bool sameParams(const ParamSet& a, const ParamSet& b) {
  return toJson(a) == toJson(b);
}

StudioDocument::StudioDocument(QObject* parent) : QObject(parent) {
  group_.addStack(&stack_);
  group_.addStack(&lessonStack_);
  group_.setActiveStack(&stack_);
  connect(&stack_, &QUndoStack::cleanChanged, this,
          [this](bool clean) { emit modifiedChanged(!clean); });
}

bool StudioDocument::change(const ParamSet& next, const QString& text, const QString& field,
                            int session) {
  if (sameParams(next, params_)) return false;
  undoStack()->push(new ChangeParams(this, params_, next, text, field, session));
  return true;
}

void StudioDocument::beginLesson(const ParamSet& p) {
  if (!lesson_) userParams_ = params_;
  lesson_ = true;
  group_.setActiveStack(&lessonStack_);
  setLessonParams(p);
}

void StudioDocument::setLessonParams(const ParamSet& p) {
  if (!lesson_) return;
  lessonStack_.clear();
  apply(p, {});
}

void StudioDocument::endLesson() {
  if (!lesson_) return;
  lesson_ = false;
  lessonStack_.clear();
  group_.setActiveStack(&stack_);
  apply(userParams_, {});
}

void StudioDocument::apply(const ParamSet& p, const QString& field) {
  params_ = p;
  emit paramsChanged(field);
}

void StudioDocument::reset(const ParamSet& p, const QString& path) {
  if (lesson_) {  // a file opened over a lesson ends it
    lesson_ = false;
    lessonStack_.clear();
    group_.setActiveStack(&stack_);
  }
  stack_.clear();
  params_ = p;
  stack_.setClean();
  if (path != path_) {
    path_ = path;
    emit filePathChanged(path_);
  }
  emit paramsChanged({});
  emit modifiedChanged(false);
}

void StudioDocument::open(const QString& path) {
  const ParamSet p = readParamsFile(path.toStdString());
  reset(p, path);
}

void StudioDocument::saveAs(const QString& path) {
  writeParamsFile(path.toStdString(), params_);
  stack_.setClean();
  if (path != path_) {
    path_ = path;
    emit filePathChanged(path_);
  }
}

}  // namespace fivebar::ui
