// The studio's autosaves: one per running instance (its own lock), the autosaves of instances
// that died offered with their time and their differences, a live instance's left alone, and an
// unreadable autosave kept aside under a dated name and reported, never dropped or overwritten.
#include <gtest/gtest.h>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <optional>

#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/model/autosave.h"
#include "ui/widgets/restore_dialog.h"

namespace fivebar::ui::test {
namespace {

QByteArray bytesOf(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

void writeBytes(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly | QIODevice::Truncate)) << path.toStdString();
  ASSERT_EQ(f.write(bytes), bytes.size());
}

QStringList filesIn(const QString& dir) {
  return QDir(dir).entryList(QDir::Files, QDir::Name);
}

ParamSet changedSet() {
  ParamSet p;
  p.controller.D = 1.25;
  p.anti_windup.T1 = 0.011;
  return p;
}

/// A window on the autosave folder `dir` that records what it offers and tells.
struct RecordingWindow {
  std::vector<AutosaveOrphan> offered;
  int offers = 0;
  QStringList told;
  RestoreChoice answer;
  std::unique_ptr<MainWindow> window;

  explicit RecordingWindow(
      const QString& dir,
      std::function<RestoreChoice(const std::vector<AutosaveOrphan>&)> choose = {}) {
    StudioOptions o;
    o.useSettings = false;
    o.autosave = true;
    o.offerRestore = true;
    o.confirmClose = false;
    o.autosaveDir = dir;
    o.chooseRestore = [this, choose](const std::vector<AutosaveOrphan>& orphans) {
      ++offers;
      offered = orphans;
      return choose ? choose(orphans) : answer;
    };
    o.notify = [this](const QString& m) { told << m; };
    window = std::make_unique<MainWindow>(o);
    window->resize(1200, 800);
    window->applyDefaultLayout();
  }
  MainWindow* operator->() { return window.get(); }
  bool waitStarted() {
    return waitFor([this] { return window->restoreOffered(); }, 10000);
  }
};

TEST(Autosave, EachInstanceHasItsOwnAutosaveAndLock) {
  QTemporaryDir dir;
  Autosave a(dir.path()), b(dir.path());
  ASSERT_TRUE(a.begin());
  ASSERT_TRUE(b.begin());
  EXPECT_NE(a.id(), b.id());
  EXPECT_NE(a.autosavePath(), b.autosavePath());
  EXPECT_NE(a.lockPath(), b.lockPath());
  ParamSet pa, pb;
  pa.controller.D = 0.9;
  pb.controller.D = 1.1;
  ASSERT_TRUE(a.write(pa));
  ASSERT_TRUE(b.write(pb));
  ASSERT_TRUE(a.write(pa));
  EXPECT_EQ(readParamsFile(a.autosavePath().toStdString()).controller.D, 0.9);
  EXPECT_EQ(readParamsFile(b.autosavePath().toStdString()).controller.D, 1.1)
      << "one instance's writes never touch the other's autosave";
  // Both are alive: neither offers the other's.
  EXPECT_TRUE(a.takeOrphans().empty());
  EXPECT_TRUE(b.takeOrphans().empty());
  a.cleanExit();
  EXPECT_FALSE(QFileInfo::exists(a.autosavePath()));
  EXPECT_FALSE(QFileInfo::exists(a.lockPath()));
  EXPECT_TRUE(QFileInfo::exists(b.autosavePath())) << "a clean exit removes only its own";
}

TEST(Autosave, TwoWindowsWriteTwoAutosaves) {
  QTemporaryDir dir;
  RecordingWindow w1(dir.path()), w2(dir.path());
  ASSERT_TRUE(w1.waitStarted());
  ASSERT_TRUE(w2.waitStarted());
  ASSERT_FALSE(w1->autosavePath().isEmpty());
  ASSERT_FALSE(w2->autosavePath().isEmpty());
  EXPECT_NE(w1->autosavePath(), w2->autosavePath());
  ParamSet p1 = w1->document()->params(), p2 = w2->document()->params();
  p1.controller.D = 0.95;
  p2.controller.D = 1.05;
  w1->document()->change(p1, "test");
  w2->document()->change(p2, "test");
  EXPECT_EQ(readParamsFile(w1->autosavePath().toStdString()).controller.D, 0.95);
  EXPECT_EQ(readParamsFile(w2->autosavePath().toStdString()).controller.D, 1.05);
  EXPECT_EQ(w1.offers + w2.offers, 0) << "a live instance's autosave is never offered";
}

TEST(Autosave, AnOrphanIsOfferedWithItsTimeAndDifferences) {
  QTemporaryDir dir;
  QString orphanPath;
  const QDateTime before = QDateTime::currentDateTime().addSecs(-2);
  {
    Autosave dead(dir.path());
    ASSERT_TRUE(dead.begin());
    ASSERT_TRUE(dead.write(changedSet()));
    orphanPath = dead.autosavePath();
    // The instance dies here: its lock goes with it, its files stay.
  }
  ASSERT_TRUE(QFileInfo::exists(orphanPath));

  RecordingWindow w(dir.path());
  ASSERT_TRUE(w.waitStarted());
  ASSERT_EQ(w.offers, 1);
  ASSERT_EQ(w.offered.size(), 1u);
  const AutosaveOrphan& o = w.offered.front();
  EXPECT_EQ(o.autosavePath, orphanPath);
  EXPECT_TRUE(o.written >= before && o.written <= QDateTime::currentDateTime().addSecs(2))
      << o.written.toString(Qt::ISODate).toStdString();
  EXPECT_TRUE(o.started.isValid());
  EXPECT_EQ(o.pid, QCoreApplication::applicationPid());
  EXPECT_EQ(o.comparedWith, "the defaults");
  // Exactly what differs from the defaults.
  ASSERT_EQ(o.differences.size(), 2u);
  std::vector<std::string> paths;
  for (const auto& d : o.differences) paths.push_back(d.path);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "controller.D"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "anti_windup.T1"), paths.end());
  const QString details = orphanDetails(o);
  EXPECT_TRUE(details.contains(
      "controller.D: " +
      QString::fromStdString(diffValueText(toJson(ParamSet{})["controller"]["D"])) + " → 1.25"))
      << details.toStdString();
  EXPECT_TRUE(details.contains(o.written.toString("yyyy-MM-dd HH:mm:ss")));
  EXPECT_TRUE(orphanTitle(o).contains("2 changes")) << orphanTitle(o).toStdString();

  // Nothing chosen ("Later"): it stays, and is offered again by the next instance.
  EXPECT_TRUE(QFileInfo::exists(orphanPath));
  RecordingWindow again(dir.path());
  ASSERT_TRUE(again.waitStarted());
  EXPECT_EQ(again.offered.size(), 1u);
}

