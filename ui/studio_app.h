#pragma once
// The studio's entry point: fivebar-studio [FILE], or
// fivebar-studio --screenshot out.png [--size WxH] [FILE], which renders the main window after
// the first simulation into a PNG and exits.

#include <QSize>
#include <QString>
#include <functional>

class QWidget;

namespace fivebar::ui {

class MainWindow;

int runStudio(int argc, char** argv);

/// Sets the application's names, style and palette (used by the studio, the tests and the
/// benchmarks alike).
void initStudioApplication();

/// Waits (running the event loop) until `w` shows a study of its current parameters and its
/// plots have been drawn, then grabs it into `path` (empty: only wait). False on timeout or
/// write failure.
bool renderScreenshot(MainWindow& w, const QString& path, int timeoutMs = 30000,
                      QString* error = nullptr);
/// With the link panel connected: uploads the document's set (no question), arms, starts and
/// waits until the controller's run has ended and is overlaid on the plots.
bool runOnController(MainWindow& w, int timeoutMs, QString* error = nullptr);

/// The same in a real-time run stopped at simulated time t (s): the mechanism mid-motion, the
/// plots scrolled.
bool renderRealtimeScreenshot(MainWindow& w, const QString& path, double t, int timeoutMs = 30000,
                              QString* error = nullptr);

/// Runs the event loop (blocking between events, never spinning) until `done` holds or
/// `timeoutMs` passed; returns done().
bool waitUntil(const std::function<bool()>& done, int timeoutMs);

/// Parses "WxH" (e.g. "1920x1080"); invalid: an invalid size.
QSize parseSize(const QString& text);

}  // namespace fivebar::ui
