// fivebar-controller as a real process over loopback: upload and read-back, telemetry at full
// rate, the watchdog, malformed input, authentication and the parameter envelope.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/common/sha256.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/frame.hpp"
#include "core/link/telemetry_gap.hpp"
#include "core/params/param_json.hpp"
#include "core/sim/trace.hpp"
#include "tests/app/controller_process.hpp"
#include "tests/app/link_client.hpp"

namespace {

using namespace fivebar;
using fivebar::testing::ControllerProcess;
using fivebar::testing::LinkClient;

std::string tempFile(const std::string& name, const std::string& text) {
  const std::string path = std::string(FIVEBAR_BINARY_DIR) + "/controller_test_" + name;
  std::ofstream(path) << text;
  ::chmod(path.c_str(), 0600);
  return path;
}

/// Connects an observer (every session starts as one).
/// `minor`: HELLO's protocol_minor (1: a 1.1 client, 21 telemetry columns; 2: with `sdot`).
link::Welcome connect(LinkClient& c, std::uint16_t port, const std::string& name = "test",
                      std::uint32_t periodMs = 100, std::uint32_t timeoutMs = 500,
                      std::uint16_t minor = 1) {
  c.connect(port);
  auto r = c.handshake(name, {}, periodMs, timeoutMs, minor);
  if (!std::holds_alternative<link::Welcome>(r)) throw std::runtime_error("handshake refused");
  return std::get<link::Welcome>(r);
}

/// Connects and takes control (the session may upload, ARM, START).
link::Welcome connectController(LinkClient& c, std::uint16_t port, const std::string& name = "test",
                                std::uint32_t periodMs = 100, std::uint32_t timeoutMs = 500,
                                std::uint16_t minor = 1) {
  link::Welcome w = connect(c, port, name, periodMs, timeoutMs, minor);
  c.takeControl();
  return w;
}

link::State queryState(LinkClient& c) {
  const std::uint32_t seq = c.send(link::GetState{});
  while (true) {
    auto s = c.waitFor<link::State>(2000);
    if (!s) throw std::runtime_error("no STATE");
    if (s->requestSeq == seq) return *s;
  }
}

link::State command(LinkClient& c, const link::Message& m) {
  const std::uint32_t seq = c.send(m);
  while (true) {
    auto s = c.waitFor<link::State>(2000);
    if (!s) throw std::runtime_error("no STATE in answer to a command");
    if (s->requestSeq == seq) return *s;
  }
}

/// The index of a telemetry column by its WELCOME name (clients use names, link section 6.2).
std::size_t columnOf(const link::Welcome& w, const std::string& name) {
  const auto it = std::find(w.traceColumns.begin(), w.traceColumns.end(), name);
  return static_cast<std::size_t>(it - w.traceColumns.begin());
}

std::string setText(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = toJson(ParamSet{});
  edit(j);
  return j.dump(2);
}

TEST(Controller, UploadThenReadBackGivesTheSameSetAndHash) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient c;
  const link::Welcome w = connectController(c, proc.port());
  EXPECT_EQ(w.state, link::ControllerState::kIdle);
  EXPECT_EQ(w.protocolMinor, 1);
  EXPECT_EQ(w.sessionId, 1u);
  EXPECT_EQ(w.role, link::SessionRole::kObserver);
  EXPECT_EQ(w.maxSessions, 8u);
  EXPECT_EQ(w.sampleTime, 0.00025);
  const std::string sent = setText([](nlohmann::json& j) {
    j["anti_windup"]["mode"] = "awcs";
    j["anti_windup"]["T1"] = 0.008;
    j["controller"]["D"] = 0.9;
  });
  const std::string expectedHash = link::parameterSetHash(sent).value();
  ASSERT_NE(expectedHash, w.paramsHash);
  const std::uint32_t seq = c.send(link::SetParams{sent});
  auto acc = c.waitFor<link::ParamsAccepted>(3000);
  ASSERT_TRUE(acc) << (c.lastError() ? c.lastError()->text : "no answer");
  EXPECT_EQ(acc->requestSeq, seq);
  EXPECT_EQ(acc->hash, expectedHash);
  c.send(link::GetParams{});
  auto back = c.waitFor<link::Params>(3000);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->hash, expectedHash);
  EXPECT_EQ(sha256Hex(back->json), back->hash);
  EXPECT_EQ(back->json, link::canonicalJson(sent).value());
  EXPECT_EQ(nlohmann::json::parse(back->json), nlohmann::json::parse(sent));
  // The set drives the controller: arming works with it.
  EXPECT_EQ(command(c, link::Arm{}).state, link::ControllerState::kArmed);
}

