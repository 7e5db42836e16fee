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

namespace fivebar::ui::test {

/// Runs the event loop until `done` holds or `timeoutMs` passed; returns done().
inline bool waitFor(const std::function<bool()>& done, int timeoutMs = 20000) {
  QElapsedTimer clock;
  clock.start();
  while (!done()) {
    if (clock.elapsed() > timeoutMs) return false;
    QApplication::processEvents(QEventLoop::AllEvents, 10);
  }
  return true;
}

/// True when `w` shows a study of its document's current parameters.
inline bool showsCurrent(const MainWindow& w) {
  const auto s = w.currentStudy();
  return s && s->generation == w.worker()->latest() && sameParams(s->params, w.document()->params());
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

}  // namespace fivebar::ui::test
