// --screenshot renders the window after the first simulation.
#include <gtest/gtest.h>
#include <QImage>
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

}  // namespace
}  // namespace fivebar::ui::test