TEST(Controller, UploadOutsideTheEnvelopeIsRefusedWithTheField) {
  const std::string env =
      tempFile("envelope.json", R"({"fields": {"controller.D": {"min": 0.5, "max": 0.8}},
                                                        "modes": ["awca", "awcs"]})");
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--envelope", env});
  LinkClient c;
  const link::Welcome w = connectController(c, proc.port());
  c.send(link::SetParams{setText([](nlohmann::json& j) {
    j["controller"]["D"] = 0.95;
    j["anti_windup"]["mode"] = "clamping";
  })});
  auto rej = c.waitFor<link::ParamsRejected>(3000);
  ASSERT_TRUE(rej);
  ASSERT_EQ(rej->violations.size(), 2u);
  EXPECT_EQ(rej->violations[0].field, "controller.D");
  EXPECT_EQ(rej->violations[0].bound, "[0.5, 0.8]");
  EXPECT_EQ(rej->violations[0].value, "0.95");
  EXPECT_EQ(rej->violations[1].field, "anti_windup.mode");
  // An engine violation is named too, and a built-in bound (robot.tau_max <= 20) still holds.
  c.send(link::SetParams{setText([](nlohmann::json& j) { j["anti_windup"]["T2"] = -1.0; })});
  rej = c.waitFor<link::ParamsRejected>(3000);
  ASSERT_TRUE(rej);
  EXPECT_EQ(rej->violations.at(0).field, "anti_windup.T2");
  // The active set is unchanged.
  c.send(link::GetParams{});
  auto back = c.waitFor<link::Params>(3000);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->hash, w.paramsHash);
}

TEST(Controller, BuiltInEnvelopeRefusesTorqueLimit) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient c;
  connectController(c, proc.port());
  c.send(link::SetParams{setText([](nlohmann::json& j) { j["robot"]["tau_max"] = {20.0, 35.0}; })});
  auto rej = c.waitFor<link::ParamsRejected>(3000);
  ASSERT_TRUE(rej);
  ASSERT_EQ(rej->violations.size(), 1u);
  EXPECT_EQ(rej->violations[0].field, "robot.tau_max[1]");
}

TEST(Controller, TelemetryAtFullRateForTenSecondsIsContinuous) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--report-jitter", "10"});
  LinkClient c;
  connectController(c, proc.port());
  command(c, link::Arm{});
  command(c, link::Start{});
  const std::uint32_t seq = c.send(link::Subscribe{1, 0});
  auto sub = c.waitFor<link::Subscribed>(2000);
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->requestSeq, seq);
  EXPECT_EQ(sub->decimation, 1);
  EXPECT_EQ(sub->columnCount, 21);
  std::uint64_t expected = 0, rows = 0, gaps = 0;
  double lastT = -1;
  bool tOk = true;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    auto m = c.nextMessage(500);
    ASSERT_TRUE(m || !c.closed());
    if (!m) continue;
    auto* t = std::get_if<link::Telemetry>(&*m);
    if (!t) continue;
    if (t->firstRowSeq != expected) ++gaps;
    expected = t->firstRowSeq + t->rowCount;
    rows += t->rowCount;
    for (std::size_t i = 0; i < t->rowCount; ++i) {
      const double tt = t->row(i)[0];
      if (lastT >= 0 && std::abs(tt - lastT - 0.00025) > 1e-9) tOk = false;
      lastT = tt;
    }
  }
  EXPECT_EQ(gaps, 0u);
  EXPECT_TRUE(tOk) << "the t column does not advance by Ts from row to row";
  EXPECT_GT(rows, 38000u);  // 10 s at 4 kHz, minus start-up and the last pending frame
  EXPECT_LT(rows, 41000u);
  const std::string jitter = proc.readLine(5000);
  std::printf("%s\n", jitter.c_str());
  EXPECT_EQ(jitter.rfind("jitter: 40000 periods at 4000 Hz: median ", 0), 0u) << jitter;
}

