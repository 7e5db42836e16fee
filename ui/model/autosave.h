#pragma once
// Autosave and crash recovery, one autosave per running studio.
//
// Every instance takes a lock of its own in the autosave folder, autosave-<id>.lock (an
// exclusive flock(2) held for the instance's life: the kernel drops it when the process dies,
// however it dies), and writes every change of its document atomically to autosave-<id>.json
// beside it. The lock file also records the instance's process id, start time and the file its
// document belongs to. A clean exit removes both files.
//
// At start, an autosave whose lock nobody holds is an orphan: its instance died. Every orphan is
// offered (when it was written, and what differs from the file it belongs to or from the
// defaults); while it is offered, this instance holds its lock, so a second studio starting at
// the same time does not offer it too. An autosave that does not read (truncated, corrupt, too
// deep) is never dropped or overwritten: it is moved aside to autosave-corrupt-<date>.json and
// reported with the reader's reason (line and column). A live instance's autosave is never
// touched.

#include <QDateTime>
#include <QString>
#include <map>
#include <optional>
#include <vector>

#include "core/params/param_diff.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::ui {

/// An autosave left by an instance that died.
struct AutosaveOrphan {
  QString id;            ///< the instance's id (the <id> of its file names)
  QString autosavePath;  ///< autosave-<id>.json
  QDateTime written;     ///< when the autosave was last written (its modification time)
  QDateTime started;     ///< when its instance started (invalid: not recorded)
  qint64 pid = 0;        ///< its process id (0: not recorded)
  QString documentPath;  ///< the file its document belonged to (empty: untitled)
  ParamSet params;       ///< what it holds
  /// The file's set, when the file still reads; `differences` are against it, else against
  /// the defaults.
  std::optional<ParamSet> documentParams;
  QString comparedWith;  ///< what `differences` are against: the file, or "the defaults"
  std::vector<JsonDifference> differences;  ///< comparedWith -> params
};

/// An autosave that could not be read, moved aside.
struct CorruptAutosave {
  QString path;    ///< where it was
  QString keptAs;  ///< where it is now (empty: it could not be moved and is left in place)
  QString reason;  ///< the reader's message (file, line and column)
};

class Autosave {
 public:
  /// `dir` empty: QStandardPaths::AppDataLocation.
  explicit Autosave(QString dir = {});
  /// Releases the locks and leaves the files, as a crash would (cleanExit() removes them).
  ~Autosave();
  Autosave(const Autosave&) = delete;
  Autosave& operator=(const Autosave&) = delete;

  const QString& directory() const { return dir_; }
  /// Takes this instance's lock (a new id). False (and *error) when the folder is not usable.
  bool begin(QString* error = nullptr);
  bool active() const { return fd_ >= 0; }
  const QString& id() const { return id_; }
  /// This instance's files (empty before begin()).
  QString autosavePath() const;
  QString lockPath() const;
  /// Records the file the document belongs to (shown when the autosave is offered).
  void setDocumentPath(const QString& path);
  /// Writes `p` atomically to this instance's autosave. False (and *error) on failure.
  bool write(const ParamSet& p, QString* error = nullptr);
  /// Every orphaned autosave, oldest first, each locked by this instance until discardOrphan()
  /// or keepOrphan(). Unreadable ones are moved aside and listed in *corrupt instead.
  std::vector<AutosaveOrphan> takeOrphans(std::vector<CorruptAutosave>* corrupt = nullptr);
  /// The orphan was restored or discarded: removes its files.
  void discardOrphan(const QString& id);
  /// The orphan stays for the next start: releases its lock.
  void keepOrphan(const QString& id);
  /// A clean exit: removes this instance's autosave and lock.
  void cleanExit();

  /// The name a corrupt autosave is kept under: autosave-corrupt-<yyyy-MM-ddTHH-mm-ss>.json.
  static QString corruptName(const QDateTime& when);

 private:
  QString filePath(const QString& id, const char* suffix) const;
  bool writeLockInfo();
  /// Locks the lock file of `id` when nobody holds it; -1 when a live instance does.
  int lockOrphan(const QString& id, bool create);
  CorruptAutosave keepAside(const QString& path, const QString& reason) const;

  QString dir_;
  QString id_;
  int fd_ = -1;
  QDateTime started_;
  QString document_;
  std::map<QString, int> orphanLocks_;  ///< id -> fd of the orphans being offered
};

/// "controller.D: 0.7 → 1.25" lines of the differences (at most `max`, then "… and N more").
QString differencesText(const std::vector<JsonDifference>& diffs, int max = 12);
/// One line: "autosaved 2026-12-17 12:30:05 (5 min ago), set.json, 3 changes".
QString orphanTitle(const AutosaveOrphan& o, const QDateTime& now = QDateTime::currentDateTime());
/// When it was written, by which instance, for which file, and the differences.
QString orphanDetails(const AutosaveOrphan& o, int maxDifferences = 40);
/// The report of an autosave kept aside: its path, the reader's reason and where it is now.
QString corruptText(const CorruptAutosave& c);

}  // namespace fivebar::ui
