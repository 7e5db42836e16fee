// Long traces are drawn from a min/max envelope: bounded in rows, every kept row a real sample,
// the extremes of every pixel column kept exactly. Short runs are drawn from every sample.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/sim/simulator.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/model/trace_decimator.h"
#include "ui/plots/plot_panel.h"

namespace fivebar::ui::test {
namespace {

constexpr double kTs = 0.00025;

/// Row k of a synthetic trace: slow and fast waves, a deterministic pseudo-random part and rare
/// single-sample spikes (the extremes a naive subsampling would lose).
Trace::Row syntheticRow(long k) {
  Trace::Row r{};
  const double t = static_cast<double>(k) * kTs;
  std::uint64_t h = static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  const double noise = static_cast<double>(h % 100000) / 100000.0 - 0.5;
  r[kT] = t;
  for (int c = 1; c < kNumCols; ++c)
    r[static_cast<size_t>(c)] =
        std::sin(0.01 * c * t) + 0.3 * std::sin(37.0 * c * t + c) + 0.05 * c * noise;
  if (h % 50021 == 7) r[kX] += 40.0;    // a spike up
  if (h % 70001 == 11) r[kUy] -= 55.0;  // and one down
  r[kK] = static_cast<double>(k);       // the sample's index: which rows were kept
  return r;
}

struct Envelope {
  std::vector<double> lo, hi;
  explicit Envelope(int n)
      : lo(static_cast<size_t>(n), std::numeric_limits<double>::infinity()),
        hi(static_cast<size_t>(n), -std::numeric_limits<double>::infinity()) {}
  void add(int px, double v) {
    lo[static_cast<size_t>(px)] = std::min(lo[static_cast<size_t>(px)], v);
    hi[static_cast<size_t>(px)] = std::max(hi[static_cast<size_t>(px)], v);
  }
};

int pixelOf(double t, double T, int width) {
  return std::clamp(static_cast<int>(std::floor(t / T * width)), 0, width - 1);
}

TEST(Decimation, AnEnvelopeOfALongTraceIsBoundedAndKeepsTheExtremes) {
  const long n = 1'000'000;  // 250 s at 4 kHz, generated twice rather than held
  const double T = static_cast<double>(n - 1) * kTs;
  TraceDecimator dec(0.0, T);
  for (long k = 0; k < n; ++k) dec.add(syntheticRow(k));
  EXPECT_EQ(dec.rowsSeen(), n);
  const Trace kept = dec.finish();

  // Bounded: at most the first, the last and two per column of each pixel column.
  const size_t bound = static_cast<size_t>(TraceDecimator::kColumns) * (2 + 2 * kNumCols);
  EXPECT_LE(kept.size(), bound);
  EXPECT_LT(kept.size(), static_cast<size_t>(n) / 4);
  EXPECT_GT(kept.size(), static_cast<size_t>(TraceDecimator::kColumns));

  // Real samples, in time order, the first and the last among them.
  ASSERT_FALSE(kept.rows.empty());
  EXPECT_EQ(kept.rows.front()[kK], 0.0);
  EXPECT_EQ(kept.rows.back()[kK], static_cast<double>(n - 1));
  for (size_t i = 0; i < kept.size(); ++i) {
    const long k = static_cast<long>(kept.rows[i][kK]);
    ASSERT_EQ(kept.rows[i], syntheticRow(k)) << "row " << i << " is not sample " << k;
    if (i > 0) {
      ASSERT_GT(kept.rows[i][kT], kept.rows[i - 1][kT]);
    }
  }

  // Drawn at a plot's width, every pixel column covers exactly the values of the whole trace:
  // the same minimum and maximum, for every column of the trace.
  const std::vector<int> widths{TraceDecimator::kColumns, 1024, 512};
  const std::vector<int> cols{static_cast<int>(kX), static_cast<int>(kUy), static_cast<int>(kD)};
  std::vector<Envelope> full, drawn;
  for (const int width : widths)
    for (size_t c = 0; c < cols.size(); ++c) {
      full.emplace_back(width);
      drawn.emplace_back(width);
    }
  const auto addTo = [&](std::vector<Envelope>& env, const Trace::Row& r) {
    for (size_t w = 0; w < widths.size(); ++w)
      for (size_t c = 0; c < cols.size(); ++c)
        env[w * cols.size() + c].add(pixelOf(r[kT], T, widths[w]), r[static_cast<size_t>(cols[c])]);
  };
  for (long k = 0; k < n; ++k) addTo(full, syntheticRow(k));
  for (const auto& r : kept.rows) addTo(drawn, r);
  for (size_t e = 0; e < full.size(); ++e)
    for (size_t px = 0; px < full[e].lo.size(); ++px) {
      ASSERT_EQ(drawn[e].lo[px], full[e].lo[px]) << "column " << cols[e % cols.size()] << ", pixel "
                                                 << px << " of " << widths[e / cols.size()];
      ASSERT_EQ(drawn[e].hi[px], full[e].hi[px]) << "column " << cols[e % cols.size()] << ", pixel "
                                                 << px << " of " << widths[e / cols.size()];
    }
  // The spikes are there.
  double xMax = -1e300, uyMin = 1e300;
  for (const auto& r : kept.rows) {
    xMax = std::max(xMax, r[kX]);
    uyMin = std::min(uyMin, r[kUy]);
  }
  EXPECT_GT(xMax, 30.0);
  EXPECT_LT(uyMin, -45.0);
}

TEST(Decimation, ShortRunsAreNotDecimated) {
  // The studio's default set is drawn from every sample.
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const ParamSet& p = w->document()->params();
  Simulation sim(p);
  const long samples = static_cast<long>(std::floor(sim.endTime() / p.controller.Ts + 1e-9)) + 1;
  EXPECT_FALSE(TraceDecimator::decimates(samples)) << samples << " samples";
  EXPECT_FALSE(TraceDecimator::decimates(TraceDecimator::kDecimateAbove));
  EXPECT_TRUE(TraceDecimator::decimates(TraceDecimator::kDecimateAbove + 1));
  long longest = 0;
  for (const ModeRun& run : w->currentStudy()->runs) {
    EXPECT_FALSE(run.decimated) << run.mode;
    EXPECT_EQ(static_cast<long>(run.trace->size()), run.samples) << run.mode;
    if (!run.diverged()) {
      EXPECT_EQ(run.samples, samples) << run.mode;  // a diverged one ends early
    }
    longest = std::max(longest, run.samples);
  }
  EXPECT_EQ(longest, samples);
  // The time plots draw every sample: QCustomPlot is given, of the whole run, the samples its
  // adaptive sampling draws at the plot's pixel grid (the same pixels: pixel_decimation_test),
  // from the first sample to the last.
  PlotPanel* actuation = w->plot("actuation");
  ASSERT_NE(actuation, nullptr);
  actuation->redrawNow();
  int most = 0;
  for (int g = 0; g < actuation->plot()->graphCount(); ++g) {
    const QCPGraph* graph = actuation->plot()->graph(g);
    most = std::max(most, graph->dataCount());
    if (graph->dataCount() > 0 && graph->name() == "AWCA") {
      EXPECT_EQ(graph->data()->constBegin()->key, 0.0);
      EXPECT_NEAR((graph->data()->constEnd() - 1)->key,
                  static_cast<double>(samples - 1) * p.controller.Ts, 1e-9);
    }
  }
  EXPECT_GT(most, 0);
  EXPECT_LE(most, samples);
}

TEST(Decimation, ALongRunInTheWorkerIsDecimatedWithTheSameMetrics) {
  // Just above the threshold: the decimated run against the whole one.
  ParamSet p;
  p.simulation.t_end = 20.0;  // 80 001 samples
  p.plant.type = PlantType::Ideal;
  SimulationWorker worker;
  StudyPtr got;
  QObject::connect(&worker, &SimulationWorker::finished, [&](StudyPtr r) { got = r; });
  SimulationWorker::Options o;
  o.analyze = false;
  worker.submit(p, {"awca"}, o);
  ASSERT_TRUE(waitFor([&] { return got != nullptr; }, 120000));
  ASSERT_EQ(got->runs.size(), 1u);
  const ModeRun& run = got->runs.front();
  ASSERT_TRUE(run.error.empty()) << run.error;
  const RunResult whole = simulate(p, AwMode::Awca);
  EXPECT_TRUE(run.decimated);
  EXPECT_EQ(run.samples, static_cast<long>(whole.trace.size()));
  EXPECT_LT(run.trace->size(), whole.trace.size() / 2);
  EXPECT_EQ(toJson(run.metrics).dump(), toJson(whole.metrics).dump());
  const auto sat = axisSaturationTime(whole.trace, p.controller.Ts);
  EXPECT_EQ(run.axisSaturation, sat);
  // The kept rows are rows of the whole trace.
  size_t j = 0;
  for (const auto& r : run.trace->rows) {
    while (j < whole.trace.size() && whole.trace.rows[j][kT] < r[kT]) ++j;
    ASSERT_LT(j, whole.trace.size());
    ASSERT_EQ(whole.trace.rows[j], r);
  }
}

TEST(Decimation, AnHourLongRunIsDrawnFromBoundedData) {
  // simulation.t_end at its bound: 3600 s at 4 kHz, 14.4 M samples per mode.
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->setSelectedModes({"awca"});
  ParamSet p = w->document()->params();
  p.simulation.t_end = 3600.0;
  p.plant.type = PlantType::Ideal;
  w->document()->change(p, "test");
  ASSERT_TRUE(w.waitCurrent(600000));
  const ModeRun& run = w->currentStudy()->runs.front();
  ASSERT_TRUE(run.error.empty()) << run.error;
  EXPECT_TRUE(run.decimated);
  EXPECT_EQ(run.samples, 14'400'001);
  const size_t bound = static_cast<size_t>(TraceDecimator::kColumns) * (2 + 2 * kNumCols);
  EXPECT_LE(run.trace->size(), bound);
  // Every plot holds at most the decimated rows per curve.
  for (PlotPanel* pl : w->plots())
    for (int g = 0; g < pl->plot()->graphCount(); ++g)
      EXPECT_LE(static_cast<size_t>(pl->plot()->graph(g)->dataCount()), bound)
          << pl->id().toStdString() << " graph " << g;
  // The export refuses a decimated trace instead of writing part of it.
  QString err;
  EXPECT_TRUE(w->exportTraces(w.dir.filePath("trace.csv"), &err).isEmpty());
  EXPECT_TRUE(err.contains("fivebar run")) << err.toStdString();
}

}  // namespace
}  // namespace fivebar::ui::test
