// The studio's link panel against a real fivebar-controller process over loopback: connect,
// upload with a diff and a confirmation and read back the same hash, watch the controller's
// run overlaid on the local simulation, record telemetry to CSV, see the controller killed and
// reconnect when it comes back, refuse a wrong secret, mark the fields of a refused upload.
#include <gtest/gtest.h>
#include <signal.h>
#include <QDir>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QProcess>
#include <QPushButton>
#include <QRegularExpression>
#include <QSpinBox>
#include <QTcpServer>
#include <QTcpSocket>
#include <QTemporaryDir>
#include <QTextStream>
#include <QThread>

#include <cmath>
#include <random>

#include "core/io/param_files.hpp"
#include "core/link/canonical_json.hpp"
#include "core/params/param_json.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/link/controller_link.h"
#include "ui/link/link_panel.h"
#include "ui/link/telemetry_overlay.h"
#include "ui/plots/comparison_plot.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui::test {
namespace {

using Status = ControllerLink::Status;

/// fivebar-controller as a child process; its port read from "listening on 127.0.0.1:PORT".
class Controller {
 public:
  explicit Controller(QStringList args = {}, int port = 0) { start(std::move(args), port); }
  ~Controller() { stop(); }

  void start(QStringList args, int port = 0) {
    proc_.setProgram(QStringLiteral(FIVEBAR_CONTROLLER));
    proc_.setArguments(QStringList{"--port", QString::number(port)} + args);
    proc_.setProcessChannelMode(QProcess::SeparateChannels);
    proc_.start();
    if (!proc_.waitForStarted(5000)) throw std::runtime_error("fivebar-controller did not start");
    QByteArray out;
    const bool ok = waitFor(
        [&] {
          out += proc_.readAllStandardOutput();
          return out.contains('\n') || proc_.state() == QProcess::NotRunning;
        },
        10000);
    const QRegularExpression re(QStringLiteral("listening on 127\\.0\\.0\\.1:(\\d+)"));
    const auto m = re.match(QString::fromUtf8(out));
    if (!ok || !m.hasMatch())
      throw std::runtime_error("fivebar-controller said: " + out.toStdString() +
                               proc_.readAllStandardError().toStdString());
    port_ = static_cast<quint16>(m.captured(1).toInt());
  }
  void kill() {
    proc_.kill();
    proc_.waitForFinished(5000);
  }
  void stop() {
    if (proc_.state() == QProcess::NotRunning) return;
    proc_.terminate();
    if (!proc_.waitForFinished(5000)) kill();
  }
  void signal(int sig) { ::kill(static_cast<pid_t>(proc_.processId()), sig); }
  quint16 port() const { return port_; }

