// fivebar-bench-ui: how the studio keeps up.
//   StudioParamChangeToRedraw  a parameter change (through the panel's spin box) until every
//                              plot has been replotted with the new run: 4 modes, the paper's
//                              scenario, the model plant (goal: median <= 16 ms).
//   StudioRealtimeCpu          CPU time of the process per wall-clock time while the real-time
//                              run plays at 1x with the model plant and the plots redraw at
//                              60 Hz, measured with getrusage over 5 s (goal: <= 0.5 of a core).
// Runs offscreen unless a display is set (QT_QPA_PLATFORM overrides).
#include <sys/resource.h>
#include <time.h>

#include <benchmark/benchmark.h>
#include <qcustomplot.h>
#include <QApplication>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QTimer>
#include <algorithm>
#include <memory>
#include <vector>

#include "ui/main_window.h"
#include "ui/model/realtime_runner.h"
#include "ui/model/simulation_worker.h"
#include "ui/model/studio_document.h"
#include "ui/plots/plot_panel.h"
#include "ui/plots/plot_scene_builder.h"
#include "ui/studio_app.h"
#include "ui/widgets/number_editor.h"
#include "ui/widgets/param_panel.h"

namespace {

using fivebar::ui::MainWindow;

bool waitFor(const std::function<bool()>& done, int timeoutMs) {
  return fivebar::ui::waitUntil(done, timeoutMs);
}

bool current(const MainWindow& w) {
  const auto s = w.currentStudy();
  return s && s->generation == w.worker()->latest() &&
         fivebar::ui::sameParams(s->params, w.document()->params());
}

std::unique_ptr<MainWindow> makeWindow() {
  fivebar::ui::StudioOptions o;
  o.useSettings = false;
  o.autosave = false;
  o.offerRestore = false;
  o.confirmClose = false;
  auto w = std::make_unique<MainWindow>(o);
  w->resize(1920, 1080);
  w->applyDefaultLayout();
  w->show();
  waitFor([&] { return current(*w); }, 30000);
  waitFor([] { return false; }, 300);
  return w;
}

/// CPU time of the calling thread (s): what the GUI thread spent, whatever else runs.
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void StudioParamChangeToRedraw(benchmark::State& state) {
  auto w = makeWindow();
  QDoubleSpinBox* spin = w->paramPanel()->numberEditor("controller.D")->spinBox();
  std::vector<double> ms;
  int k = 0;
  for (auto _ : state) {
    std::vector<long> before;
    for (auto* p : w->plots()) before.push_back(p->replotCount());
    QElapsedTimer clock;
    clock.start();
    spin->setValue((k++ % 2) ? 0.700 : 0.720);
    const bool ok = waitFor(
        [&] {
          if (!current(*w)) return false;
          for (size_t i = 0; i < w->plots().size(); ++i)
            if (w->plots()[i]->isVisible() && w->plots()[i]->replotCount() == before[i])
              return false;
          return true;
        },
        30000);
    ms.push_back(static_cast<double>(clock.nsecsElapsed()) * 1e-6);
    if (!ok) state.SkipWithError("no redraw within 30 s");
  }
  std::sort(ms.begin(), ms.end());
  if (!ms.empty()) {
    state.counters["median_ms"] = ms[ms.size() / 2];
    state.counters["p90_ms"] = ms[ms.size() * 9 / 10];
    state.counters["min_ms"] = ms.front();
  }
  state.counters["sim_ms"] = w->currentStudy()->elapsedMs;
  // Where the GUI thread's part goes: each plot's replot, averaged by QCustomPlot.
  for (auto* p : w->plots())
    if (p->isVisible())
      state.counters["replot_ms_" + p->id().toStdString()] = p->plot()->replotTime(true);
}
BENCHMARK(StudioParamChangeToRedraw)->Iterations(40)->UseRealTime()->Unit(benchmark::kMillisecond);

// Where the GUI thread's part of a redraw goes, plot by plot, for the study on screen (no
// simulation): the scene (setScene, the rows, fitAll) and the replot, each timed alone.
void StudioRedrawParts(benchmark::State& state) {
  auto w = makeWindow();
  // Two studies, as the parameter changes of StudioParamChangeToRedraw alternate.
  QDoubleSpinBox* spin = w->paramPanel()->numberEditor("controller.D")->spinBox();
  std::vector<fivebar::ui::StudyPtr> studies;
  for (const double d : {0.720, 0.700}) {
    spin->setValue(d);
    waitFor([&] { return current(*w); }, 30000);
    studies.push_back(w->currentStudy());
  }
  std::vector<fivebar::ui::PlotScene> scenes;
  for (const auto& s : studies) scenes.push_back(fivebar::ui::PlotSceneBuilder::study(*s));
  std::vector<double> sceneMs(w->plots().size(), 0.0), replotMs(w->plots().size(), 0.0);
  long n = 0;
  for (auto _ : state) {
    const fivebar::ui::PlotScene& scene = scenes[static_cast<size_t>(n % 2)];
    for (size_t i = 0; i < w->plots().size(); ++i) {
      fivebar::ui::PlotPanel* p = w->plots()[i];
      if (!p->isVisible()) continue;
      const double c0 = threadCpuSeconds();
      p->setScene(scene);
      for (size_t l = 0; l < scene.lanes.size(); ++l)
        if (scene.lanes[l].trace)
          p->appendRows(static_cast<int>(l), 0, scene.lanes[l].trace->size());
      for (size_t l = 0; l < scene.lanes.size(); ++l) p->laneFinished(static_cast<int>(l));
      p->fitAll();
      const double c1 = threadCpuSeconds();
      p->redrawNow();
      sceneMs[i] += (c1 - c0) * 1e3;
      replotMs[i] += (threadCpuSeconds() - c1) * 1e3;
    }
    ++n;
  }
  for (size_t i = 0; i < w->plots().size(); ++i)
    if (w->plots()[i]->isVisible()) {
      const std::string id = w->plots()[i]->id().toStdString();
      state.counters["scene_cpu_ms_" + id] = sceneMs[i] / static_cast<double>(n);
      state.counters["replot_cpu_ms_" + id] = replotMs[i] / static_cast<double>(n);
    }
}
BENCHMARK(StudioRedrawParts)->Iterations(40)->UseRealTime()->Unit(benchmark::kMillisecond);

void StudioRealtimeCpu(benchmark::State& state) {
  auto w = makeWindow();
  w->setRunMode(MainWindow::RunMode::Realtime);
  fivebar::ui::RealtimeRunner* rt = w->runner();
  rt->setSpeed(1.0);
  double share = 0, simulated = 0, frames = 0;
  for (auto _ : state) {
    long frameCount = 0;
    auto conn = QObject::connect(rt, &fivebar::ui::RealtimeRunner::frame, [&] { ++frameCount; });
    const double cpu0 = cpuSeconds();
    QElapsedTimer wall;
    wall.start();
    rt->play();
    double simAcc = 0;
    // The scenario lasts about 1.3 s: start over whenever it ends.
    auto again = QObject::connect(rt, &fivebar::ui::RealtimeRunner::runFinished, [&] {
      QTimer::singleShot(0, [&] {
        simAcc += rt->simTime();
        rt->reset();
        rt->play();
      });
    });
    waitFor([&] { return wall.elapsed() >= 5000; }, 6000);
    QObject::disconnect(again);
    simAcc += rt->simTime();
    rt->pause();
    const double wallS = static_cast<double>(wall.nsecsElapsed()) * 1e-9;
    share = (cpuSeconds() - cpu0) / wallS;
    simulated = simAcc / wallS;
    frames = static_cast<double>(frameCount) / wallS;
    QObject::disconnect(conn);
  }
  state.counters["cpu_share_of_one_core"] = share;
  state.counters["realtime_factor"] = simulated;
  state.counters["fps"] = frames;
}
BENCHMARK(StudioRealtimeCpu)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM") && qEnvironmentVariableIsEmpty("DISPLAY"))
    qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  fivebar::ui::initStudioApplication();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