TEST(Controller, SilentClientLeadsToSafeHold) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient a, b;
  connectController(a, proc.port(), "commander", 50, 300);
  connect(b, proc.port(), "observer");
  EXPECT_EQ(command(a, link::Arm{}).state, link::ControllerState::kArmed);
  EXPECT_EQ(queryState(b).state, link::ControllerState::kArmed);
  a.setSilent(true);
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // watchdog 300 ms + margin
  const link::State s = queryState(b);
  EXPECT_EQ(s.state, link::ControllerState::kSafeHold);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000));
  EXPECT_TRUE(a.waitClosed(2000));
  ASSERT_TRUE(a.lastError());
  EXPECT_EQ(a.lastError()->code, link::ErrorCode::kWatchdogTimeout);
  // Only DISARM leaves safe_hold (from any session: the lost one's control was released).
  b.send(link::Arm{});
  EXPECT_FALSE(b.waitFor<link::State>(300));  // refused: ERROR, no STATE
  EXPECT_EQ(command(b, link::Disarm{}).state, link::ControllerState::kIdle);
}

TEST(Controller, KilledClientLeadsToSafeHold) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient b;
  connect(b, proc.port(), "observer");
  {
    LinkClient a;
    connectController(a, proc.port(), "commander");
    command(a, link::Arm{});
    EXPECT_EQ(command(a, link::Start{}).state, link::ControllerState::kRunning);
  }  // the connection closes without BYE
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const link::State s = queryState(b);
  EXPECT_EQ(s.state, link::ControllerState::kSafeHold);
}

TEST(Controller, MalformedFramesCloseOrErrorAndOthersAreStillServed) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient good;
  connect(good, proc.port(), "good");
  // Garbage before HELLO: fatal error and disconnect.
  {
    LinkClient bad;
    bad.connect(proc.port());
    bad.sendRaw(link::Bytes{'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P', '/', '1', '.', '1',
                            '\r', '\n'});
    EXPECT_TRUE(bad.waitClosed(2000));
    ASSERT_TRUE(bad.lastError());
    EXPECT_TRUE(bad.lastError()->fatal);
    EXPECT_EQ(bad.lastError()->code, link::ErrorCode::kBadMagic);
  }
  // After WELCOME: a bad CRC, then an oversized frame: non-fatal errors.
  {
    LinkClient bad;
    connect(bad, proc.port(), "bad");
    link::Bytes f = link::encodeFrame(link::MessageType::kGetState, bad.nextSequence(), {});
    f[16] ^= 0xFF;
    bad.sendRaw(f);
    auto e = bad.waitFor<link::ErrorMessage>(2000);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, link::ErrorCode::kBadChecksum);
    EXPECT_FALSE(e->fatal);
    // A valid frame ends the resynchronisation (failing candidates are skipped silently there).
    EXPECT_EQ(queryState(bad).state, link::ControllerState::kIdle);
    link::Bytes big = link::encodeFrame(link::MessageType::kSetParams, bad.nextSequence(), {});
    const std::uint32_t len = 2u << 20;
    for (int i = 0; i < 4; ++i) big[12 + i] = static_cast<std::uint8_t>(len >> (8 * i));
    bad.sendRaw(big);
    e = bad.waitFor<link::ErrorMessage>(2000);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, link::ErrorCode::kFrameTooLarge);
    EXPECT_EQ(queryState(bad).state, link::ControllerState::kIdle);
    // Unknown type, bad payload: reported with the frame's sequence.
    const std::uint32_t s1 = bad.nextSequence();
    bad.sendRaw(link::encodeFrame(std::uint8_t{0x7E}, s1, {}));
    e = bad.waitFor<link::ErrorMessage>(2000);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, link::ErrorCode::kUnknownType);
    EXPECT_EQ(e->requestSeq, s1);
    const link::Bytes junk{1, 2, 3};
    bad.sendRaw(link::encodeFrame(link::MessageType::kGetState, bad.nextSequence(), junk));
    e = bad.waitFor<link::ErrorMessage>(2000);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, link::ErrorCode::kBadPayload);
    // The fifth error within 10 s closes the connection.
    bad.sendRaw(link::encodeFrame(link::MessageType::kGetState, bad.nextSequence(), junk));
    EXPECT_TRUE(bad.waitClosed(2000));
    ASSERT_TRUE(bad.lastError());
    EXPECT_EQ(bad.lastError()->code, link::ErrorCode::kTooManyErrors);
  }
  // Random bytes after WELCOME, then a truncated frame and a hang-up.
  {
    LinkClient bad;
    connect(bad, proc.port(), "random");
    std::mt19937 rng(12345);
    link::Bytes noise(200000);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    bad.sendRaw(noise);
    link::Bytes half =
        link::encodeFrame(link::MessageType::kSetParams, 99, link::asBytes(std::string(1000, ' ')));
    half.resize(500);
    bad.sendRaw(half);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  // Several clients; the good one is still served and the controller runs.
  EXPECT_TRUE(proc.alive());
  EXPECT_EQ(queryState(good).state, link::ControllerState::kIdle);
  LinkClient late;
  EXPECT_NO_THROW(connect(late, proc.port(), "late"));
  EXPECT_EQ(queryState(late).state, link::ControllerState::kIdle);
}