 private:
  QProcess proc_;
  quint16 port_ = 0;
};

/// A studio window with its link panel aimed at `port`.
struct Studio {
  TestWindow w;
  LinkPanel* panel;
  ControllerLink* link;
  std::vector<JsonDifference> shownDiffs;
  int confirmations = 0;
  bool answer = true;
  explicit Studio(quint16 port) : panel(w->linkPanel()), link(w->controllerLink()) {
    panel->portEdit()->setValue(port);
    panel->setConfirmer([this](const std::vector<JsonDifference>& d, const QString&) {
      shownDiffs = d;
      ++confirmations;
      return answer;
    });
  }
  bool connected(int timeoutMs = 10000) {
    return waitFor(
        [this] {
          return link->status() == Status::Connected && !link->controllerParamsHash().empty();
        },
        timeoutMs);
  }
  /// Uploads the document's set through the panel; the outcome.
  std::optional<UploadResult> upload() {
    std::optional<UploadResult> result;
    auto c = QObject::connect(link, &ControllerLink::uploadFinished,
                              [&](const UploadResult& r) { result = r; });
    if (panel->uploadNow()) waitFor([&] { return result.has_value(); }, 10000);
    QObject::disconnect(c);
    return result;
  }
  bool state(link::ControllerState s, int timeoutMs = 5000) {
    return waitFor([&] { return link->controllerState() == s; }, timeoutMs);
  }
  /// Compares awcs and awca locally, connects, and makes the controller run the studio's set.
  bool readyWithTheStudiosSet() {
    w->setSelectedModes({"awcs", "awca"});
    if (!w.waitCurrent() || !panel->connectNow() || !connected()) return false;
    const auto up = upload();
    return up && up->ok;
  }
};

TEST(StudioLink, UploadShowsTheDiffAndReadsBackTheSameSetAndHash) {
  Controller c;
  Studio s(c.port());
  ASSERT_TRUE(s.w.waitCurrent());
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(s.connected()) << s.link->statusText().toStdString();
  EXPECT_TRUE(s.panel->linkLabel()->text().contains("connected"))
      << s.panel->linkLabel()->text().toStdString();
  EXPECT_TRUE(s.panel->controllerLabel()->text().contains("idle"));
  // The round trip is measured (a GET_STATE answered).
  ASSERT_TRUE(waitFor([&] { return std::isfinite(s.link->rttMs()); }, 3000));
  EXPECT_GT(s.link->rttMs(), 0.0);
  EXPECT_LT(s.link->rttMs(), 200.0);

  // The studio changes two fields: the diff names exactly those, against what the controller runs.
  ParamSet p = s.w->document()->params();
  const ParamSet before = *s.link->controllerParams();
  p.controller.D = 0.9;
  p.anti_windup.T1 = before.anti_windup.T1 * 1.5;
  s.w->document()->change(p, "test: D and T1");
  const auto diffs = s.panel->differences();
  std::vector<std::string> paths;
  for (const auto& d : diffs) paths.push_back(d.path);
  EXPECT_NE(std::find(paths.begin(), paths.end(), "controller.D"), paths.end());
  EXPECT_NE(std::find(paths.begin(), paths.end(), "anti_windup.T1"), paths.end());
  EXPECT_TRUE(s.panel->setLabel()->text().contains("differ"))
      << s.panel->setLabel()->text().toStdString();

  // Declined: nothing is sent.
  s.answer = false;
  EXPECT_FALSE(s.upload().has_value());
  EXPECT_EQ(s.link->controllerParamsHash(), link::parameterSetHash(toJson(before).dump()).value());

  // Confirmed: accepted, read back, the same hash as the studio's canonical set.
  s.answer = true;
  const auto r = s.upload();
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->ok) << r->message.toStdString();
  EXPECT_EQ(s.shownDiffs.size(), diffs.size());
  const std::string expected = link::parameterSetHash(toJson(p).dump()).value();
  EXPECT_EQ(r->hash, expected);
  EXPECT_EQ(s.link->controllerParamsHash(), expected);
  EXPECT_TRUE(s.link->controllerRuns(s.w->document()->params()));
  EXPECT_TRUE(s.panel->differences().empty());
  EXPECT_TRUE(s.panel->setLabel()->text().contains("the studio's set"))
      << s.panel->setLabel()->text().toStdString();
  EXPECT_TRUE(s.panel->logText().contains("read back identical"))
      << s.panel->logText().toStdString();
}

