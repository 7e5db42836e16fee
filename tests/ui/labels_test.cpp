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

TEST(Labels, TheValuesAboveTheFigure14BarsAreNotClipped) {
  // 1.34 (AWCA's end-point overshoot) above the tallest bar was cut by the axis rect's top: the
  // head room was 30 % of the range, too little on a low plot.
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QCustomPlot* p = w->comparisonPlot()->plot();
  for (const int height : {330, 240}) {
    p->resize(460, height);
    p->replot();
    p->replot();  // the second fits to the laid-out axis rect
    const QRect r = p->axisRect()->rect();
    int values = 0;
    for (int i = 0; i < p->itemCount(); ++i) {
      auto* t = qobject_cast<QCPItemText*>(p->item(i));
      if (!t || t->rotation() != -90) continue;
      ++values;
      const double top = t->position->pixelPosition().y() - t->padding().left() -
                         QFontMetrics(t->font()).horizontalAdvance(t->text());
      EXPECT_GE(top, r.top() - 1) << height << ": " << t->text().toStdString();
    }
    EXPECT_GT(values, 10);
  }
}

TEST(Labels, TheActuationValueLabelsFitTheirRects) {
  // "u_x, v_x [m/s²]" written upwards ran into the lower rect's "u_y, v_y [m/s²]" at 1920x1080
  // (two rects of about 70 px): a low rect gets "x [m/s²]".
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QCustomPlot* p = w->plot("actuation")->plot();
  for (const int height : {300, 700}) {
    p->resize(320, height);
    p->replot();
    p->replot();  // the second sees the laid-out rects
    for (QCPAxisRect* r : p->axisRects()) {
      QCPAxis* a = r->axis(QCPAxis::atLeft);
      EXPECT_LE(QFontMetrics(a->labelFont()).horizontalAdvance(a->label()), r->height())
          << height << ": " << a->label().toStdString();
      EXPECT_TRUE(a->label().endsWith("[m/s²]")) << "the unit stays for the cursor";
      if (height == 700) {
        EXPECT_TRUE(a->label().startsWith("u_")) << "room for the full one";
      }
    }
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

TEST(Labels, TheVerdictsNameEachModeOnce) {
  // The studio's analysis appended its modes to the core's default ones: linear, AWCS and AWCA
  // were analyzed twice, and listed twice in the caption and the status bar.
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const analysis::AnalysisResult* a = w->nyquistPlot()->analysis();
  ASSERT_NE(a, nullptr);
  size_t continuous = 0;
  for (const auto& v : a->verdicts) continuous += v.sampled ? 0 : 1;
  EXPECT_EQ(continuous, 2 * w->selectedModes().size()) << "one per mode and view";
  QCPTextElement* caption = nullptr;
  QCustomPlot* p = w->nyquistPlot()->plot();
  for (int i = 0; i < p->plotLayout()->elementCount(); ++i)
    if (auto* t = qobject_cast<QCPTextElement*>(p->plotLayout()->elementAt(i)))
      if (t->text().startsWith("Harmonic balance")) caption = t;
  ASSERT_NE(caption, nullptr);
  // "velocity: no limit cycle (linear, AWCS, ...)": no name twice within the parentheses.
  const QString text = QString(caption->text()).replace(QRegularExpression("\\n +"), " ");
  for (const QString& line : text.split('\n')) {
    const auto m = QRegularExpression(R"(\(([^()]*)\)$)").match(line);
    if (!m.hasMatch()) continue;
    const QStringList names = m.captured(1).split(", ");
    EXPECT_EQ(QSet<QString>(names.begin(), names.end()).size(), names.size()) << line.toStdString();
  }
  // "HB AWCA: no limit cycle (margin 0.25 / 0.25)": one margin per view.
  EXPECT_LE(w->statusVerdict().count(" / "), 1) << w->statusVerdict().toStdString();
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