TEST(Controller, SharedSecretIsCheckedByChallengeResponse) {
  const std::string secret = "0123456789abcdef0123456789abcdef";
  const std::string file = tempFile("secret", secret);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--secret-file", file});
  {
    LinkClient c;
    c.connect(proc.port());
    auto r = c.handshake("right", secret);
    ASSERT_TRUE(std::holds_alternative<link::Welcome>(r));
    EXPECT_TRUE(std::get<link::Welcome>(r).serverProof.has_value());
    EXPECT_EQ(queryState(c).state, link::ControllerState::kIdle);
  }
  {
    LinkClient c;
    c.connect(proc.port());
    const auto t0 = std::chrono::steady_clock::now();
    auto r = c.handshake("wrong", "fedcba9876543210fedcba9876543210");
    const auto answeredAfter = std::chrono::steady_clock::now() - t0;
    ASSERT_TRUE(std::holds_alternative<link::ErrorMessage>(r));
    EXPECT_EQ(std::get<link::ErrorMessage>(r).code, link::ErrorCode::kAuthFailed);
    // Spec 6.3 and 15: a failed authentication is answered after at least 1 s.
    EXPECT_GE(answeredAfter, std::chrono::milliseconds(1000));
    EXPECT_LT(answeredAfter, std::chrono::milliseconds(2500));
    EXPECT_TRUE(c.waitClosed(2000));
  }
}

TEST(Controller, ObserversAreRefusedCommandsButMayStopTheRobot) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient ctl, obs;
  connectController(ctl, proc.port(), "studio");
  connect(obs, proc.port(), "observer");
  const std::uint32_t start = obs.send(link::Start{});
  auto e = obs.waitFor<link::ErrorMessage>(2000);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, link::ErrorCode::kCommandRefused);
  EXPECT_EQ(e->requestSeq, start);
  EXPECT_EQ(e->text, "START refused: this session is an observer (send CONTROL to take control)");
  auto taken = obs.control(link::ControlAction::kTake);
  ASSERT_TRUE(std::holds_alternative<link::ErrorMessage>(taken));
  EXPECT_EQ(std::get<link::ErrorMessage>(taken).text,
            "CONTROL refused: session 1 (studio) holds control");
  // The controlling session runs the robot; the observer's emergency STOP stops it.
  command(ctl, link::Arm{});
  EXPECT_EQ(command(ctl, link::Start{}).state, link::ControllerState::kRunning);
  const link::State stopped = command(obs, link::Stop{});
  EXPECT_EQ(stopped.state, link::ControllerState::kArmed);
  EXPECT_EQ(stopped.previous, link::ControllerState::kRunning);
  EXPECT_EQ(command(obs, link::Disarm{}).state, link::ControllerState::kIdle);
  // Released, control passes to the other session, which is told so.
  auto released = ctl.control(link::ControlAction::kRelease);
  ASSERT_TRUE(std::holds_alternative<link::ControlState>(released));
  EXPECT_FALSE(std::get<link::ControlState>(released).held);
  auto mine = obs.control(link::ControlAction::kTake);
  ASSERT_TRUE(std::holds_alternative<link::ControlState>(mine));
  EXPECT_EQ(std::get<link::ControlState>(mine).role, link::SessionRole::kController);
  auto told = ctl.waitFor<link::ControlState>(2000);
  ASSERT_TRUE(told);
  EXPECT_EQ(told->requestSeq, link::kNoRequest);
  EXPECT_EQ(told->holderSessionId, 2u);
}