TEST(Autosave, RestoringAnOrphanPutsItInTheWindowOnTopOfItsFile) {
  QTemporaryDir dir, files;
  const QString file = files.filePath("set.json");
  ParamSet onDisk;
  onDisk.controller.D = 1.0;
  writeParamsFile(file.toStdString(), onDisk);
  ParamSet edited = onDisk;
  edited.controller.D = 1.3;
  QString orphanPath, orphanLock;
  {
    Autosave dead(dir.path());
    ASSERT_TRUE(dead.begin());
    dead.setDocumentPath(file);
    ASSERT_TRUE(dead.write(edited));
    orphanPath = dead.autosavePath();
    orphanLock = dead.lockPath();
  }
  RecordingWindow w(dir.path(), [](const std::vector<AutosaveOrphan>& orphans) {
    RestoreChoice c;
    c.restore = orphans.front().id;
    return c;
  });
  ASSERT_TRUE(w.waitStarted());
  ASSERT_EQ(w.offered.size(), 1u);
  const AutosaveOrphan& o = w.offered.front();
  EXPECT_EQ(o.documentPath, QFileInfo(file).absoluteFilePath());
  EXPECT_EQ(o.comparedWith, o.documentPath) << "compared with the file it belongs to";
  ASSERT_EQ(o.differences.size(), 1u);
  EXPECT_EQ(o.differences.front().path, "controller.D");
  EXPECT_EQ(o.differences.front().before.get<double>(), 1.0);
  EXPECT_EQ(o.differences.front().after.get<double>(), 1.3);
  // Restored: the file's document, modified by the autosaved change (one undo step).
  EXPECT_EQ(w->document()->params().controller.D, 1.3);
  EXPECT_EQ(QFileInfo(w->document()->filePath()).absoluteFilePath(), o.documentPath);
  EXPECT_TRUE(w->document()->modified());
  // The content lives on in this instance's autosave; the orphan's files are gone.
  EXPECT_EQ(readParamsFile(w->autosavePath().toStdString()).controller.D, 1.3);
  EXPECT_FALSE(QFileInfo::exists(orphanPath));
  EXPECT_FALSE(QFileInfo::exists(orphanLock));
}

TEST(Autosave, ALiveInstancesAutosaveIsNotOffered) {
  QTemporaryDir dir;
  std::optional<Autosave> alive;
  alive.emplace(dir.path());
  ASSERT_TRUE(alive->begin());
  ASSERT_TRUE(alive->write(changedSet()));
  const QString path = alive->autosavePath();
  const QByteArray before = bytesOf(path);
  RecordingWindow w(dir.path());
  ASSERT_TRUE(w.waitStarted());
  EXPECT_EQ(w.offers, 0);
  EXPECT_TRUE(w.told.isEmpty());
  EXPECT_EQ(bytesOf(path), before) << "left exactly as it is";
  EXPECT_TRUE(QFileInfo::exists(alive->lockPath()));
  // Once it dies, the next start offers it.
  alive.reset();
  RecordingWindow next(dir.path());
  ASSERT_TRUE(next.waitStarted());
  ASSERT_EQ(next.offered.size(), 1u);
  EXPECT_EQ(next.offered.front().autosavePath, path);
}