TEST(StudioLink, TheControllersRunIsOverlaidOnTheLocalSimulationAndRecorded) {
  Controller c;
  Studio s(c.port());
  ASSERT_TRUE(s.readyWithTheStudiosSet()) << s.panel->logText().toStdString();
  s.link->setDecimation(1);  // full rate
  ASSERT_TRUE(waitFor([&] { return s.link->decimationInForce() == 1; }, 3000));

  QTemporaryDir dir;
  const QString csv = dir.filePath("run.csv");
  ASSERT_TRUE(s.panel->recordTo(csv));
  ASSERT_TRUE(s.panel->commandButton(link::MessageType::kArm)->isEnabled());
  s.panel->commandButton(link::MessageType::kArm)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kArmed));
  s.panel->commandButton(link::MessageType::kStart)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kRunning));
  // While it runs, the plots get the rows as they come.
  ASSERT_TRUE(waitFor(
      [&] { return s.w->controllerLane() >= 0 && s.w->controllerRowsShown() > 100; }, 5000));
  TelemetryOverlay* ov = s.w->telemetryOverlay();
  ASSERT_TRUE(waitFor([&] { return ov->finished(); }, 20000)) << "the run did not end";
  EXPECT_EQ(s.link->controllerState(), link::ControllerState::kArmed);
  EXPECT_EQ(s.link->rowsLost(), 0u);
  ASSERT_TRUE(waitFor([&] { return s.w->controllerRowsShown() == ov->trace()->size(); }, 2000));

  // The controller ran the studio's set on the same model plant: its path is the local
  // simulation's (awca, the set's mode), up to the start-up of the hold.
  const auto study = s.w->currentStudy();
  const int awca = runIndex(*study, "awca");
  ASSERT_GE(awca, 0);
  const Trace& sim = *study->runs[static_cast<size_t>(awca)].trace;
  const Trace& ctl = *ov->trace();
  ASSERT_GT(ctl.size(), sim.size() / 2);
  double worst = 0;
  size_t compared = 0;
  for (const auto& row : ctl.rows) {
    const auto i = static_cast<size_t>(std::llround(row[kT] / 0.00025));
    if (i >= sim.size()) continue;
    worst = std::max(worst, std::hypot(row[kX] - sim.rows[i][kX], row[kY] - sim.rows[i][kY]));
    ++compared;
  }
  std::cout << "controller vs local simulation: " << compared
            << " rows, worst |x_ctl - x_sim| = " << worst * 1e6
            << " um; controller d_max = " << ov->metrics().d_max * 1e3 << " mm, simulation "
            << study->runs[static_cast<size_t>(awca)].metrics.d_max * 1e3 << " mm\n";
  EXPECT_GT(compared, 1000u);
  EXPECT_LT(worst, 1e-6);  // the same code on the same plant: measured 0
  EXPECT_NEAR(ov->metrics().d_max, study->runs[static_cast<size_t>(awca)].metrics.d_max, 1e-4);
  // The comparison plot has the controller's lane finished.
  EXPECT_TRUE(
      s.w->comparisonPlot()->scene().lanes.at(static_cast<size_t>(s.w->controllerLane())).finished);
  EXPECT_EQ(s.w->comparisonPlot()
                ->scene()
                .lanes.at(static_cast<size_t>(s.w->controllerLane()))
                .label.toStdString(),
            "controller");
  // ... and its bars: d_max (metric 0) as large as the simulation's awca, relative to the
  // reference.
  const double ctlBar = s.w->comparisonPlot()->barValue(s.w->controllerLane(), 0);
  const double simBar = s.w->comparisonPlot()->barValue(awca, 0);
  EXPECT_TRUE(std::isfinite(ctlBar));
  EXPECT_NEAR(ctlBar, simBar, 1e-3);

  // The recording: a complete CSV under its final name, the row sequence without a gap.
  const long rows = s.link->stopRecording();
  ASSERT_GT(rows, 1000);
  EXPECT_FALSE(QFile::exists(csv + ".part"));
  QFile f(csv);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly | QIODevice::Text));
  QTextStream in(&f);
  const QString header = in.readLine();
  EXPECT_TRUE(header.startsWith("row_seq,t,x_ref,y_ref")) << header.toStdString();
  long n = 0;
  qulonglong prev = 0;
  bool continuous = true;
  while (!in.atEnd()) {
    const QStringList cells = in.readLine().split(',');
    ASSERT_EQ(cells.size(), 23);  // row_seq, the 21 columns of link 1.0/1.1, sdot (1.2)
    const qulonglong seq = cells[0].toULongLong();
    if (n > 0 && seq != prev + 1) continuous = false;
    prev = seq;
    ++n;
  }
  EXPECT_EQ(n, rows);
  EXPECT_TRUE(continuous);
}

TEST(StudioLink, AGovernedRunBringsItsSdotAndItsTimeStartsWhenItMoves) {
  // severe at 2x with the governor: the controller prepares the run off its loop (rows with
  // sdot 0, the pose held), then runs it governed. The studio's rows carry the controller's
  // sdot (link 1.2), and the run's time axis starts with its first moving row.
  Controller c;
  Studio s(c.port());
  ParamSet p = s.w->document()->params();
  p.scenario.builtin = ScenarioKind::Severe;
  p.scenario.speed_factor = 2.0;
  p.governor.enabled = true;
  s.w->document()->change(p, "governed");
  ASSERT_TRUE(s.readyWithTheStudiosSet()) << s.panel->logText().toStdString();
  s.link->setDecimation(1);
  ASSERT_TRUE(waitFor([&] { return s.link->decimationInForce() == 1; }, 3000));
  s.panel->commandButton(link::MessageType::kArm)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kArmed));
  s.panel->commandButton(link::MessageType::kStart)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kRunning));
  TelemetryOverlay* ov = s.w->telemetryOverlay();
  ASSERT_TRUE(waitFor([&] { return ov->finished(); }, 20000)) << "the run did not end";
  EXPECT_EQ(s.link->controllerState(), link::ControllerState::kArmed);
  const Trace& ctl = *ov->trace();
  ASSERT_GT(ctl.size(), 1000u);
  double lo = 2, hi = -1;
  for (const auto& row : ctl.rows) {
    ASSERT_TRUE(std::isfinite(row[kSdot])) << "t = " << row[kT];
    lo = std::min(lo, row[kSdot]);
    hi = std::max(hi, row[kSdot]);
  }
  std::cout << "governed run in the studio: " << ctl.size() << " rows, sdot in [" << lo << ", "
            << hi << "]\n";
  EXPECT_GT(lo, 0.0) << "a row of the preparation was taken for the run";
  EXPECT_LT(lo, 0.8);
  EXPECT_LE(hi, 1.0);
  // The first row is within the run's first period of the scenario's time (after the approach,
  // if any), at the scenario's start: the cycles of the preparation did not shift the time.
  EXPECT_GE(ctl.rows.front()[kT], 0.0);
  EXPECT_LT(ctl.rows.front()[kT], 0.00025 + 1e-12);
  const Vec2 start = Trajectory::fromScenario(p.scenario).eval(0).x;
  EXPECT_NEAR(ctl.rows.front()[kXref], start.x(), 1e-6);
  EXPECT_NEAR(ctl.rows.front()[kYref], start.y(), 1e-6);
}