TEST(Controller, ConnectionLimitIsAnsweredBusy) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--max-sessions", "2"});
  LinkClient a, b, c;
  EXPECT_EQ(connect(a, proc.port(), "a").maxSessions, 2u);
  connect(b, proc.port(), "b");
  c.connect(proc.port());
  auto r = c.handshake("c");
  ASSERT_TRUE(std::holds_alternative<link::ErrorMessage>(r));
  EXPECT_EQ(std::get<link::ErrorMessage>(r).code, link::ErrorCode::kBusy);
  EXPECT_TRUE(std::get<link::ErrorMessage>(r).fatal);
  EXPECT_EQ(std::get<link::ErrorMessage>(r).text, "connection limit 2 reached");
  EXPECT_TRUE(c.waitClosed(2000));
  EXPECT_EQ(queryState(a).state, link::ControllerState::kIdle);
  // A freed place can be taken again.
  b.send(link::Bye{});
  b.close();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  LinkClient d;
  EXPECT_NO_THROW(connect(d, proc.port(), "d"));
}

TEST(Controller, InvalidUtf8IsAnsweredAndTheControllerLives) {
  const std::string secret = "0123456789abcdef0123456789abcdef";
  const std::string file = tempFile("secret_utf8", secret);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--secret-file", file});
  {
    LinkClient bad;
    bad.connect(proc.port());
    bad.sendRaw(link::encodeFrame(link::MessageType::kHello, 0, link::Bytes{0xFF}));
    EXPECT_TRUE(bad.waitClosed(2000));
    ASSERT_TRUE(bad.lastError());
    EXPECT_EQ(bad.lastError()->code, link::ErrorCode::kBadPayload);
  }
  EXPECT_TRUE(proc.alive());
  LinkClient c;
  c.connect(proc.port());
  ASSERT_TRUE(std::holds_alternative<link::Welcome>(c.handshake("after", secret)));
  c.takeControl();
  c.sendRaw(link::encodeFrame(link::MessageType::kSetParams, c.nextSequence(),
                              link::asBytes(std::string("{\"format\":\"\xff\"}"))));
  auto e = c.waitFor<link::ErrorMessage>(2000);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, link::ErrorCode::kBadPayload);
  c.send(
      link::SetParams{setText([](nlohmann::json& j) { j["scenario"]["file"] = "/etc/passwd"; })});
  auto rej = c.waitFor<link::ParamsRejected>(3000);
  ASSERT_TRUE(rej);
  ASSERT_EQ(rej->violations.size(), 1u);
  EXPECT_EQ(rej->violations[0].field, "scenario.file");
  EXPECT_TRUE(proc.alive());
  EXPECT_EQ(queryState(c).state, link::ControllerState::kIdle);
}