TEST(Autosave, ACorruptAutosaveIsKeptAsideAndReported) {
  QTemporaryDir dir;
  QString path;
  {
    Autosave dead(dir.path());
    ASSERT_TRUE(dead.begin());
    ASSERT_TRUE(dead.write(changedSet()));
    path = dead.autosavePath();
  }
  // Truncated mid-way, as a full disk or a crash of the file system would leave it.
  const QByteArray whole = bytesOf(path);
  const QByteArray truncated = whole.left(whole.size() / 2);
  writeBytes(path, truncated);

  RecordingWindow w(dir.path());
  ASSERT_TRUE(w.waitStarted());
  EXPECT_EQ(w.offers, 0) << "nothing restorable";
  ASSERT_EQ(w.told.size(), 1) << w.told.join("\n").toStdString();
  const QString msg = w.told.front();
  // Kept next to it under a dated name, byte for byte.
  const QRegularExpression dated(
      R"(autosave-corrupt-\d{4}-\d{2}-\d{2}T\d{2}-\d{2}-\d{2}(-\d+)?\.json)");
  QStringList kept;
  for (const QString& f : filesIn(dir.path()))
    if (dated.match(f).hasMatch()) kept << f;
  ASSERT_EQ(kept.size(), 1) << filesIn(dir.path()).join(" ").toStdString();
  const QString keptPath = QDir(dir.path()).filePath(kept.front());
  EXPECT_EQ(bytesOf(keptPath), truncated);
  EXPECT_FALSE(QFileInfo::exists(path));
  // The user is told the path, where it is now and why (line and column).
  EXPECT_TRUE(msg.contains(path)) << msg.toStdString();
  EXPECT_TRUE(msg.contains(keptPath)) << msg.toStdString();
  EXPECT_TRUE(msg.contains("line") && msg.contains("column")) << msg.toStdString();
  EXPECT_TRUE(w->autosaveNotices().contains(msg));

  // The window's own autosave never overwrites it, and the next start does not report it again.
  ParamSet p = w->document()->params();
  p.controller.D = 0.8;
  w->document()->change(p, "test");
  EXPECT_EQ(bytesOf(keptPath), truncated);
  RecordingWindow next(dir.path());
  ASSERT_TRUE(next.waitStarted());
  EXPECT_TRUE(next.told.isEmpty()) << next.told.join("\n").toStdString();
  EXPECT_EQ(bytesOf(keptPath), truncated);
}

TEST(Autosave, TwoCorruptAutosavesAtOnceAreBothKept) {
  QTemporaryDir dir;
  // Left by instances of an unknown past (no lock file at all), both unreadable.
  writeBytes(QDir(dir.path()).filePath("autosave-20261201T100000-11.json"), "{\"controller\": ");
  writeBytes(QDir(dir.path()).filePath("autosave-20261201T100000-12.json"), QByteArray(5000, '['));
  Autosave a(dir.path());
  ASSERT_TRUE(a.begin());
  std::vector<CorruptAutosave> corrupt;
  EXPECT_TRUE(a.takeOrphans(&corrupt).empty());
  ASSERT_EQ(corrupt.size(), 2u);
  EXPECT_NE(corrupt[0].keptAs, corrupt[1].keptAs) << "never one over the other";
  for (const auto& c : corrupt) {
    EXPECT_TRUE(QFileInfo::exists(c.keptAs)) << c.keptAs.toStdString();
    EXPECT_FALSE(QFileInfo::exists(c.path));
    EXPECT_FALSE(c.reason.isEmpty());
  }
}

TEST(Autosave, AnOrphanThatHoldsNothingUnsavedIsNotOffered) {
  QTemporaryDir dir;
  QString path;
  {
    Autosave dead(dir.path());
    ASSERT_TRUE(dead.begin());
    ASSERT_TRUE(dead.write(ParamSet{}));  // the defaults, untitled: nothing to restore
    path = dead.autosavePath();
  }
  RecordingWindow w(dir.path());
  ASSERT_TRUE(w.waitStarted());
  EXPECT_EQ(w.offers, 0);
  EXPECT_FALSE(QFileInfo::exists(path));
}

TEST(Autosave, TheRestoreDialogListsEveryOrphan) {
  QTemporaryDir dir;
  for (double d : {1.1, 1.2}) {
    Autosave dead(dir.path());
    ASSERT_TRUE(dead.begin());
    ParamSet p;
    p.controller.D = d;
    ASSERT_TRUE(dead.write(p));
  }
  Autosave a(dir.path());
  ASSERT_TRUE(a.begin());
  const auto orphans = a.takeOrphans();
  ASSERT_EQ(orphans.size(), 2u);
  RestoreDialog d(orphans);
  EXPECT_EQ(d.list()->count(), 2);
  // The newest is selected and its details shown.
  EXPECT_EQ(d.list()->currentRow(), 1);
  EXPECT_TRUE(d.details()->toPlainText().contains("controller.D"))
      << d.details()->toPlainText().toStdString();
  EXPECT_TRUE(d.details()->toPlainText().contains(orphans[1].autosavePath));
}

}  // namespace
}  // namespace fivebar::ui::test
