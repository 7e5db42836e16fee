#include "ui/model/autosave.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>

#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::ui {
namespace {

QDateTime readStamp(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QDateTime::fromString(QString::fromUtf8(f.readAll()).trimmed(), Qt::ISODateWithMs);
}

}  // namespace

Autosave::Autosave(QString dir) : dir_(std::move(dir)) {
  if (dir_.isEmpty()) dir_ = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
  QDir().mkpath(dir_);
}

QString Autosave::autosavePath() const {
  return QDir(dir_).filePath("autosave.json");
}
QString Autosave::markerPath() const {
  return QDir(dir_).filePath("session.lock");
}
QString Autosave::cleanExitPath() const {
  return QDir(dir_).filePath("clean-exit");
}

bool Autosave::hasRecoverable() const {
  const QFileInfo save(autosavePath());
  if (!save.exists() || !QFileInfo::exists(markerPath())) return false;
  const QDateTime clean = readStamp(cleanExitPath());
  return !clean.isValid() || save.lastModified() > clean;
}

std::optional<ParamSet> Autosave::recover(QString* error) const {
  try {
    return readParamsFile(autosavePath().toStdString());
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return std::nullopt;
  }
}

void Autosave::begin() {
  QFile f(markerPath());
  if (f.open(QIODevice::WriteOnly | QIODevice::Truncate))
    f.write(QDateTime::currentDateTime().toString(Qt::ISODateWithMs).toUtf8());
}

bool Autosave::write(const ParamSet& p, QString* error) {
  try {
    writeParamsFile(autosavePath().toStdString(), p);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

void Autosave::cleanExit() {
  const QString stamp = QDateTime::currentDateTime().toString(Qt::ISODateWithMs);
  try {
    writeFileAtomic(cleanExitPath().toStdString(), stamp.toStdString() + "\n");
  } catch (const std::exception&) {
    // The marker removal below still records the clean exit.
  }
  QFile::remove(markerPath());
}

}  // namespace fivebar::ui
