// The studio writes every file through the core's atomic writer (ui/atomic_save.h): plot
// images, parameter saves and exports, trace exports and telemetry recordings keep symlinks
// and modes, refuse read-only and non-regular targets, and leave no temporary behind.
#include <sys/stat.h>

#include <gtest/gtest.h>
#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include "tests/ui/ui_test_support.h"
#include "ui/link/controller_link.h"
#include "ui/plots/plot_panel.h"

namespace fivebar::ui::test {
namespace {

bool isSymlink(const QString& path) {
  struct stat st {};
  return ::lstat(QFile::encodeName(path).constData(), &st) == 0 && S_ISLNK(st.st_mode);
}
mode_t modeOf(const QString& path) {
  struct stat st {};
  return ::stat(QFile::encodeName(path).constData(), &st) == 0 ? st.st_mode & 07777 : 0;
}
QStringList entries(const QString& dir) {
  return QDir(dir).entryList(QDir::AllEntries | QDir::Hidden | QDir::System | QDir::NoDotAndDotDot,
                             QDir::Name);
}
QByteArray readAll(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

TEST(StudioWrites, PlotImagesGoThroughSymlinksAndKeepTheMode) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QTemporaryDir dir;
  PlotPanel* p = w->plots().front();
  for (const char* ext : {"png", "pdf", "svg"}) {
    const QString real = dir.filePath(QString("real.") + ext);
    const QString link = dir.filePath(QString("link.") + ext);
    QFile old(real);
    ASSERT_TRUE(old.open(QIODevice::WriteOnly));
    old.write("old");
    old.close();
    ASSERT_EQ(::chmod(QFile::encodeName(real).constData(), 0640), 0);
    ASSERT_TRUE(QFile::link(QFileInfo(real).fileName(), link));
    QString err;
    ASSERT_TRUE(p->exportImage(link, &err)) << ext << ": " << err.toStdString();
    EXPECT_TRUE(isSymlink(link)) << ext << ": the link was replaced";
    EXPECT_EQ(modeOf(real), 0640u) << ext;
    const QByteArray bytes = readAll(real);
    EXPECT_GT(bytes.size(), 100) << ext;
    if (QString(ext) == "pdf") EXPECT_TRUE(bytes.startsWith("%PDF-"));
    if (QString(ext) == "png") EXPECT_TRUE(bytes.startsWith("\x89PNG"));
    if (QString(ext) == "svg") EXPECT_TRUE(bytes.contains("<svg"));
  }
  // Read-only and device targets are refused with the reason; nothing is left behind.
  const QString ro = dir.filePath("ro.png");
  QFile f(ro);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write("keep");
  f.close();
  ASSERT_EQ(::chmod(QFile::encodeName(ro).constData(), 0444), 0);
  QString err;
  EXPECT_FALSE(p->exportImage(ro, &err));
  EXPECT_TRUE(err.contains("Permission denied")) << err.toStdString();
  EXPECT_EQ(readAll(ro), QByteArray("keep"));
  err.clear();
  QFile::link("/dev/null", dir.filePath("null.svg"));
  EXPECT_FALSE(p->exportImage(dir.filePath("null.svg"), &err));
  EXPECT_TRUE(err.contains("a character device")) << err.toStdString();
  EXPECT_EQ(entries(dir.path()), (QStringList{"link.pdf", "link.png", "link.svg", "null.svg",
                                              "real.pdf", "real.png", "real.svg", "ro.png"}));
}

TEST(StudioWrites, SavesAndExportsRefuseReadOnlyTargets) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QTemporaryDir dir;
  const QString set = dir.filePath("set.json");
  QString err;
  ASSERT_TRUE(w->saveFile(set, &err)) << err.toStdString();
  const QByteArray saved = readAll(set);
  ASSERT_EQ(::chmod(QFile::encodeName(set).constData(), 0444), 0);
  EXPECT_FALSE(w->saveFile(set, &err));
  EXPECT_TRUE(err.contains("Permission denied")) << err.toStdString();
  EXPECT_EQ(readAll(set), saved);
  err.clear();
  EXPECT_FALSE(w->exportParameters(set, "c", &err));
  EXPECT_TRUE(err.contains("Permission denied")) << err.toStdString();
  EXPECT_EQ(readAll(set), saved);
  EXPECT_EQ(modeOf(set), 0444u);
  err.clear();
  EXPECT_FALSE(w->exportParameters(dir.path(), "yaml", &err));
  EXPECT_TRUE(err.contains("a directory")) << err.toStdString();
  EXPECT_EQ(entries(dir.path()), QStringList{"set.json"});
}

TEST(StudioWrites, ARecordingIsInvisibleUntilItStops) {
  QTemporaryDir dir;
  const QString csv = dir.filePath("telemetry.csv");
  ControllerLink link;
  QString err;
  ASSERT_TRUE(link.startRecording(csv, &err)) << err.toStdString();
  EXPECT_TRUE(entries(dir.path()).isEmpty()) << "no .part, no temporary under any name";
  EXPECT_GE(link.stopRecording(&err), 0) << err.toStdString();
  EXPECT_EQ(entries(dir.path()), QStringList{"telemetry.csv"});
  EXPECT_TRUE(readAll(csv).startsWith("row_seq,"));
  // A read-only target is refused at the start, not when the rows are in.
  ASSERT_EQ(::chmod(QFile::encodeName(csv).constData(), 0444), 0);
  EXPECT_FALSE(link.startRecording(csv, &err));
  EXPECT_TRUE(err.contains("Permission denied")) << err.toStdString();
  EXPECT_FALSE(link.recording());
}

}  // namespace
}  // namespace fivebar::ui::test