TEST(StudioLink, ARunStoppedBeforeItsEndIsDrawnButNotMeasured) {
  Controller c;
  Studio s(c.port());
  ASSERT_TRUE(s.readyWithTheStudiosSet()) << s.panel->logText().toStdString();
  s.panel->commandButton(link::MessageType::kArm)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kArmed));
  s.panel->commandButton(link::MessageType::kStart)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kRunning));
  TelemetryOverlay* ov = s.w->telemetryOverlay();
  ASSERT_TRUE(waitFor([&] { return ov->trace() && ov->trace()->size() > 200; }, 5000));
  s.panel->commandButton(link::MessageType::kStop)->click();
  ASSERT_TRUE(waitFor([&] { return ov->finished(); }, 5000));
  EXPECT_EQ(ov->incomplete().toStdString(), "stopped (commanded)");
  const int lane = s.w->controllerLane();
  ASSERT_GE(lane, 0);
  const PlotLane& pl = s.w->comparisonPlot()->scene().lanes.at(static_cast<size_t>(lane));
  EXPECT_TRUE(pl.finished);
  EXPECT_FALSE(pl.error.empty());
  EXPECT_TRUE(std::isnan(s.w->comparisonPlot()->barValue(lane, 0))) << "a partial run has no bars";
  EXPECT_TRUE(s.panel->logText().contains("stopped (commanded)"));
  // The local study is still on screen, with its runs.
  EXPECT_TRUE(
      std::isfinite(s.w->comparisonPlot()->barValue(runIndex(*s.w->currentStudy(), "awca"), 0)));
}

TEST(StudioLink, AKilledControllerIsShownAndTheStudioReconnectsWhenItComesBack) {
  auto c = std::make_unique<Controller>();
  const quint16 port = c->port();
  Studio s(port);
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(s.connected());
  c->kill();
  ASSERT_TRUE(waitFor([&] { return s.link->status() == Status::Lost; }, 2000))
      << s.link->statusText().toStdString();
  EXPECT_TRUE(s.panel->linkLabel()->text().contains("lost"))
      << s.panel->linkLabel()->text().toStdString();
  EXPECT_TRUE(s.link->reconnecting());
  // Still nobody there: it keeps trying, and says so.
  ASSERT_TRUE(waitFor([&] { return s.link->statusText().contains("attempt"); }, 3000));
  EXPECT_NE(s.link->status(), Status::Connected);
  // The controller comes back on the same port: the studio reconnects by itself.
  c = std::make_unique<Controller>(QStringList{}, port);
  ASSERT_TRUE(s.connected(10000)) << s.link->statusText().toStdString();
  EXPECT_EQ(s.link->sessions(), 2);
  EXPECT_TRUE(s.panel->linkLabel()->text().contains("connected"));
}

