// Issue #17, item 4: powers of ten on one line in the Fig. 14 labels, the Nyquist caption and
// the reached-amplitude label inside the plot, and the axes fitted to every lane (a diverged one
// too).
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QRegularExpression>

#include "tests/ui/ui_test_support.h"
#include "ui/plots/comparison_plot.h"
#include "ui/plots/nyquist_plot.h"
#include "ui/plots/plot_panel.h"

namespace fivebar::ui::test {
namespace {

TEST(Labels, PowersOfTenOnOneLine) {
  EXPECT_EQ(numberWithPowerOfTen(13500, 3), QStringLiteral("1.35·10⁴"));
  EXPECT_EQ(numberWithPowerOfTen(-2e-5, 3), QStringLiteral("-2·10⁻⁵"));
  EXPECT_EQ(numberWithPowerOfTen(99999, 3), QStringLiteral("1·10⁵")) << "rounding carries";
  EXPECT_EQ(numberWithPowerOfTen(12.5, 3), QStringLiteral("12.5"));
  EXPECT_EQ(numberWithPowerOfTen(3180, 3), QStringLiteral("3180"));
  EXPECT_EQ(numberWithPowerOfTen(0.004, 3), QStringLiteral("0.004"));
  EXPECT_EQ(superscript(-12), QStringLiteral("⁻¹²"));
}

TEST(Labels, ComparisonTicksHaveNoExponentForQCustomPlotToSplit) {
  TestWindow w;
  w->resize(1920, 1080);
  ASSERT_TRUE(w.waitCurrent());
  ParamSet p = w->document()->params();
  p.scenario.builtin = ScenarioKind::Severe;  // areas of 10⁴ mm² and more
  w->document()->change(p, "severe");
  ASSERT_TRUE(w.waitCurrent());
  auto ticker = w->comparisonPlot()->plot()->xAxis->ticker().dynamicCast<QCPAxisTickerText>();
  ASSERT_TRUE(ticker);
  for (auto it = ticker->ticks().constBegin(); it != ticker->ticks().constEnd(); ++it) {
    const QString label = it.value();
    EXPECT_LE(label.count('\n'), 1) << label.toStdString();
    EXPECT_FALSE(label.contains(QRegularExpression(R"(\de[+-]?\d)"))) << label.toStdString();
  }
}

TEST(Labels, NyquistCaptionWrapsAndTheReachedLabelStaysInside) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamSet p = w->document()->params();
  p.scenario.builtin = ScenarioKind::Severe;
  w->document()->change(p, "severe");
  ASSERT_TRUE(w.waitCurrent());
  NyquistPlot* ny = w->nyquistPlot();
  ASSERT_TRUE(waitFor([&] { return ny->plot()->itemCount() > 0; }, 20000));
  for (int width : {360, 520, 900}) {
    ny->plot()->resize(width, 420);
    ny->plot()->replot();
    ny->plot()->replot();  // the second sees the laid-out axis rect
    QCPTextElement* caption = nullptr;
    for (int i = 0; i < ny->plot()->plotLayout()->elementCount(); ++i)
      if (auto* t = qobject_cast<QCPTextElement*>(ny->plot()->plotLayout()->elementAt(i)))
        if (t->text().startsWith("Harmonic balance")) caption = t;
    ASSERT_NE(caption, nullptr);
    const QFontMetrics fm(caption->font());
    for (const QString& line : caption->text().split('\n'))
      EXPECT_LE(fm.horizontalAdvance(line), width) << width << ": " << line.toStdString();
    const QRect r = ny->plot()->axisRect()->rect();
    for (int i = 0; i < ny->plot()->itemCount(); ++i) {
      auto* t = qobject_cast<QCPItemText*>(ny->plot()->item(i));
      if (!t || !t->property("reached").toBool()) continue;
      const QPointF a = t->position->pixelPosition();
      const double tw = QFontMetrics(t->font()).horizontalAdvance(t->text());
      double left = a.x() - tw / 2;
      if (t->positionAlignment() & Qt::AlignLeft) left = a.x();
      if (t->positionAlignment() & Qt::AlignRight) left = a.x() - tw;
      EXPECT_GE(left, r.left() - 1) << width << ": " << t->text().toStdString();
      EXPECT_LE(left + tw, r.right() + 1) << width << ": " << t->text().toStdString();
    }
  }
}

TEST(Labels, AutoFitIncludesADivergedLane) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamSet p = w->document()->params();
  p.scenario.builtin = ScenarioKind::Severe;
  w->document()->change(p, "severe");
  ASSERT_TRUE(w.waitCurrent());
  PlotPanel* dist = w->plot("distortion");
  const QCPRange y = dist->plot()->yAxis->range();
  bool sawDiverged = false;
  for (int i = 0; i < dist->plot()->graphCount(); ++i) {
    QCPGraph* g = dist->plot()->graph(i);
    if (!g->name().contains("diverged")) continue;
    sawDiverged = true;
    bool found = false;
    const QCPRange v = g->getValueRange(found);
    ASSERT_TRUE(found);
    // Fitted (within the cap of kDivergedSpan spans of the others).
    EXPECT_GT(y.upper, 0.5 * v.upper)
        << g->name().toStdString() << " up to " << v.upper << ", axis to " << y.upper;
  }
  EXPECT_TRUE(sawDiverged) << "saturated diverges on the severe overload";
}

}  // namespace
}  // namespace fivebar::ui::test