TEST(Controller, SlowUploadIsJudgedOffTheNetworkThreadWithinItsBudget) {
  // 15000 short lines back and forth: a scenario whose validation took tens of seconds on the
  // network thread before (it was quadratic), and blocked every session meanwhile. The set is
  // built before the sessions open: on a loaded machine building it took the test's client over
  // a second, without heartbeats, and the controller rightly dropped it (watchdog 500 ms).
  nlohmann::json set = toJson(ParamSet{});
  nlohmann::json segments = nlohmann::json::array();
  for (int i = 0; i < 15000; ++i) {
    segments.push_back(
        {{"type", "line"}, {"to", {i % 2 == 0 ? 0.12 : 0.10, 0.25}}, {"duration", 0.01}});
  }
  set["scenario"] = {{"builtin", "custom"}, {"start", {0.10, 0.25}}, {"segments", segments}};
  const std::string sent = set.dump();  // compact: 15000 segments fit one frame
  ASSERT_LT(sent.size(), link::kMaxPayloadSize);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient ctl, obs;
  connectController(ctl, proc.port(), "uploader");
  connect(obs, proc.port(), "observer");
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t seq = ctl.send(link::SetParams{sent});
  // Meanwhile the observer is served at once, again and again, and the uploader (heartbeating
  // while it waits) gets its verdict within the budget (2 s) and a margin; a validation over
  // the budget is refused naming it.
  std::chrono::steady_clock::duration worst{};
  std::optional<link::Message> verdict;
  int queries = 0;
  while (!verdict && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(4)) {
    const auto q = std::chrono::steady_clock::now();
    EXPECT_EQ(queryState(obs).state, link::ControllerState::kIdle);
    worst = std::max(worst, std::chrono::steady_clock::now() - q);
    ++queries;
    for (auto m = ctl.nextMessage(50); m && !verdict; m = ctl.nextMessage(0)) {
      if (std::holds_alternative<link::ParamsAccepted>(*m) ||
          std::holds_alternative<link::ParamsRejected>(*m)) {
        verdict = m;
      }
    }
  }
  EXPECT_GT(queries, 5);
  EXPECT_LT(worst,
            std::chrono::milliseconds(150));  // it was 190 ms with the parse on the network thread
  std::printf(
      "observer: %d GET_STATE during the validation, slowest answer %.1f ms; verdict after "
      "%.0f ms\n",
      queries, std::chrono::duration<double, std::milli>(worst).count(),
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  ASSERT_TRUE(verdict) << "no verdict within 4 s";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(3000));
  if (const auto* rej = std::get_if<link::ParamsRejected>(&*verdict)) {
    EXPECT_EQ(rej->requestSeq, seq);
    ASSERT_FALSE(rej->violations.empty());
    if (rej->violations[0].bound.find("validation within") != std::string::npos) {
      EXPECT_EQ(rej->violations[0].bound,
                "validation within 2000 ms (the controller's upload budget)");
    }
  }
  EXPECT_EQ(queryState(ctl).state, link::ControllerState::kIdle);
  EXPECT_TRUE(proc.alive());
  // SIGTERM stops the process promptly even with a validation still running on a worker.
  ctl.send(link::SetParams{sent});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto k = std::chrono::steady_clock::now();
  EXPECT_NE(proc.terminate(3000), -1) << "SIGTERM did not stop the controller within 3 s";
  EXPECT_LT(std::chrono::steady_clock::now() - k, std::chrono::milliseconds(3000));
}

TEST(Controller, GovernedRunKeepsTheFeedForwardInTheBox) {
  // severe at 2x asks 3.2 u_max of its dominant axis; with the governor (lookahead, reserve
  // 0.2) the controller's reference keeps xddot_ref within 0.8 u_max = 20 m/s^2 (to the
  // profile's grid: 2 % slack), completes, and ends at the scenario's end point.
  // A 1.2 client: the telemetry carries sdot, the governor's path speed.
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient c;
  const link::Welcome w = connectController(c, proc.port(), "test", 100, 500, 2);
  EXPECT_EQ(w.protocolMinor, 2);
  const std::size_t sdotColumn = columnOf(w, "sdot");
  ASSERT_EQ(sdotColumn, 21u) << "sdot is the trailing column";
  const std::string sent = setText([](nlohmann::json& j) {
    j["scenario"]["builtin"] = "severe";
    j["scenario"]["speed_factor"] = 2.0;
    j["governor"] = {{"enabled", true}};
  });
  c.send(link::SetParams{sent});
  ASSERT_TRUE(c.waitFor<link::ParamsAccepted>(3000))
      << (c.lastError() ? c.lastError()->text : "no answer");
  command(c, link::Arm{});
  c.send(link::Subscribe{1, 0});
  const auto sub = c.waitFor<link::Subscribed>(2000);
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->columnCount, 22);
  const std::uint64_t startCycle = command(c, link::Start{}).cycle;
  double peak = 0, lastX = 0, lastY = 0, sdotMin = 2, sdotMax = -1, lastSdot = 0;
  std::uint64_t rows = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(2500);
  while (std::chrono::steady_clock::now() < until) {
    auto m = c.nextMessage(200);
    if (!m) continue;
    auto* t = std::get_if<link::Telemetry>(&*m);
    if (!t) continue;
    ASSERT_EQ(t->columnCount, 22);
    for (std::size_t i = 0; i < t->rowCount; ++i) {
      const auto r = t->row(i);
      peak = std::max({peak, std::abs(r[kAxRef]), std::abs(r[kAyRef])});
      lastX = r[kXref];
      lastY = r[kYref];
      lastSdot = r[sdotColumn];
      // The run's rows, once it moves (sdot 0: the run is being prepared, the pose held).
      if (std::llround(r[kT] / 0.00025) >= static_cast<long long>(startCycle) && lastSdot > 0) {
        sdotMin = std::min(sdotMin, lastSdot);
        sdotMax = std::max(sdotMax, lastSdot);
      }
      ++rows;
    }
  }
  EXPECT_GT(rows, 5000u);
  EXPECT_GT(peak, 10.0) << "the run did not move";
  EXPECT_LE(peak, 20.0 * 1.02);
  EXPECT_NEAR(lastX, 0.15, 1e-9);
  EXPECT_NEAR(lastY, 0.40, 1e-9);
  EXPECT_EQ(queryState(c).state, link::ControllerState::kArmed) << "the run did not complete";
  // The governor slowed the run down (2x asks 3.2 u_max: sdot well below 1), within [sdot_min, 1];
  // after the run (armed, holding the end point) sdot is 1 again.
  EXPECT_LT(sdotMin, 0.8);
  EXPECT_GE(sdotMin, ParamSet{}.governor.sdot_min);
  EXPECT_LE(sdotMax, 1.0);
  EXPECT_EQ(lastSdot, 1.0);
}

