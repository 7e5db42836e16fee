// Issue #17, item 7: the set reopened at start is tied to its file (title, Save), unsaved
// changes come back as one undo step; Export Parameters suggests the names docs/export.md gives.
#include <gtest/gtest.h>
#include <QFile>
#include <QSettings>
#include <QTemporaryDir>
#include <QUndoStack>

#include "core/io/param_files.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/document_files.h"
#include "ui/model/studio_document.h"

namespace fivebar::ui::test {
namespace {

StudioOptions quiet() {
  StudioOptions o;
  o.useSettings = false;
  o.autosave = false;
  o.offerRestore = false;
  o.confirmClose = false;
  return o;
}

TEST(LastFile, ReopenedAtStartIsTiedToItsFile) {
  QTemporaryDir dir;
  const QString file = dir.filePath("mine.json");
  ParamSet p;
  p.anti_windup.T1 = 9e-3;
  writeParamsFile(file.toStdString(), p);
  QSettings s(dir.filePath("settings.ini"), QSettings::IniFormat);

  {  // the last session: the file opened, saved clean
    StudioDocument doc;
    DocumentFiles files(nullptr, &doc, quiet(), {}, {});
    ASSERT_TRUE(files.openFile(file));
    files.saveLastParams(s);
  }
  {  // the next start: tied, clean
    StudioDocument doc;
    DocumentFiles files(nullptr, &doc, quiet(), {}, {});
    files.restoreLastParams(s);
    EXPECT_EQ(doc.filePath(), file) << "not untitled";
    EXPECT_FALSE(doc.modified());
    EXPECT_DOUBLE_EQ(doc.params().anti_windup.T1, 9e-3);
    // Unsaved changes at exit.
    ParamSet q = doc.params();
    q.anti_windup.T1 = 11e-3;
    doc.change(q, "T1");
    files.saveLastParams(s);
  }
  {
    StudioDocument doc;
    DocumentFiles files(nullptr, &doc, quiet(), {}, {});
    files.restoreLastParams(s);
    EXPECT_EQ(doc.filePath(), file);
    EXPECT_TRUE(doc.modified()) << "the changes are not in the file yet";
    EXPECT_DOUBLE_EQ(doc.params().anti_windup.T1, 11e-3);
    EXPECT_EQ(doc.undoStack()->count(), 1);
    ASSERT_TRUE(files.saveDialog(false)) << "Save goes to the file, no dialog";
    EXPECT_DOUBLE_EQ(readParamsFile(file.toStdString()).anti_windup.T1, 11e-3);
    EXPECT_FALSE(doc.modified());
  }
  QFile::remove(file);
  {  // the file is gone: the set comes back untitled
    StudioDocument doc;
    DocumentFiles files(nullptr, &doc, quiet(), {}, {});
    files.restoreLastParams(s);
    EXPECT_TRUE(doc.filePath().isEmpty());
    EXPECT_DOUBLE_EQ(doc.params().anti_windup.T1, 11e-3);
  }
}

TEST(LastFile, ExportNamesAreTheDocs) {
  QFile f(QStringLiteral(FIVEBAR_SOURCE_DIR) + "/docs/export.md");
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QString doc = QString::fromUtf8(f.readAll());
  for (const char* fmt : {"json", "yaml", "c", "octave"}) {
    const QString name = DocumentFiles::defaultExportName(fmt);
    ASSERT_FALSE(name.isEmpty()) << fmt;
    EXPECT_TRUE(
        doc.contains(QStringLiteral("| `%1`").arg(fmt).leftJustified(11) + "| `" + name + "`"))
        << fmt << ": " << name.toStdString();
  }
}

}  // namespace
}  // namespace fivebar::ui::test
