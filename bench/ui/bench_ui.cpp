// fivebar-bench-ui: how the studio keeps up.
//   StudioParamChangeToRedraw  a parameter change (through the panel's spin box) until every
//                              visible plot has been replotted with the new run and painted on
//                              the screen (PlotPanel::drawnCount): 4 modes, the paper's
//                              scenario, the model plant (goal: median <= 16 ms); also the
//                              GUI thread's CPU time per change (gui_cpu_ms).
//   StudioRedrawParts          the GUI thread's part of it, plot by plot: scene and replot.
//   StudioSliderDrag/N         a slider dragged by 120 steps, an event every N ms (0: as fast as
//                              the event loop takes them): studies drawn (on the screen) per
//                              second of drag (goal: >= 30).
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
#include <QSlider>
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
  waitFor([&] { return current(*w); }, 300000);  // returns as soon as shown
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
  std::vector<double> ms, guiCpu;
  int k = 0;
  for (auto _ : state) {
    std::vector<long> before;
    for (auto* p : w->plots()) before.push_back(p->drawnCount());
    const double cpu0 = threadCpuSeconds();
    QElapsedTimer clock;
    clock.start();
    spin->setValue((k++ % 2) ? 0.700 : 0.720);
    const bool ok = waitFor(
        [&] {
          if (!current(*w)) return false;
          for (size_t i = 0; i < w->plots().size(); ++i)
            if (w->plots()[i]->isVisible() && w->plots()[i]->drawnCount() == before[i])
              return false;
          return true;
        },
        30000);
    ms.push_back(static_cast<double>(clock.nsecsElapsed()) * 1e-6);
    guiCpu.push_back((threadCpuSeconds() - cpu0) * 1e3);
    if (!ok) state.SkipWithError("no redraw within 30 s");
  }
  std::sort(ms.begin(), ms.end());
  std::sort(guiCpu.begin(), guiCpu.end());
  if (!ms.empty()) {
    state.counters["median_ms"] = ms[ms.size() / 2];
    state.counters["p90_ms"] = ms[ms.size() * 9 / 10];
    state.counters["min_ms"] = ms.front();
    // The GUI thread's CPU per change (the parameter panel, the scenes, the replots, the
    // paint), median: what the machine's load moves least.
    state.counters["gui_cpu_ms"] = guiCpu[guiCpu.size() / 2];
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
    // Generous: under callgrind a study takes tens of seconds.
    if (!waitFor([&] { return current(*w); }, 300000)) {
      state.SkipWithError("no study within 300 s");
      return;
    }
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

// A slider dragged: the controller.D slider moved by kDragSteps steps, one step per event,
// the events coming every `interval` ms (state.range(0); 0: as fast as the event loop takes
// them, a step whenever it is idle), as QSlider's own drag moves it (setSliderDown, then
// setSliderPosition at each event). Counts the studies drawn while the drag lasts (every
// visible plot replotted with a new study) per second of drag; and the time from the release
// until the last position is drawn. Goal: >= 30 updates per second.
constexpr int kDragSteps = 120;

void StudioSliderDrag(benchmark::State& state) {
  auto w = makeWindow();
  QSlider* slider = w->paramPanel()->numberEditor("controller.D")->slider();
  const int interval = static_cast<int>(state.range(0));
  double rate = 0, drawn = 0, settleMs = 0, dragS = 0;
  int pass = 0;
  for (auto _ : state) {
    // Plots redrawn with a new study: counted when the last visible plot replotted after it.
    long updates = 0;
    std::vector<long> atShown;
    bool waiting = false;
    auto shown = QObject::connect(w.get(), &MainWindow::studyShown, [&] {
      atShown.clear();
      for (auto* p : w->plots()) atShown.push_back(p->drawnCount());
      waiting = true;
    });
    std::vector<QMetaObject::Connection> replotted;
    for (auto* p : w->plots())
      replotted.push_back(QObject::connect(p, &fivebar::ui::PlotPanel::drawnOnScreen, [&] {
        if (!waiting) return;
        for (size_t i = 0; i < w->plots().size(); ++i)
          if (w->plots()[i]->isVisible() && w->plots()[i]->drawnCount() <= atShown[i]) return;
        waiting = false;
        ++updates;
      }));
    const int from = (pass++ % 2) ? slider->maximum() / 2 + kDragSteps : slider->maximum() / 2;
    const int dir = from > slider->maximum() / 2 ? -1 : 1;
    slider->setSliderDown(true);
    QElapsedTimer clock;
    clock.start();
    int step = 0;
    QTimer mouse;
    mouse.setInterval(interval);
    QObject::connect(&mouse, &QTimer::timeout, [&] {
      if (step >= kDragSteps) return;
      slider->setSliderPosition(from + dir * (++step));
    });
    mouse.start();
    waitFor([&] { return step >= kDragSteps; }, 60000);
    mouse.stop();
    const double dragMs = static_cast<double>(clock.nsecsElapsed()) * 1e-6;
    const long duringDrag = updates;
    slider->setSliderDown(false);
    clock.restart();
    const bool ok = waitFor([&] { return current(*w) && !waiting; }, 30000);
    settleMs = static_cast<double>(clock.nsecsElapsed()) * 1e-6;
    QObject::disconnect(shown);
    for (auto& c : replotted) QObject::disconnect(c);
    if (!ok) state.SkipWithError("the last position was not drawn within 30 s");
    rate = static_cast<double>(duringDrag) / (dragMs * 1e-3);
    drawn = static_cast<double>(duringDrag);
    dragS = dragMs * 1e-3;
  }
  state.counters["updates_per_s"] = rate;
  state.counters["updates"] = drawn;
  state.counters["drag_s"] = dragS;
  state.counters["release_to_drawn_ms"] = settleMs;
}
BENCHMARK(StudioSliderDrag)
    ->Arg(0)
    ->Arg(8)
    ->Iterations(3)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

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