TEST(StudioLink, TheStudioProcessKilledLeavesTheControllerInItsSafeState) {
  // The real studio (a process) connects, uploads, arms and starts the controller; it is
  // killed while the robot moves. An observer session sees the controller hold the robot.
  Controller c;
  QProcess studio;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("QT_QPA_PLATFORM", "offscreen");
  studio.setProcessEnvironment(env);
  QTemporaryDir dir;
  // A slow scenario (speed factor 0.1: about 13 s) so that it is still running when killed.
  ParamSet slow;
  slow.scenario.speed_factor = 0.1;
  writeParamsFile(dir.filePath("slow.json").toStdString(), slow);
  studio.start(QStringLiteral(FIVEBAR_STUDIO),
               {"--screenshot", dir.filePath("shot.png"), "--size", "1280x800", "--connect",
                QStringLiteral("127.0.0.1:%1").arg(c.port()), "--controller-run",
                dir.filePath("slow.json")});
  ASSERT_TRUE(studio.waitForStarted(5000));
  ControllerLink observer;
  LinkSettings st;
  st.port = c.port();
  st.decimation = 0;
  st.clientName = "observer";
  ASSERT_TRUE(observer.connectTo(st));
  ASSERT_TRUE(
      waitFor([&] { return observer.controllerState() == link::ControllerState::kRunning; }, 30000))
      << "the studio did not start the run: " << studio.readAllStandardError().toStdString();
  ::kill(static_cast<pid_t>(studio.processId()), SIGKILL);
  QElapsedTimer clock;
  clock.start();
  ASSERT_TRUE(waitFor(
      [&] { return observer.controllerState() == link::ControllerState::kSafeHold; }, 3000));
  const qint64 ms = clock.elapsed();
  std::cout << "studio killed while running: safe_hold seen by an observer after " << ms << " ms ("
            << link::stateReasonName(*observer.controllerReason()) << ")\n";
  EXPECT_LE(ms, 500 + 200) << "within the watchdog time (500 ms)";
  studio.waitForFinished(5000);
}

TEST(StudioLink, ASilentControllerTripsTheStudiosWatchdog) {
  Controller c;
  Studio s(c.port());
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(s.connected());
  const int timeout = static_cast<int>(s.link->welcome()->watchdogTimeoutMs);
  c.signal(SIGSTOP);  // the process freezes: its socket stays open, nothing comes
  QElapsedTimer clock;
  clock.start();
  ASSERT_TRUE(waitFor([&] { return s.link->status() != Status::Connected; }, 5000));
  EXPECT_LT(clock.elapsed(), timeout + 1000);
  EXPECT_TRUE(s.link->lastError().contains("watchdog")) << s.link->lastError().toStdString();
  c.signal(SIGCONT);
  EXPECT_TRUE(s.connected(10000)) << s.link->statusText().toStdString();
}

TEST(StudioLink, AWrongSecretIsRefusedAndTheRightOneConnects) {
  QTemporaryDir dir;
  const QString secretPath = dir.filePath("secret");
  // 32 random-looking bytes, not UTF-8 (as `head -c 32 /dev/urandom` makes them).
  QByteArray secret;
  for (int i = 0; i < 32; ++i) secret.append(static_cast<char>((i * 73 + 0xa5) & 0xff));
  secret[5] = '\0';
  secret[6] = static_cast<char>(0xff);
  {
    QFile f(secretPath);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(secret);
  }
  Controller c({"--secret-file", secretPath});
  Studio s(c.port());
  // No secret: the controller asks for one; the studio says so and does not retry.
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(waitFor([&] { return s.link->status() == Status::Disconnected; }, 5000));
  EXPECT_TRUE(s.link->lastError().contains("requires a shared secret"))
      << s.link->lastError().toStdString();
  // A wrong one: refused (after the controller's 1 s delay), no retry loop.
  s.panel->secretEdit()->setText("wrong-secret-wrong-secret");
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(waitFor([&] { return s.link->status() == Status::Disconnected; }, 5000));
  EXPECT_TRUE(s.link->lastError().contains("refused the secret"))
      << s.link->lastError().toStdString();
  EXPECT_FALSE(s.link->reconnecting());
  // Too short: refused before anything is sent, naming the bound.
  s.panel->secretEdit()->setText("short");
  EXPECT_FALSE(s.panel->connectNow());
  EXPECT_TRUE(s.link->lastError().contains("at least 16 bytes"))
      << s.link->lastError().toStdString();
  // The right one, read from the controller's file byte for byte.
  s.panel->secretEdit()->clear();
  s.panel->setSecret(secret, secretPath);
  ASSERT_TRUE(s.panel->connectNow());
  EXPECT_TRUE(s.connected()) << s.link->statusText().toStdString();
}

