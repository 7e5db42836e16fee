#include "ui/studio_app.h"

#if __has_include(<malloc.h>)
#include <malloc.h>
#endif

#include <QApplication>
#include <QBuffer>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QLineEdit>
#include <QMessageBox>
#include <QPixmap>
#include <QRegularExpression>
#include <QSpinBox>
#include <QStyleFactory>
#include <QTimer>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "core/common/utf8.hpp"
#include "core/io/param_files.hpp"
#include "core/io/read_file.hpp"
#include "core/lesson/lesson.hpp"
#include "ui/atomic_save.h"
#include "ui/lesson/lesson_session.h"
#include "ui/lesson/presentation.h"
#include "ui/link/controller_link.h"
#include "ui/link/link_panel.h"
#include "ui/link/telemetry_overlay.h"
#include "ui/main_window.h"
#include "ui/model/autosave.h"
#include "ui/model/realtime_runner.h"
#include "ui/model/simulation_worker.h"
#include "ui/model/studio_document.h"
#include "ui/plots/plot_panel.h"

// Resources of a static library are registered explicitly (outside any namespace).
static void initStudioResources() {
  Q_INIT_RESOURCE(resources);
}

namespace fivebar::ui {

namespace {

/// A screenshot as PNG through the core's atomic writer.
bool savePng(const QPixmap& pm, const QString& path, QString* error) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!pm.save(&buffer, "PNG")) {
    if (error) *error = QStringLiteral("cannot render %1 as PNG").arg(path);
    return false;
  }
  return saveAtomically(path, bytes, error);
}

}  // namespace

void initStudioApplication() {
#ifdef M_MMAP_THRESHOLD  // glibc
  // Each study allocates its traces anew (4 modes x ~3 MB for the paper's scenario) on the
  // worker threads and frees the previous ones: by glibc's defaults, blocks that large are
  // mapped and unmapped (or trimmed off the heap) each time, and every page is faulted in
  // again at the next study (~12 % of a run's CPU). Kept in the heap instead, up to sizes no
  // study reaches; what the studio holds stays bounded by its largest study (the long runs are
  // decimated as they run, ui/model/trace_decimator.h).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  initStudioResources();
  QCoreApplication::setOrganizationName("FIVEBAR");
  QCoreApplication::setOrganizationDomain("fivebar.example");
  QCoreApplication::setApplicationName("FIVEBAR Anti-Windup Studio");
  QCoreApplication::setApplicationVersion(FIVEBAR_VERSION);  // the project's (CMakeLists.txt)
  // The application id of the installed desktop entry and AppStream metainfo (resources/desktop):
  // lets the window system tie the window to the entry and its icon.
  QGuiApplication::setDesktopFileName(QStringLiteral(FIVEBAR_APP_ID));
  if (auto* app = qobject_cast<QApplication*>(QCoreApplication::instance())) {
    if (QStyle* fusion = QStyleFactory::create("Fusion")) app->setStyle(fusion);
    app->setWindowIcon(QIcon(":/icons/fivebar-studio.svg"));
  }
}

bool renderRealtimeScreenshot(MainWindow& w, const QString& path, double t, int timeoutMs,
                              QString* error) {
  // The first instant study gives the analysis (Nyquist, verdict) a head start.
  renderScreenshot(w, QString(), timeoutMs, nullptr);
  w.setRunMode(MainWindow::RunMode::Realtime);
  RealtimeRunner* rt = w.runner();
  QElapsedTimer clock;
  clock.start();
  while (rt->simTime() < t && !rt->finished() && clock.elapsed() < timeoutMs) {
    const double need = t - rt->simTime();
    for (long k = 0; k < 64 && need > 0 && rt->simTime() < t && !rt->finished(); ++k)
      rt->stepOnce();
    QApplication::processEvents(QEventLoop::AllEvents, 5);
  }
  QElapsedTimer settle;
  settle.start();
  waitUntil([&] { return settle.elapsed() >= 400; }, 1000);
  for (PlotPanel* p : w.plots()) p->redrawNow();
  QApplication::processEvents();
  return savePng(w.grab(), path, error);
}

QSize parseSize(const QString& text) {
  static const QRegularExpression re(R"(^\s*(\d+)\s*[xX]\s*(\d+)\s*$)");
  const auto m = re.match(text);
  if (!m.hasMatch()) return {};
  const QSize s(m.captured(1).toInt(), m.captured(2).toInt());
  return (s.width() >= 320 && s.height() >= 240 && s.width() <= 10000 && s.height() <= 10000)
             ? s
             : QSize();
}

