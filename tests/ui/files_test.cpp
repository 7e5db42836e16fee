// Save and load round-trip exactly; every export writes a file that reads back.
#include <gtest/gtest.h>
#include <QDoubleSpinBox>
#include <QFile>
#include <QImage>
#include <QSvgRenderer>
#include <QTemporaryDir>

#include "core/io/export.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/plots/plot_panel.h"
#include "ui/widgets/number_editor.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui::test {
namespace {

std::string readAll(const QString& path) {
  QFile f(path);
  EXPECT_TRUE(f.open(QIODevice::ReadOnly)) << path.toStdString();
  return f.readAll().toStdString();
}

TEST(Files, SaveAndOpenRoundTripExactly) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  // Values that are not short decimals, to catch any rounding on the way.
  ParamSet p = w->document()->params();
  p.controller.D = 0.6180339887498949;
  p.anti_windup.T1 = 7.123456789e-3;
  p.plant.mismatch.payload = 0.1 + 0.2;
  p.scenario.builtin = ScenarioKind::Severe;
  w->document()->change(p, "test");
  QTemporaryDir dir;
  const QString path = dir.filePath("set.json");
  QString err;
  ASSERT_TRUE(w->saveFile(path, &err)) << err.toStdString();
  EXPECT_FALSE(w->document()->modified());
  // The file is the engine's format: paramsFromText validates it.
  const ParamSet read = paramsFromText(readAll(path), "saved");
  EXPECT_EQ(canonicalText(read), canonicalText(p));
  EXPECT_EQ(read.controller.D, p.controller.D);
  EXPECT_EQ(read.plant.mismatch.payload, p.plant.mismatch.payload);

  TestWindow w2;
  ASSERT_TRUE(w2->openFile(path, &err)) << err.toStdString();
  EXPECT_EQ(paramsHash(w2->document()->params()), paramsHash(p));
  EXPECT_EQ(w2->document()->filePath(), path);
  EXPECT_FALSE(w2->document()->modified());
  EXPECT_NEAR(w2->paramPanel()->numberEditor("controller.D")->value(), p.controller.D, 1e-3);
}

TEST(Files, OpenReportsTheField) {
  TestWindow w;
  QTemporaryDir dir;
  const QString path = dir.filePath("bad.json");
  nlohmann::json j = toJson(ParamSet{});
  j["anti_windup"]["T2"] = 0.5;  // > T1
  {
    QFile f(path);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(QByteArray::fromStdString(j.dump(2)));
  }
  const ParamSet before = w->document()->params();
  QString err;
  EXPECT_FALSE(w->openFile(path, &err));
  EXPECT_TRUE(err.contains("anti_windup.T2")) << err.toStdString();
  EXPECT_TRUE(sameParams(w->document()->params(), before));
}

TEST(Files, EveryPlotExportsPngPdfSvg) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QTemporaryDir dir;
  for (PlotPanel* p : w->plots()) {
    const QString base = dir.filePath(p->id());
    QString err;
    ASSERT_TRUE(p->exportImage(base + ".png", &err, QSize(800, 500))) << err.toStdString();
    QImage img(base + ".png");
    ASSERT_FALSE(img.isNull()) << p->id().toStdString();
    EXPECT_EQ(img.size(), QSize(1600, 1000)) << "PNG at twice the size (HiDPI)";
    // Not blank: the plot drew something besides the background.
    int dark = 0;
    for (int y = 0; y < img.height(); y += 7)
      for (int x = 0; x < img.width(); x += 7) dark += qGray(img.pixel(x, y)) < 128;
    EXPECT_GT(dark, 50) << p->id().toStdString();

    ASSERT_TRUE(p->exportImage(base + ".pdf", &err)) << err.toStdString();
    EXPECT_EQ(readAll(base + ".pdf").substr(0, 5), "%PDF-");
    ASSERT_TRUE(p->exportImage(base + ".svg", &err)) << err.toStdString();
    QSvgRenderer svg(base + ".svg");
    EXPECT_TRUE(svg.isValid()) << p->id().toStdString();
    EXPECT_FALSE(p->exportImage(base + ".bmp", &err)) << "unknown formats are refused";
  }
}

TEST(Files, TracesExportAsCsvWithTheEngineHeader) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QTemporaryDir dir;
  QString err;
  const QStringList files = w->exportTraces(dir.filePath("run.csv"), &err);
  ASSERT_TRUE(err.isEmpty()) << err.toStdString();
  ASSERT_EQ(files.size(), static_cast<int>(w->selectedModes().size()));
  std::string header;
  for (const char* n : traceColumnNames()) header += std::string(header.empty() ? "" : ",") + n;
  for (int i = 0; i < files.size(); ++i) {
    EXPECT_TRUE(files[i].endsWith(
        "-" + QString::fromStdString(w->selectedModes()[static_cast<size_t>(i)]) + ".csv"));
    const std::string text = readAll(files[i]);
    const auto nl = text.find('\n');
    ASSERT_NE(nl, std::string::npos);
    EXPECT_EQ(text.substr(0, nl), header);
    // As many rows as the run has samples, each with every column.
    size_t lines = 0, commas = 0;
    for (char c : text) {
      lines += c == '\n';
      commas += c == ',';
    }
    const auto& run = w->currentStudy()->runs[static_cast<size_t>(i)];
    EXPECT_EQ(lines, run.trace->size() + 1);
    EXPECT_EQ(commas, lines * (kNumCols - 1));
  }
}

TEST(Files, ParameterExportsReadBack) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QTemporaryDir dir;
  QString err;
  for (const char* fmt : {"json", "yaml", "c", "octave"}) {
    const QString path = dir.filePath(QString("out.") + fmt);
    ASSERT_TRUE(w->exportParameters(path, fmt, &err)) << fmt << ": " << err.toStdString();
    const std::string text = readAll(path);
    EXPECT_FALSE(text.empty());
    EXPECT_NE(text.find(paramsHash(w->document()->params())), std::string::npos)
        << fmt << " carries the hash";
    if (std::string(fmt) == "json" || std::string(fmt) == "yaml") {
      EXPECT_EQ(paramsHash(importParams(text, fmt)), paramsHash(w->document()->params())) << fmt;
    }
  }
  // The saved parameter file itself validates with paramsFromText.
  ASSERT_TRUE(w->saveFile(dir.filePath("plain.json"), &err));
  EXPECT_NO_THROW(paramsFromText(readAll(dir.filePath("plain.json"))));
}

TEST(Autosave, EveryChangeOfTheWindowIsWritten) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->paramPanel()->numberEditor("controller.D")->spinBox()->setValue(1.1);
  ASSERT_FALSE(w->autosavePath().isEmpty());
  EXPECT_TRUE(w->autosavePath().startsWith(w.dir.path()));
  const ParamSet saved = readParamsFile(w->autosavePath().toStdString());
  EXPECT_DOUBLE_EQ(saved.controller.D, 1.1);
}

}  // namespace
}  // namespace fivebar::ui::test