TEST(StudioLink, AnUploadOutsideTheEnvelopeIsRefusedWithTheFieldMarked) {
  QTemporaryDir dir;
  const QString env = dir.filePath("envelope.json");
  {
    QFile f(env);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(R"({"fields": {"controller.D": {"min": 0.5, "max": 0.8}}})");
  }
  Controller c({"--envelope", env});
  Studio s(c.port());
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(s.connected());
  const std::string hash = s.link->controllerParamsHash();
  ParamSet p = s.w->document()->params();
  p.controller.D = 0.95;
  s.w->document()->change(p, "test: D outside the envelope");
  // The local study of the new set first: showing it clears the marks of earlier runs.
  ASSERT_TRUE(s.w.waitCurrent());
  const auto r = s.upload();
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->ok);
  ASSERT_FALSE(r->fields.isEmpty());
  EXPECT_EQ(r->fields.front(), "controller.D");
  EXPECT_TRUE(r->violations.front().contains("0.8")) << r->violations.front().toStdString();
  EXPECT_TRUE(s.w->paramPanel()->hasError("controller.D"));
  EXPECT_TRUE(s.panel->logText().contains("controller.D"));
  // The controller still runs its set.
  s.link->requestParams();
  waitFor([] { return false; }, 300);
  EXPECT_EQ(s.link->controllerParamsHash(), hash);
}

TEST(StudioLink, AFileScenarioIsInlinedBeforeTheUpload) {
  // The controller refuses a set naming scenario.file (it opens no path a client names): the
  // studio sends the file's scenario inline, and the controller then runs the studio's set.
  Controller c;
  Studio s(c.port());
  ParamSet p = s.w->document()->params();
  p.scenario.file = FIVEBAR_SOURCE_DIR "/resources/scenarios/arc-demo.json";
  s.w->document()->change(p, "test: a file scenario");
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(s.connected());
  const auto r = s.upload();
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->ok) << r->message.toStdString();
  ASSERT_NE(s.link->controllerParams(), nullptr);
  EXPECT_TRUE(s.link->controllerParams()->scenario.file.empty());
  EXPECT_EQ(s.link->controllerParams()->scenario.builtin, ScenarioKind::Custom);
  EXPECT_EQ(s.link->controllerParams()->scenario.segments.size(),
            readScenarioFile(p.scenario.file).segments.size());
  EXPECT_TRUE(s.link->controllerRuns(s.w->document()->params()))
      << "the document's set (with its file) is what the controller runs";
  EXPECT_TRUE(s.panel->setLabel()->text().contains("the studio's set"))
      << s.panel->setLabel()->text().toStdString();
}

TEST(StudioLink, AConnectionOverTheLimitIsShownWithTheControllersReason) {
  Controller c({"--max-sessions", "1"});
  Studio s(c.port());
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(s.connected());
  ControllerLink second;
  LinkSettings st;
  st.port = c.port();
  st.decimation = 0;
  ASSERT_TRUE(second.connectTo(st));
  ASSERT_TRUE(waitFor([&] { return second.lastError().contains("BUSY"); }, 5000))
      << second.statusText().toStdString();
  EXPECT_TRUE(second.lastError().contains("connection limit 1 reached"))
      << second.lastError().toStdString();
  EXPECT_NE(second.status(), Status::Connected);
  EXPECT_TRUE(second.reconnecting()) << "a place may free up: it tries again";
  // The first session is not disturbed; once it leaves, the second gets in.
  EXPECT_EQ(s.link->status(), Status::Connected);
  s.link->disconnectFrom();
  EXPECT_TRUE(waitFor([&] { return second.status() == Status::Connected; }, 8000))
      << second.statusText().toStdString();
}

