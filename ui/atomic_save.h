#pragma once
// The studio's files go through the core's one atomic writer (core/io/atomic_file.hpp):
// symlinks kept, mode kept, read-only and non-regular targets refused, nothing left behind.
// QSaveFile is not used: it replaces a symlink by a regular file and does not keep the mode
// of a target it cannot open, and does not refuse device nodes.

#include <QByteArray>
#include <QFile>
#include <QString>
#include <exception>

#include "core/io/atomic_file.hpp"

namespace fivebar::ui {

/// The local 8-bit name of a path for the core (QFile's encoding, as the C library sees it).
inline std::string localPath(const QString& path) {
  return QFile::encodeName(path).toStdString();
}

/// Writes bytes to path atomically; on failure false and the reason (naming the path) in
/// *error.
inline bool saveAtomically(const QString& path, const QByteArray& bytes, QString* error) {
  try {
    writeFileAtomic(localPath(path), std::string_view(bytes.constData(), bytes.size()));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromLocal8Bit(e.what());
    return false;
  }
}

}  // namespace fivebar::ui