bool waitUntil(const std::function<bool()>& done, int timeoutMs) {
  QElapsedTimer clock;
  clock.start();
  QTimer wake;  // bounds each wait for events
  wake.start(5);
  while (!done()) {
    if (clock.elapsed() > timeoutMs) return false;
    QCoreApplication::processEvents(QEventLoop::WaitForMoreEvents);
  }
  return true;
}

bool renderScreenshot(MainWindow& w, const QString& path, int timeoutMs, QString* error) {
  // A study of the document's current parameters must be on screen.
  const auto current = [&w] {
    return w.currentStudy() && w.currentStudy()->generation == w.worker()->latest() &&
           sameParams(w.currentStudy()->params, w.document()->params());
  };
  if (!waitUntil(current, timeoutMs)) {
    if (error) *error = QStringLiteral("no simulation result within %1 ms").arg(timeoutMs);
    return false;
  }
  // Let the queued replots and the layout settle.
  QElapsedTimer settle;
  settle.start();
  waitUntil([&] { return settle.elapsed() >= 400; }, 1000);
  if (path.isEmpty()) return true;
  for (PlotPanel* p : w.plots()) p->redrawNow();
  QApplication::processEvents();
  return savePng(w.grab(), path, error);
}

bool runOnController(MainWindow& w, int timeoutMs, QString* error) {
  auto fail = [&](const QString& why) {
    if (error) *error = why;
    return false;
  };
  ControllerLink* link = w.controllerLink();
  LinkPanel* panel = w.linkPanel();
  if (!waitUntil(
          [&] {
            return link->status() == ControllerLink::Status::Connected &&
                   !link->controllerParamsHash().empty();
          },
          timeoutMs))
    return fail(QStringLiteral("not connected: %1").arg(link->statusText()));
  if (!waitUntil([&] { return w.currentStudy() != nullptr; }, timeoutMs))
    return fail(QStringLiteral("no local simulation"));
  std::optional<UploadResult> up;
  auto c = QObject::connect(link, &ControllerLink::uploadFinished,
                            [&](const UploadResult& r) { up = r; });
  panel->setConfirmer([](const std::vector<JsonDifference>&, const QString&) { return true; });
  if (!panel->uploadNow()) return fail(link->lastError());
  waitUntil([&] { return up.has_value(); }, timeoutMs);
  QObject::disconnect(c);
  if (!up || !up->ok)
    return fail(up ? up->message + " " + up->violations.join("; ")
                   : QStringLiteral("no answer to the upload"));
  using link::ControllerState;
  using link::MessageType;
  // From wherever an earlier session left it: safe_hold -> idle, fault -> idle, then armed.
  if (link->controllerState() == ControllerState::kSafeHold)
    link->sendCommand(MessageType::kDisarm);
  if (link->controllerState() == ControllerState::kFault)
    link->sendCommand(MessageType::kResetFault);
  waitUntil(
      [&] {
        return link->controllerState() == ControllerState::kIdle ||
               link->controllerState() == ControllerState::kArmed;
      },
      2000);
  if (link->controllerState() == ControllerState::kIdle) link->sendCommand(MessageType::kArm);
  if (!waitUntil([&] { return link->controllerState() == ControllerState::kArmed; }, timeoutMs))
    return fail(QStringLiteral("the controller did not arm"));
  const int before = w.telemetryOverlay()->runs();
  link->sendCommand(MessageType::kStart);
  if (!waitUntil(
          [&] { return w.telemetryOverlay()->runs() > before && w.telemetryOverlay()->finished(); },
          timeoutMs))
    return fail(QStringLiteral("the run did not end within %1 s").arg(timeoutMs / 1000));
  waitUntil([] { return false; }, 300);  // the last replots
  return true;
}