TEST(StudioLink, AStalledGuiThreadDoesNotTripTheControllersWatchdog) {
  // The link runs on its own thread: heartbeats go on while the GUI thread is blocked for
  // three times the watchdog timeout, and the controller keeps running.
  Controller c;
  Studio s(c.port());
  EXPECT_NE(s.link->linkThread(), QThread::currentThread());
  ParamSet p = s.w->document()->params();
  p.scenario.speed_factor = 0.2;  // about 6.5 s: still running after the stall
  s.w->document()->change(p, "test: a slow run");
  ASSERT_TRUE(s.readyWithTheStudiosSet()) << s.panel->logText().toStdString();
  ASSERT_EQ(s.link->welcome()->watchdogTimeoutMs, 500u);
  std::vector<link::ControllerState> seen;
  QObject::connect(s.link, &ControllerLink::controllerStateChanged, [&] {
    if (s.link->controllerState()) seen.push_back(*s.link->controllerState());
  });
  s.panel->commandButton(link::MessageType::kArm)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kArmed));
  s.panel->commandButton(link::MessageType::kStart)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kRunning));
  const std::uint64_t rowsBefore = s.link->rowsReceived();

  QElapsedTimer stall;
  stall.start();
  QThread::msleep(1500);  // the GUI thread does nothing: no events, no timers
  std::cout << "GUI thread blocked for " << stall.elapsed() << " ms\n";

  // What happened meanwhile comes in order once the GUI thread runs again.
  waitFor([] { return false; }, 300);
  EXPECT_EQ(s.link->status(), Status::Connected) << s.link->statusText().toStdString();
  EXPECT_EQ(s.link->sessions(), 1) << "the link was never lost";
  EXPECT_EQ(s.link->controllerState(), link::ControllerState::kRunning);
  for (const auto st : seen) EXPECT_NE(st, link::ControllerState::kSafeHold);
  EXPECT_FALSE(s.panel->logText().contains("watchdog")) << s.panel->logText().toStdString();
  // Telemetry of the stall was received on the link's thread and delivered afterwards.
  EXPECT_GT(s.link->rowsReceived(), rowsBefore + 1000);  // 1.5 s at 1 kHz
  EXPECT_EQ(s.link->rowsLost(), 0u);
  s.panel->commandButton(link::MessageType::kStop)->click();
  ASSERT_TRUE(s.state(link::ControllerState::kArmed));
}

TEST(StudioLink, ASecondStudioIsAnObserverItsStartIsRefusedAndItsStopWorks) {
  Controller c;
  Studio first(c.port());
  ASSERT_TRUE(first.readyWithTheStudiosSet()) << first.panel->logText().toStdString();
  // The upload took control.
  ASSERT_TRUE(waitFor([&] { return first.link->role().inControl; }, 3000));
  EXPECT_EQ(first.panel->roleLabel()->text().toStdString(), "in control");
  EXPECT_EQ(first.panel->controlButton()->text().toStdString(), "Release control");
  const std::uint32_t holder = first.link->role().sessionId;
  EXPECT_GE(holder, 1u);
  first.panel->commandButton(link::MessageType::kArm)->click();
  ASSERT_TRUE(first.state(link::ControllerState::kArmed));

  Studio second(c.port());
  ASSERT_TRUE(second.panel->connectNow());
  ASSERT_TRUE(second.connected()) << second.link->statusText().toStdString();
  EXPECT_TRUE(second.link->role().supported);
  EXPECT_FALSE(second.link->role().inControl);
  EXPECT_TRUE(second.panel->roleLabel()->text().startsWith("observer"))
      << second.panel->roleLabel()->text().toStdString();
  EXPECT_EQ(second.panel->controlButton()->text().toStdString(), "Take control");

  // Its START is refused, saying who holds control; the controller stays armed.
  QString refused;
  QObject::connect(second.link, &ControllerLink::commandRefused,
                   [&](const QString& t) { refused = t; });
  ASSERT_TRUE(second.link->sendCommand(link::MessageType::kStart));
  ASSERT_TRUE(waitFor([&] { return !refused.isEmpty(); }, 3000));
  std::cout << "observer's START: " << refused.toStdString() << "\n";
  EXPECT_TRUE(refused.startsWith("START refused")) << refused.toStdString();
  EXPECT_TRUE(refused.contains(QStringLiteral("session %1").arg(holder))) << refused.toStdString();
  EXPECT_TRUE(second.panel->logText().contains(refused));
  EXPECT_EQ(second.panel->roleLabel()->text().toStdString(),
            QStringLiteral("observer — session %1 holds control").arg(holder).toStdString());
  waitFor([] { return false; }, 200);
  EXPECT_EQ(first.link->controllerState(), link::ControllerState::kArmed);
  // Its upload is refused too.
  std::optional<UploadResult> up = second.upload();
  ASSERT_TRUE(up.has_value());
  EXPECT_FALSE(up->ok);
  EXPECT_TRUE(up->message.contains("holds control")) << up->message.toStdString();

  // The first starts; the observer's STOP is an emergency action and works.
  first.panel->commandButton(link::MessageType::kStart)->click();
  ASSERT_TRUE(first.state(link::ControllerState::kRunning));
  ASSERT_TRUE(second.state(link::ControllerState::kRunning));
  ASSERT_TRUE(second.panel->commandButton(link::MessageType::kStop)->isEnabled());
  second.panel->commandButton(link::MessageType::kStop)->click();
  ASSERT_TRUE(first.state(link::ControllerState::kArmed));
  EXPECT_EQ(first.link->controllerReason(), link::StateReason::kCommanded);
  EXPECT_TRUE(first.link->role().inControl) << "an emergency STOP takes nothing away";

  // Once the first releases control, the second takes it.
  first.panel->commandButton(link::MessageType::kDisarm)->click();
  ASSERT_TRUE(first.state(link::ControllerState::kIdle));
  first.panel->controlButton()->click();
  ASSERT_TRUE(waitFor([&] { return !first.link->role().inControl; }, 3000));
  ASSERT_TRUE(waitFor([&] { return !second.link->role().held; }, 3000))
      << "the holder's release is announced to every session";
  second.panel->controlButton()->click();
  ASSERT_TRUE(waitFor([&] { return second.link->role().inControl; }, 3000));
  EXPECT_EQ(second.panel->roleLabel()->text().toStdString(), "in control");
  EXPECT_TRUE(waitFor(
      [&] {
        return first.panel->roleLabel()->text() ==
               QStringLiteral("observer — session %1 holds control")
                   .arg(second.link->role().sessionId);
      },
      3000))
      << first.panel->roleLabel()->text().toStdString();
}

}  // namespace
}  // namespace fivebar::ui::test

