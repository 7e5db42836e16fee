// --screenshot renders the window after the first simulation.
#include <gtest/gtest.h>
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>

#include "tests/ui/ui_test_support.h"
#include "ui/studio_app.h"

namespace fivebar::ui::test {
namespace {

TEST(Screenshot, RendersTheWindowAfterTheFirstSimulation) {
  TestWindow w;
  w->resize(1280, 800);
  w->applyDefaultLayout();
  QTemporaryDir dir;
  const QString path = dir.filePath("shot.png");
  QString err;
  ASSERT_TRUE(renderScreenshot(*w, path, 30000, &err)) << err.toStdString();
  EXPECT_TRUE(showsCurrent(*w));
  const QImage img(path);
  ASSERT_FALSE(img.isNull());
  EXPECT_EQ(img.size() / img.devicePixelRatio(), w->size());
  // Not a blank window: many distinct colours (plots, mode colours).
  QSet<QRgb> colours;
  for (int y = 0; y < img.height(); y += 5)
    for (int x = 0; x < img.width(); x += 5) colours.insert(img.pixel(x, y));
  EXPECT_GT(colours.size(), 40);
}

#ifdef FIVEBAR_STUDIO
TEST(Screenshot, TheStudioWritesTheSizeAskedFor) {
  // fivebar-studio --screenshot out.png --size WxH: the image is WxH, also below the least
  // width of the two columns' layout (docs/studio.md had 1280x800 come out 1336x800).
  for (const QSize size : {QSize(1280, 800), QSize(1024, 700)}) {
    QTemporaryDir dir;
    const QString path = dir.filePath("shot.png");
    const QString arg = QStringLiteral("%1x%2").arg(size.width()).arg(size.height());
    QProcess studio;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("QT_QPA_PLATFORM", "offscreen");
    env.remove("QT_SCALE_FACTOR");
    studio.setProcessEnvironment(env);
    studio.start(QStringLiteral(FIVEBAR_STUDIO), {"--screenshot", path, "--size", arg});
    ASSERT_TRUE(studio.waitForStarted(10000));
    ASSERT_TRUE(studio.waitForFinished(120000));
    const QString out = QString::fromUtf8(studio.readAllStandardOutput());
    const QString err = QString::fromUtf8(studio.readAllStandardError());
    EXPECT_EQ(studio.exitCode(), 0) << err.toStdString();
    EXPECT_TRUE(out.contains("(" + arg + ")")) << out.toStdString();
    EXPECT_FALSE(err.contains("the window is")) << err.toStdString();
    const QImage img(path);
    ASSERT_FALSE(img.isNull()) << err.toStdString();
    EXPECT_EQ(img.size(), size) << img.width() << "x" << img.height();
  }
}
#endif

}  // namespace
}  // namespace fivebar::ui::test