/// A custom scenario of `lines` lines between two points at peak acceleration `accel`
/// (u_max is 25 m/s^2 by default: above it, the governor slows the motions down).
void longScenario(nlohmann::json& j, int lines, double accel) {
  j["scenario"]["builtin"] = "custom";
  j["scenario"]["start"] = {0.10, 0.30};
  nlohmann::json segs = nlohmann::json::array();
  for (int i = 0; i < lines; ++i) {
    segs.push_back(
        {{"type", "line"},
         {"to", i % 2 == 0 ? std::vector<double>{0.15, 0.40} : std::vector<double>{0.10, 0.30}},
         {"peak_accel", accel}});
  }
  j["scenario"]["segments"] = segs;
  j["governor"] = {{"enabled", true}};
}

/// The number after `key` in a line ("... key 12.5 ..."), NaN if absent.
double numberAfter(const std::string& line, const std::string& key) {
  const std::size_t at = line.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(line.c_str() + at + key.size(), nullptr);
}

/// Calls f with every telemetry row that comes within `ms` milliseconds.
void forEachRow(LinkClient& c, int ms, const std::function<void(std::span<const double>)>& f) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < until) {
    auto m = c.nextMessage(200);
    if (!m) continue;
    if (auto* t = std::get_if<link::Telemetry>(&*m)) {
      for (std::size_t i = 0; i < t->rowCount; ++i) f(t->row(i));
    }
  }
}

/// Connects as a 1.2 client, uploads longScenario(40 lines at 60 m/s^2) governed, ARMs and
/// subscribes to every cycle. Returns the sdot column (throws on a refusal).
std::size_t armWithALongGovernedRun(LinkClient& c, std::uint16_t port) {
  const link::Welcome w = connectController(c, port, "test", 100, 500, 2);
  c.send(link::SetParams{setText([](nlohmann::json& j) { longScenario(j, 40, 60.0); })});
  if (!c.waitFor<link::ParamsAccepted>(5000))
    throw std::runtime_error(c.lastError() ? c.lastError()->text : "no answer to SET_PARAMS");
  command(c, link::Arm{});
  c.send(link::Subscribe{1, 0});
  if (!c.waitFor<link::Subscribed>(2000)) throw std::runtime_error("no SUBSCRIBED");
  return columnOf(w, "sdot");
}