namespace fivebar::ui::test {
namespace {

/// A server that is not a fivebar-controller: it answers HELLO with what `reply` gives.
struct FakeServer {
  QTcpServer server;
  std::function<QByteArray()> reply;
  int connections = 0;
  explicit FakeServer(std::function<QByteArray()> r) : reply(std::move(r)) {
    server.listen(QHostAddress::LocalHost, 0);
    QObject::connect(&server, &QTcpServer::newConnection, [this] {
      while (QTcpSocket* s = server.nextPendingConnection()) {
        ++connections;
        QObject::connect(s, &QTcpSocket::readyRead, s, [this, s] {
          s->readAll();
          s->write(reply());
        });
      }
    });
  }
  quint16 port() const { return server.serverPort(); }
};

TEST(StudioLink, AServerSendingGarbageIsDroppedWithTheReasonAndTriedAgain) {
  std::mt19937 rng(7);
  FakeServer fake([&] {
    QByteArray junk(300, '\0');
    for (auto& b : junk) b = static_cast<char>(rng() & 0xff);
    return junk;
  });
  Studio s(fake.port());
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(waitFor([&] { return s.link->status() == Status::Lost; }, 5000))
      << s.link->statusText().toStdString();
  EXPECT_TRUE(s.link->lastError().contains("protocol error")) << s.link->lastError().toStdString();
  // It keeps trying (the server may be a controller restarting), never connected.
  ASSERT_TRUE(waitFor([&] { return fake.connections >= 2; }, 5000));
  EXPECT_NE(s.link->status(), Status::Connected);
  s.link->disconnectFrom();
  EXPECT_EQ(s.link->status(), Status::Disconnected);
}

TEST(StudioLink, AWelcomeOfAnotherProtocolVersionIsRefused) {
  FakeServer fake([] {
    link::Welcome w;
    w.protocolVersion = 2;
    w.serverName = "future-controller";
    w.robot.id = "x";
    w.sampleTime = 0.00025;
    w.traceColumns = {"t"};
    w.traceUnits = {"s"};
    w.paramsHash = std::string(64, '0');
    const link::Bytes b = link::encodeMessage(w, 0);
    return QByteArray(reinterpret_cast<const char*>(b.data()), static_cast<qsizetype>(b.size()));
  });
  Studio s(fake.port());
  ASSERT_TRUE(s.panel->connectNow());
  ASSERT_TRUE(waitFor([&] { return s.link->status() == Status::Disconnected; }, 5000))
      << s.link->statusText().toStdString();
  EXPECT_TRUE(s.link->lastError().contains("protocol version 2"))
      << s.link->lastError().toStdString();
  EXPECT_EQ(fake.connections, 1) << "a version refusal is final: no reconnection";
}

}  // namespace
}  // namespace fivebar::ui::test
