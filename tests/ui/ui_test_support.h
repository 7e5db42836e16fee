#pragma once
// Shared helpers of the studio's UI tests: a QApplication for the whole test binary (a gtest
// Environment, offscreen), a main window without settings and dialogs, and waiting on the event
// loop.

#include <QApplication>
#include <QElapsedTimer>
#include <QTemporaryDir>
#include <functional>
#include <memory>

#include "ui/main_window.h"
#include "ui/model/simulation_worker.h"
#include "ui/model/studio_document.h"
#include "ui/plots/plot_panel.h"
#include "ui/studio_app.h"

namespace fivebar::ui::test {

/// Runs the event loop (without spinning) until `done` holds or `timeoutMs` passed.
inline bool waitFor(const std::function<bool()>& done, int timeoutMs = 20000) {
  return waitUntil(done, timeoutMs);
}

/// True when `w` shows a study of its document's current parameters.
inline bool showsCurrent(const MainWindow& w) {
  const auto s = w.currentStudy();
  return s && s->generation == w.worker()->latest() &&
         sameParams(s->params, w.document()->params());
}

/// A window for tests: no settings, autosave in a temporary directory, no questions asked.
struct TestWindow {
  QTemporaryDir dir;
  std::unique_ptr<MainWindow> window;
  TestWindow() {
    StudioOptions o;
    o.useSettings = false;
    o.autosave = true;
    o.offerRestore = false;
    o.confirmClose = false;
    o.autosaveDir = dir.path();
    window = std::make_unique<MainWindow>(o);
    window->resize(1600, 960);
    window->applyDefaultLayout();
    window->show();
  }
  MainWindow& operator*() { return *window; }
  MainWindow* operator->() { return window.get(); }
  bool waitCurrent(int timeoutMs = 30000) {
    return waitFor([this] { return showsCurrent(*window); }, timeoutMs);
  }
};

/// Shows `scene` in `plot` (resized to w x h) as the studio does: every lane's rows, the view
/// fitted, replotted at once.
inline void drawScene(PlotPanel& plot, const PlotScene& scene, int w = 420, int h = 300) {
  plot.resize(w, h);
  plot.show();
  plot.setScene(scene);
  for (size_t l = 0; l < scene.lanes.size(); ++l)
    if (scene.lanes[l].trace) plot.appendRows(static_cast<int>(l), 0, scene.lanes[l].trace->size());
  plot.fitAll();
  plot.redrawNow();
}

}  // namespace fivebar::ui::test