TEST(Controller, AGovernedStartBuildsItsProfileOffTheLoop) {
  // A long overloaded scenario (40 lines at 2.4 u_max: 4.5 s of path): its lookahead
  // profile takes tens of milliseconds, a hundred periods and more. START is answered at
  // once; the run is "preparing" (state running, sdot 0, the pose held) until the preparation
  // thread hands the governor over; no cycle of the loop computes it: the longest cycle's CPU
  // time stays far below the period.
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--report-jitter", "3"});
  LinkClient c;
  const std::size_t sdotColumn = armWithALongGovernedRun(c, proc.port());  // the jitter window
  ASSERT_EQ(sdotColumn, 21u);                                              // starts here
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto asked = std::chrono::steady_clock::now();
  const link::State started = command(c, link::Start{});
  EXPECT_EQ(started.state, link::ControllerState::kRunning);
  EXPECT_LT(std::chrono::steady_clock::now() - asked, std::chrono::milliseconds(500));
  std::uint64_t preparing = 0, moving = 0;
  double sdotMin = 2, x0 = std::nan(""), y0 = std::nan(""), held = 0;
  forEachRow(c, 1500, [&](std::span<const double> r) {
    if (std::llround(r[kT] / 0.00025) < static_cast<long long>(started.cycle)) return;
    if (r[sdotColumn] == 0) {
      // Preparing: the reference holds the pose of START.
      if (preparing++ == 0) {
        x0 = r[kXref];
        y0 = r[kYref];
      }
      held = std::max(held, std::hypot(r[kXref] - x0, r[kYref] - y0));
    } else {
      ++moving;
      sdotMin = std::min(sdotMin, r[sdotColumn]);
    }
  });
  std::printf("preparing for %llu cycles (%.1f ms), then %llu cycles of motion, sdot >= %.3f\n",
              static_cast<unsigned long long>(preparing), static_cast<double>(preparing) * 0.25,
              static_cast<unsigned long long>(moving), sdotMin);
  EXPECT_GT(preparing, 0u) << "the preparation took no cycle: the test does not test it";
  EXPECT_EQ(held, 0.0) << "the reference moved while the run was being prepared";
  EXPECT_GT(moving, 1000u) << "the prepared run did not start";
  EXPECT_LT(sdotMin, 1.0);
  EXPECT_EQ(queryState(c).state, link::ControllerState::kRunning);
  EXPECT_EQ(command(c, link::Stop{}).state, link::ControllerState::kArmed);
  const std::string jitter = proc.readLine(5000);
  std::printf("%s\n", jitter.c_str());
  const double longest = numberAfter(jitter, "longest cycle ");
  ASSERT_TRUE(std::isfinite(longest)) << jitter;
  // The period is 250 us; the profile alone takes over 10 ms of CPU.
  EXPECT_LT(longest, 1000.0) << jitter;
  EXPECT_GT(static_cast<double>(preparing) * 0.25, 2.0) << "the profile took under 2 ms";
}

TEST(Controller, AStopWhileTheGovernedRunIsPreparedCancelsIt) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  LinkClient c;
  const std::size_t sdotColumn = armWithALongGovernedRun(c, proc.port());
  ASSERT_EQ(sdotColumn, 21u);
  // START, STOP at once (the STOP waits for START's answer only), START again, DISARM at once.
  const link::State started = command(c, link::Start{});
  const link::State stopped = command(c, link::Stop{});
  EXPECT_EQ(stopped.state, link::ControllerState::kArmed);
  EXPECT_EQ(command(c, link::Start{}).state, link::ControllerState::kRunning);
  const link::State disarmed = command(c, link::Disarm{});
  EXPECT_EQ(disarmed.state, link::ControllerState::kIdle);
  // ... and the controller serves a new run as before.
  const link::State armed = command(c, link::Arm{});
  const link::State again = command(c, link::Start{});
  std::uint64_t between = 0, cancelledMoving = 0, moving = 0;
  forEachRow(c, 1500, [&](std::span<const double> r) {
    const auto cycle = static_cast<std::uint64_t>(std::llround(r[kT] / 0.00025));
    if (cycle >= started.cycle && cycle < again.cycle) {
      ++between;
      // The cancelled runs never moved: preparing (sdot 0) or holding (sdot 1, no feed-forward).
      if (r[sdotColumn] != 0 && (r[kVxRef] != 0 || r[kVyRef] != 0)) ++cancelledMoving;
      if (cycle >= disarmed.cycle && cycle < armed.cycle) {
        EXPECT_EQ(r[kTau1], 0.0);
      }
    } else if (cycle >= again.cycle && r[sdotColumn] > 0 && r[sdotColumn] < 1) {
      ++moving;
    }
  });
  EXPECT_GT(between, 0u);
  EXPECT_EQ(cancelledMoving, 0u);
  EXPECT_GT(moving, 100u) << "the run after the cancelled ones did not go";
  EXPECT_EQ(queryState(c).state, link::ControllerState::kRunning);
}

TEST(Controller, ListeningBeyondLoopbackNeedsASecret) {
  const std::string cmd = std::string(FIVEBAR_CONTROLLER) + " --listen 0.0.0.0 --port 0 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_TRUE(p);
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  const int status = ::pclose(p);
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(std::string(buf, n).find("expected --secret-file"), std::string::npos) << buf;
}

}  // namespace
