#pragma once
// Autosave and crash recovery. Every change of the document is written atomically to
// <dir>/autosave.json. A marker <dir>/session.lock exists while a studio runs; a clean exit
// removes it and records the time of that exit in <dir>/clean-exit. On start, an autosave
// that is newer than the last clean exit, left by a session whose marker is still there,
// is offered for restoring.

#include <QDateTime>
#include <QString>
#include <optional>

#include "core/params/param_set.hpp"

namespace fivebar::ui {

class Autosave {
 public:
  /// `dir` empty: QStandardPaths::AppDataLocation.
  explicit Autosave(QString dir = {});

  const QString& directory() const { return dir_; }
  QString autosavePath() const;
  QString markerPath() const;
  QString cleanExitPath() const;

  /// True when the last session did not exit cleanly and left an autosave newer than the last
  /// clean exit. Call before begin().
  bool hasRecoverable() const;
  /// The recoverable parameter set (nullopt when unreadable).
  std::optional<ParamSet> recover(QString* error = nullptr) const;
  /// Marks this session as running.
  void begin();
  /// Writes `p` atomically to the autosave file. False (and *error) on failure.
  bool write(const ParamSet& p, QString* error = nullptr);
  /// A clean exit: removes the marker and records the exit time.
  void cleanExit();

 private:
  QString dir_;
};

}  // namespace fivebar::ui