namespace {

/// Ends the studio with `code` without hanging: the worker is told to stop, and when some task
/// cannot be stopped (work that polls no cancel), the process exits without waiting for it.
int finish(MainWindow& w, int code) {
  w.runner()->pause();
  w.worker()->cancel();
  if (!w.worker()->waitForIdle(5000)) {
    std::fprintf(stderr,
                 "fivebar-studio: a simulation still runs and cannot be stopped; exiting "
                 "without waiting for it\n");
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(code);
  }
  return code;
}

/// Whether the studio runs without a display (offscreen tests, CI): no dialogs then.
bool headless() {
  const QString p = QGuiApplication::platformName();
  return p == QLatin1String("offscreen") || p == QLatin1String("minimal");
}

/// A FILE of the command line, read through the core's reader before any window exists: a bad
/// one is refused (stderr, and a dialog when there is a display) and the studio exits 2.
bool checkFileArgument(const QString& path) {
  try {
    readParamsFile(path.toStdString());
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fivebar-studio: cannot open %s: %s\n", qPrintable(path), e.what());
    if (!headless())
      QMessageBox::critical(nullptr, QObject::tr("Cannot open %1").arg(QFileInfo(path).fileName()),
                            QString::fromUtf8(e.what()));
    return false;
  }
}

/// --lesson NAME|FILE [--step N]: the lesson (a built-in id, with or without its "NN-" prefix,
/// or a lesson file) and the 0-based step. False (and why on stderr) for a bad name, file or N.
bool resolveLesson(const QString& nameOrFile, const QString& stepText,
                   std::optional<lesson::Lesson>& lessonOut, int& stepOut) {
  try {
    if (const lesson::Lesson* l = LessonSession::findBuiltin(nameOrFile)) {
      lessonOut = *l;
    } else if (QFileInfo::exists(nameOrFile)) {
      lessonOut = lesson::readLessonFile(nameOrFile.toStdString());
    } else {
      QStringList ids;
      for (const lesson::Lesson& each : lesson::builtinLessons())
        ids << QString::fromStdString(each.id);
      std::fprintf(stderr,
                   "fivebar-studio: --lesson: no built-in lesson \"%s\" and no such file "
                   "(built-in: %s)\n",
                   qPrintable(nameOrFile), qPrintable(ids.join(", ")));
      return false;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fivebar-studio: --lesson: %s\n", e.what());
    return false;
  }
  const int n = static_cast<int>(lessonOut->steps.size());
  stepOut = 0;
  if (!stepText.isEmpty()) {
    bool ok = false;
    const int k = stepText.toInt(&ok);
    if (!ok || k < 1 || k > n) {
      std::fprintf(stderr,
                   "fivebar-studio: --step: expected a step in [1, %d] of lesson %s, got \"%s\"\n",
                   n, toPrintableText(lessonOut->id).c_str(),
                   toPrintableText(stepText.toStdString()).c_str());
      return false;
    }
    stepOut = k - 1;
  }
  return true;
}

QString indented(const QString& text) {
  QString out;
  for (const QString& line : text.split('\n')) out += QStringLiteral("  ") + line + '\n';
  return out;
}

}  // namespace

int runStudio(int argc, char** argv) {
  QApplication app(argc, argv);
  initStudioApplication();

  QCommandLineParser cli;
  cli.setApplicationDescription(
      "FIVEBAR Anti-Windup Studio: tune anti-windup control of the FIVEBAR parallel robot "
      "(Wobbe, Nguyen, Schumacher).");
  cli.addHelpOption();
  cli.addVersionOption();
  QCommandLineOption shot("screenshot",
                          "Render the main window after the first simulation into <png> and exit.",
                          "png");
  QCommandLineOption size("size", "Window size for --screenshot (default 1920x1080).", "WxH",
                          "1920x1080");
  QCommandLineOption realtimeAt(
      "realtime-at",
      "With --screenshot: run in real time (as fast as possible) up to simulated "
      "time <t> s, pause, then render.",
      "t");
  QCommandLineOption connectTo(
      "connect",
      QStringLiteral("Connect the link panel to a fivebar-controller at <host[:port]> "
                     "(default port %1).")
          .arg(link::kDefaultPort),
      "host[:port]");
  QCommandLineOption secretFile("secret-file",
                                "With --connect: the shared secret of the controller.", "file");
  QCommandLineOption controllerRun(
      "controller-run",
      "With --screenshot and --connect: upload the set, run it on the controller "
      "and render once the run has ended (its telemetry overlaid).");
  QCommandLineOption quitAfterLoad(
      "quit-after-load",
      "Start as usual (settings, this session's autosave, the orphaned autosaves), wait for the "
      "first simulation, print what was loaded and exit: a smoke test. Orphaned autosaves are "
      "listed on stdout and kept; problems with them go to stderr.");
  QCommandLineOption lessonOpt(
      "lesson", "Open a lesson: a built-in id (fivebar lesson list) or a lesson file.",
      "NAME|FILE");
  QCommandLineOption stepOpt("step", "With --lesson: open its step N (1-based).", "N");
  QCommandLineOption presentationOpt(
      "presentation",
      "Start in presentation mode (the lesson step's plots, or the workspace "
      "and the actuation, large; Escape leaves).");
  cli.addOption(lessonOpt);
  cli.addOption(stepOpt);
  cli.addOption(presentationOpt);
  cli.addOption(quitAfterLoad);
  cli.addOption(shot);
  cli.addOption(size);
  cli.addOption(realtimeAt);
  cli.addOption(connectTo);
  cli.addOption(secretFile);
  cli.addOption(controllerRun);
  cli.addPositionalArgument("FILE", "A parameter set to open (JSON).", "[FILE]");
  cli.process(app);
  const QStringList files = cli.positionalArguments();
  if (files.size() > 1) {
    std::fprintf(stderr, "fivebar-studio: at most one FILE, got %lld\n",
                 static_cast<long long>(files.size()));
    return 2;
  }

  std::optional<lesson::Lesson> lessonArg;
  int lessonStep = 0;
  if (cli.isSet(stepOpt) && !cli.isSet(lessonOpt)) {
    std::fprintf(stderr, "fivebar-studio: --step: expected --lesson too\n");
    return 2;
  }
  if (cli.isSet(lessonOpt) &&
      !resolveLesson(cli.value(lessonOpt), cli.value(stepOpt), lessonArg, lessonStep))
    return 2;
  // --lesson, --presentation: into the window once it is laid out.
  auto startTeaching = [&](MainWindow& w) -> bool {
    if (lessonArg) {
      QString err;
      if (!w.lesson()->open(*lessonArg, lessonStep, &err)) {
        std::fprintf(stderr, "fivebar-studio: --lesson: %s\n", qPrintable(err));
        return false;
      }
    }
    if (cli.isSet(presentationOpt)) {
      w.lesson()->syncPresentation();
      w.presentation()->enter();
      w.lesson()->syncPresentation();
    }
    return true;
  };

  // --connect: the link panel's fields, then Connect.
  auto connectLink = [&](MainWindow& w) -> bool {
    if (!cli.isSet(connectTo)) return true;
    const QString where = cli.value(connectTo);
    QString host = where;
    int port = link::kDefaultPort;
    const int colon = where.lastIndexOf(':');
    if (colon >= 0) {
      bool ok = false;
      port = where.mid(colon + 1).toInt(&ok);
      host = where.left(colon);
      if (!ok || port < 1 || port > 65535) {
        std::fprintf(stderr,
                     "fivebar-studio: --connect: expected a port in [1, 65535], got \"%s\"\n",
                     qPrintable(where.mid(colon + 1)));
        return false;
      }
    }
    LinkPanel* panel = w.linkPanel();
    w.showLinkPanel();
    panel->hostEdit()->setText(host);
    panel->portEdit()->setValue(port);
    if (cli.isSet(secretFile)) {
      const QString secretPath = cli.value(secretFile);
      std::string secret;
      try {  // the bounded reader: a FIFO or a device is refused, never waited on
        secret = readBoundedTextFile(secretPath.toStdString(), "secret file");
      } catch (const std::exception& e) {
        std::fprintf(stderr, "fivebar-studio: --secret-file: cannot read %s: %s\n",
                     qPrintable(secretPath), e.what());
        return false;
      }
      panel->setSecret(QByteArray(secret.data(), static_cast<qsizetype>(secret.size())),
                       secretPath);
    }
    if (!panel->connectNow()) {
      std::fprintf(stderr, "fivebar-studio: --connect: %s\n",
                   qPrintable(w.controllerLink()->lastError()));
      return false;
    }
    return true;
  };

  if (cli.isSet(shot)) {
    const QSize sz = parseSize(cli.value(size));
    if (!sz.isValid()) {
      std::fprintf(stderr, "fivebar-studio: --size expects WxH (e.g. 1920x1080), got \"%s\"\n",
                   qPrintable(cli.value(size)));
      return 2;
    }
    StudioOptions o;
    o.useSettings = false;
    o.autosave = false;
    o.offerRestore = false;
    o.confirmClose = false;
    o.initialSize = sz;  // the default layout built for this width
    MainWindow w(o);
    if (!files.isEmpty()) {
      QString err;
      if (!w.openFile(files.front(), &err)) {
        std::fprintf(stderr, "fivebar-studio: %s\n", qPrintable(err));
        return finish(w, 2);
      }
    }
    w.show();
    QString err;
    if (!startTeaching(w)) return finish(w, 2);
    w.resize(sz);        // the lesson pane must not have widened the window
    if (w.size() != sz)  // e.g. the layout's least size won: said, not hidden
      std::fprintf(stderr, "fivebar-studio: --size %dx%d: the window is %dx%d\n", sz.width(),
                   sz.height(), w.width(), w.height());
    if (!connectLink(w)) return finish(w, 2);
    if (cli.isSet(controllerRun)) {
      if (!cli.isSet(connectTo)) {
        std::fprintf(stderr, "fivebar-studio: --controller-run: expected --connect too\n");
        return finish(w, 2);
      }
      if (!runOnController(w, 60000, &err)) {
        std::fprintf(stderr, "fivebar-studio: --controller-run: %s\n", qPrintable(err));
        return finish(w, 1);
      }
    }
    if (cli.isSet(realtimeAt)) {
      bool ok = false;
      const double t = cli.value(realtimeAt).toDouble(&ok);
      if (!ok || !(t >= 0)) {
        std::fprintf(stderr, "fivebar-studio: --realtime-at expects a time in s, got \"%s\"\n",
                     qPrintable(cli.value(realtimeAt)));
        return finish(w, 2);
      }
      if (!renderRealtimeScreenshot(w, cli.value(shot), t, 60000, &err)) {
        std::fprintf(stderr, "fivebar-studio: screenshot failed: %s\n", qPrintable(err));
        return finish(w, 1);
      }
      std::printf("wrote %s (%dx%d, real time at t = %g s)\n", qPrintable(cli.value(shot)),
                  w.width(), w.height(), t);
      return 0;
    }
    if (!renderScreenshot(w, cli.value(shot), 60000, &err)) {
      std::fprintf(stderr, "fivebar-studio: screenshot failed: %s\n", qPrintable(err));
      return finish(w, 1);
    }
    std::printf("wrote %s (%dx%d)\n", qPrintable(cli.value(shot)), w.width(), w.height());
    return finish(w, 0);
  }

  if (!files.isEmpty() && !checkFileArgument(files.front())) return 2;

  if (cli.isSet(quitAfterLoad)) {
    StudioOptions o;
    o.confirmClose = false;
    o.chooseRestore = [](const std::vector<AutosaveOrphan>& orphans) {
      for (const AutosaveOrphan& orphan : orphans)
        std::printf("autosave offered: %s\n%s", qPrintable(orphanTitle(orphan)),
                    qPrintable(indented(orphanDetails(orphan))));
      std::fflush(stdout);
      return RestoreChoice{};  // all kept for a later start
    };
    o.notify = [](const QString& message) {
      std::fprintf(stderr, "fivebar-studio: %s\n", qPrintable(message));
    };
    MainWindow w(o);
    if (!files.isEmpty()) {
      QString err;
      if (!w.openFile(files.front(), &err)) {
        std::fprintf(stderr, "fivebar-studio: cannot open %s: %s\n", qPrintable(files.front()),
                     qPrintable(err));
        return finish(w, 2);
      }
    }
    w.show();
    if (!connectLink(w)) return finish(w, 2);
    const int timeoutMs = 60000;
    if (!waitUntil([&w] { return w.restoreOffered(); }, timeoutMs) ||
        !renderScreenshot(w, QString(), timeoutMs)) {
      std::fprintf(stderr, "fivebar-studio: no simulation result within %d ms\n", timeoutMs);
      return finish(w, 1);
    }
    std::printf("loaded %s: %s\n", files.isEmpty() ? "the last set" : qPrintable(files.front()),
                qPrintable(w.runMessage()));
    w.close();  // a clean exit: settings kept, this session's autosave removed
    return finish(w, 0);
  }

  MainWindow w;
  w.show();
  if (!files.isEmpty()) w.openFile(files.front());
  if (!startTeaching(w)) return finish(w, 2);
  if (!connectLink(w)) return finish(w, 2);
  return finish(w, app.exec());
}

}  // namespace fivebar::ui
