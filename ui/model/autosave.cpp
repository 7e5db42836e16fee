#include "ui/model/autosave.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QStringList>
#include <QUrl>
#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::ui {
namespace {

// autosave-<id>.json / .lock, <id> = <UTC yyyyMMddTHHmmss>-<pid>[-<n>]
const QRegularExpression& instanceFile() {
  static const QRegularExpression re(
      QStringLiteral(R"(^autosave-(\d{8}T\d{6}-\d+(?:-\d+)?)\.(json|lock)(\.new)?$)"));
  return re;
}

QByteArray native(const QString& path) {
  return QFile::encodeName(path);
}

QString systemError(int err) {
  return QString::fromLocal8Bit(std::strerror(err));
}

bool sameFile(int fd, const QString& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(native(path).constData(), &b) == 0 &&
         a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

/// A fresh lock file at `path`, flock'ed before it is visible under its name (a scanning
/// instance never sees it unlocked). -1 when `path` exists; *err = errno on other failures.
int createLocked(const QString& path, int* err) {
  const QString tmp = path + QStringLiteral(".new");
  const int fd = ::open(native(tmp).constData(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    *err = errno;
    return -1;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0 ||
      ::link(native(tmp).constData(), native(path).constData()) != 0) {
    *err = errno;
    ::close(fd);
    ::unlink(native(tmp).constData());
    return -1;
  }
  ::unlink(native(tmp).constData());
  return fd;
}

struct LockInfo {
  qint64 pid = 0;
  QDateTime started;
  QString document;
};

LockInfo readLockInfo(const QString& path) {
  LockInfo info;
  std::string text;
  try {
    text = readTextFile(path.toStdString());  // the core's bounded reader
  } catch (const std::exception&) {
    return info;
  }
  for (const QString& line : QString::fromUtf8(text.data(), static_cast<qsizetype>(text.size()))
                                 .split('\n', Qt::SkipEmptyParts)) {
    const qsizetype sp = line.indexOf(' ');
    if (sp < 0) continue;
    const QString key = line.left(sp), value = line.mid(sp + 1);
    if (key == "pid") info.pid = value.toLongLong();
    if (key == "started") info.started = QDateTime::fromString(value, Qt::ISODateWithMs);
    if (key == "document") info.document = QUrl::fromPercentEncoding(value.toUtf8());
  }
  return info;
}

}  // namespace

Autosave::Autosave(QString dir) : dir_(std::move(dir)) {
  if (dir_.isEmpty()) dir_ = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
}

Autosave::~Autosave() {
  for (const auto& [id, fd] : orphanLocks_) ::close(fd);
  if (fd_ >= 0) ::close(fd_);
}

QString Autosave::filePath(const QString& id, const char* suffix) const {
  return QDir(dir_).filePath(QStringLiteral("autosave-%1.%2").arg(id, QLatin1String(suffix)));
}

QString Autosave::autosavePath() const {
  return id_.isEmpty() ? QString() : filePath(id_, "json");
}
QString Autosave::lockPath() const {
  return id_.isEmpty() ? QString() : filePath(id_, "lock");
}

QString Autosave::corruptName(const QDateTime& when) {
  return QStringLiteral("autosave-corrupt-%1.json")
      .arg(when.toString(QStringLiteral("yyyy-MM-dd'T'HH-mm-ss")));
}

bool Autosave::begin(QString* error) {
  if (active()) return true;
  if (!QDir().mkpath(dir_)) {
    if (error) *error = QStringLiteral("cannot create the folder %1").arg(dir_);
    return false;
  }
  started_ = QDateTime::currentDateTime();
  const QString base = QStringLiteral("%1-%2")
                           .arg(started_.toUTC().toString(QStringLiteral("yyyyMMdd'T'HHmmss")))
                           .arg(QCoreApplication::applicationPid());
  int err = 0;
  for (int k = 0; k < 100; ++k) {
    const QString id = k == 0 ? base : QStringLiteral("%1-%2").arg(base).arg(k);
    if (QFileInfo::exists(filePath(id, "json"))) continue;
    const int fd = createLocked(filePath(id, "lock"), &err);
    if (fd < 0) {
      // Taken, or raced by another instance cleaning up half-made locks: the next name.
      if (err == EEXIST || err == EWOULDBLOCK || err == ENOENT) continue;
      break;
    }
    fd_ = fd;
    id_ = id;
    writeLockInfo();
    return true;
  }
  if (error) *error = QStringLiteral("cannot create a lock in %1: %2").arg(dir_, systemError(err));
  return false;
}

bool Autosave::writeLockInfo() {
  if (fd_ < 0) return false;
  const QByteArray text = QStringLiteral(
                              "fivebar-studio autosave lock\npid %1\nstarted %2\n"
                              "document %3\n")
                              .arg(QCoreApplication::applicationPid())
                              .arg(started_.toString(Qt::ISODateWithMs),
                                   QString::fromLatin1(QUrl::toPercentEncoding(document_, "/")))
                              .toUtf8();
  return ::ftruncate(fd_, 0) == 0 &&
         ::pwrite(fd_, text.constData(), static_cast<size_t>(text.size()), 0) == text.size();
}

void Autosave::setDocumentPath(const QString& path) {
  const QString abs = path.isEmpty() ? QString() : QFileInfo(path).absoluteFilePath();
  if (abs == document_) return;
  document_ = abs;
  writeLockInfo();
}

bool Autosave::write(const ParamSet& p, QString* error) {
  if (!active()) {
    if (error) *error = QStringLiteral("the autosave has no lock (begin() failed)");
    return false;
  }
  try {
    writeParamsFile(autosavePath().toStdString(), p);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

int Autosave::lockOrphan(const QString& id, bool create) {
  const QString path = filePath(id, "lock");
  if (create) {
    int err = 0;
    return createLocked(path, &err);
  }
  const int fd = ::open(native(path).constData(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return -1;
  // Held: its instance lives. Free: it died (the kernel dropped its lock).
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0 || !sameFile(fd, path)) {
    ::close(fd);
    return -1;
  }
  return fd;
}

CorruptAutosave Autosave::keepAside(const QString& path, const QString& reason) const {
  CorruptAutosave c{path, {}, reason};
  const QDateTime now = QDateTime::currentDateTime();
  for (int k = 1; k < 1000; ++k) {
    QString name = corruptName(now);
    if (k > 1) name.replace(QStringLiteral(".json"), QStringLiteral("-%1.json").arg(k));
    const QString target = QDir(dir_).filePath(name);
    // link() never replaces an existing file: nothing is overwritten.
    if (::link(native(path).constData(), native(target).constData()) == 0) {
      ::unlink(native(path).constData());
      c.keptAs = target;
      return c;
    }
    if (errno != EEXIST) break;
  }
  return c;  // left in place, reported as such
}

std::vector<AutosaveOrphan> Autosave::takeOrphans(std::vector<CorruptAutosave>* corrupt) {
  std::vector<AutosaveOrphan> out;
  const QDir dir(dir_);
  // The instances that left a file: by lock, and by autosave without a lock.
  std::map<QString, bool> ids;  // id -> has a lock file
  for (const QString& name : dir.entryList(QDir::Files | QDir::Hidden | QDir::System)) {
    const auto m = instanceFile().match(name);
    if (!m.hasMatch()) continue;
    const QString id = m.captured(1);
    if (id == id_ || orphanLocks_.count(id)) continue;
    if (!m.captured(3).isEmpty()) {
      // A lock file left half-made by a crash: removed once nobody holds it (and it is not
      // one being made right now).
      const QString path = dir.filePath(name);
      if (QFileInfo(path).lastModified().secsTo(QDateTime::currentDateTime()) < 60) continue;
      const int fd = ::open(native(path).constData(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
      if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0 && sameFile(fd, path))
        ::unlink(native(path).constData());
      if (fd >= 0) ::close(fd);
      continue;
    }
    ids[id] = ids[id] || m.captured(2) == QLatin1String("lock");
  }
  for (const auto& [id, hasLock] : ids) {
    const int fd = lockOrphan(id, !hasLock);
    if (fd < 0) continue;  // a live instance's (or another starting instance took it)
    const QString json = filePath(id, "json");
    if (!QFileInfo::exists(json)) {
      // Died before its first change: nothing to offer.
      ::unlink(native(filePath(id, "lock")).constData());
      ::close(fd);
      continue;
    }
    const LockInfo info = readLockInfo(filePath(id, "lock"));
    AutosaveOrphan o;
    o.id = id;
    o.autosavePath = json;
    o.written = QFileInfo(json).lastModified();
    o.started = info.started;
    o.pid = info.pid;
    o.documentPath = info.document;
    try {
      o.params = readParamsFile(json.toStdString());  // the core's bounded reader
    } catch (const std::exception& e) {
      const CorruptAutosave c = keepAside(json, QString::fromUtf8(e.what()));
      if (corrupt) corrupt->push_back(c);
      if (!c.keptAs.isEmpty()) {
        ::unlink(native(filePath(id, "lock")).constData());
        ::close(fd);
      } else {
        orphanLocks_[id] = fd;  // cannot move it: leave it, locked, as it is
      }
      continue;
    }
    o.comparedWith = QStringLiteral("the defaults");
    if (!o.documentPath.isEmpty()) {
      try {
        o.documentParams = readParamsFile(o.documentPath.toStdString());
        o.comparedWith = o.documentPath;
      } catch (const std::exception&) {
        // The file is gone or no longer reads: against the defaults.
      }
    }
    o.differences = diffJson(toJson(o.documentParams.value_or(ParamSet{})), toJson(o.params));
    orphanLocks_[id] = fd;
    out.push_back(std::move(o));
  }
  std::sort(out.begin(), out.end(),
            [](const AutosaveOrphan& a, const AutosaveOrphan& b) { return a.written < b.written; });
  return out;
}

void Autosave::discardOrphan(const QString& id) {
  const auto it = orphanLocks_.find(id);
  if (it == orphanLocks_.end()) return;
  QFile::remove(filePath(id, "json"));
  ::unlink(native(filePath(id, "lock")).constData());
  ::close(it->second);
  orphanLocks_.erase(it);
}

void Autosave::keepOrphan(const QString& id) {
  const auto it = orphanLocks_.find(id);
  if (it == orphanLocks_.end()) return;
  ::close(it->second);
  orphanLocks_.erase(it);
}

void Autosave::cleanExit() {
  for (const auto& [id, fd] : orphanLocks_) ::close(fd);
  orphanLocks_.clear();
  if (fd_ < 0) return;
  QFile::remove(autosavePath());
  ::unlink(native(lockPath()).constData());
  ::close(fd_);
  fd_ = -1;
}

QString differencesText(const std::vector<JsonDifference>& diffs, int max) {
  QStringList lines;
  for (const JsonDifference& d : diffs) {
    if (lines.size() >= max) {
      lines << QStringLiteral("… and %1 more").arg(static_cast<qsizetype>(diffs.size()) - max);
      break;
    }
    lines << QStringLiteral("%1: %2 → %3")
                 .arg(d.path.empty() ? QStringLiteral("(the whole set)")
                                     : QString::fromStdString(d.path),
                      QString::fromStdString(diffValueText(d.before)),
                      QString::fromStdString(diffValueText(d.after)));
  }
  return lines.join('\n');
}

namespace {

QString stamp(const QDateTime& t) {
  return t.isValid() ? t.toString(QStringLiteral("yyyy-MM-dd HH:mm:ss")) : QStringLiteral("?");
}

QString ago(const QDateTime& t, const QDateTime& now) {
  const qint64 s = t.secsTo(now);
  if (s < 60) return QStringLiteral("just now");
  if (s < 3600) return QStringLiteral("%1 min ago").arg(s / 60);
  if (s < 2 * 86400) return QStringLiteral("%1 h ago").arg(s / 3600);
  return QStringLiteral("%1 days ago").arg(s / 86400);
}

}  // namespace

QString orphanTitle(const AutosaveOrphan& o, const QDateTime& now) {
  const QString file =
      o.documentPath.isEmpty() ? QStringLiteral("untitled") : QFileInfo(o.documentPath).fileName();
  const auto n = static_cast<qsizetype>(o.differences.size());
  return QStringLiteral("autosaved %1 (%2), %3, %4 %5")
      .arg(stamp(o.written), ago(o.written, now), file)
      .arg(n)
      .arg(n == 1 ? QStringLiteral("change") : QStringLiteral("changes"));
}

QString orphanDetails(const AutosaveOrphan& o, int maxDifferences) {
  QStringList lines;
  lines << QStringLiteral(
               "Written %1 by the studio started %2 (process %3), which ended without "
               "saving.")
               .arg(stamp(o.written), stamp(o.started), o.pid ? QString::number(o.pid) : "?");
  lines << QStringLiteral("Editing: %1")
               .arg(o.documentPath.isEmpty() ? QStringLiteral("an untitled set") : o.documentPath);
  if (!o.documentPath.isEmpty() && !o.documentParams)
    lines << QStringLiteral("(that file no longer reads: compared with the defaults)");
  lines << QStringLiteral("Autosave: %1").arg(o.autosavePath);
  lines << QString();
  const auto n = static_cast<qsizetype>(o.differences.size());
  lines << QStringLiteral("%1 %2 from %3:")
               .arg(n)
               .arg(n == 1 ? QStringLiteral("difference") : QStringLiteral("differences"),
                    o.comparedWith);
  lines << differencesText(o.differences, maxDifferences);
  return lines.join('\n');
}

QString corruptText(const CorruptAutosave& c) {
  if (c.keptAs.isEmpty())
    return QStringLiteral(
               "The autosave %1 could not be read: %2\nIt could not be moved aside "
               "and was left as it is.")
        .arg(c.path, c.reason);
  return QStringLiteral(
             "The autosave %1 could not be read: %2\nIt was kept as %3 (nothing was "
             "overwritten); open it in a text editor to recover what it holds.")
      .arg(c.path, c.reason, c.keptAs);
}

}  // namespace fivebar::ui
