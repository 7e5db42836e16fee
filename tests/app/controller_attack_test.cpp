// The attacks of issue #14 against real fivebar-controller processes on loopback: each leaves
// the controller alive and serving, and a heartbeating controlling session is never dropped
// (docs/link-protocol.md section 16, "Attack surface"). Every wait is bounded: a hang fails in
// seconds. The role tests (protocol 1.1, CONTRACT-14) need the CONTROL messages of
// core/link/role_messages.hpp and are compiled when that header exists.

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/link/frame.hpp"
#include "core/params/param_json.hpp"
#include "tests/app/controller_process.hpp"
#include "tests/app/link_client.hpp"

#if __has_include("core/link/role_messages.hpp")
#include "core/link/role_messages.hpp"
#define FIVEBAR_HAS_ROLES 1
#else
#define FIVEBAR_HAS_ROLES 0
#endif

namespace {

using namespace fivebar;
using fivebar::testing::ControllerProcess;
using fivebar::testing::LinkClient;
using Clock = std::chrono::steady_clock;

const std::string kSecret = "0123456789abcdef0123456789abcdef";

double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string scratch(const std::string& name) {
  return std::string(FIVEBAR_BINARY_DIR) + "/controller_attack_" + name;
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  const std::string path = scratch(name);
  std::ofstream(path, std::ios::binary) << bytes;
  ::chmod(path.c_str(), 0600);
  return path;
}

/// A session of the test: a LinkClient plus what the test checks about the server's side: the
/// longest silence of the server (it heartbeats every 100 ms: a silence beyond the watchdog
/// timeout, 500 ms, would make a client drop the link) and whether safe_hold was announced.
struct Session {
  LinkClient c;
  Clock::time_point lastRx{};
  double maxSilenceMs = 0;
  bool sawSafeHold = false;

  std::optional<link::Message> next(int timeoutMs) {
    auto m = c.nextMessage(timeoutMs);
    if (m) {
      const auto now = Clock::now();
      if (lastRx != Clock::time_point{})
        maxSilenceMs =
            std::max(maxSilenceMs, std::chrono::duration<double, std::milli>(now - lastRx).count());
      lastRx = now;
      if (const auto* s = std::get_if<link::State>(&*m))
        if (s->state == link::ControllerState::kSafeHold) sawSafeHold = true;
    }
    return m;
  }
  /// The first message for which `want` is true, within timeoutMs.
  std::optional<link::Message> waitUntil(int timeoutMs,
                                         const std::function<bool(const link::Message&)>& want) {
    const auto until = Clock::now() + std::chrono::milliseconds(timeoutMs);
    while (Clock::now() < until && !c.closed()) {
      const int left = static_cast<int>(
          std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count());
      auto m = next(std::max(1, left));
      if (m && want(*m)) return m;
    }
    return std::nullopt;
  }
  /// The answer to request `seq`: a STATE, an ERROR, a PARAMS_*, a CONTROL_STATE ...
  std::optional<link::Message> answer(std::uint32_t seq, int timeoutMs = 3000) {
    return waitUntil(timeoutMs, [seq](const link::Message& m) {
      return std::visit(
          [seq](const auto& x) {
            if constexpr (requires { x.requestSeq; })
              return x.requestSeq == seq;
            else
              return false;
          },
          m);
    });
  }
  /// Keeps the session alive (heartbeats, reading) for ms.
  void pump(int ms) {
    waitUntil(ms, [](const link::Message&) { return false; });
  }
};

/// Connects, handshakes (LinkClient speaks 1.1 once the roles exist), and (with roles) takes
/// control when asked.
void establish(Session& s, std::uint16_t port, const std::string& name, bool takeControl,
               const std::string& secret = {}) {
  s.c.connect(port);
  auto r = s.c.handshake(name, secret);
  if (!std::holds_alternative<link::Welcome>(r))
    throw std::runtime_error("handshake refused: " + std::get<link::ErrorMessage>(r).text);
  s.lastRx = Clock::now();
#if FIVEBAR_HAS_ROLES
  if (takeControl) {
    link::Control take;
    take.action = link::ControlAction::kTake;
    const std::uint32_t seq = s.c.send(take);
    auto a = s.answer(seq);
    if (!a || !std::holds_alternative<link::ControlState>(*a) ||
        std::get<link::ControlState>(*a).role != link::SessionRole::kController)
      throw std::runtime_error("CONTROL take was not granted");
  }
#else
  (void)takeControl;
#endif
}

std::optional<link::State> command(Session& s, const link::Message& m) {
  const std::uint32_t seq = s.c.send(m);
  auto a = s.answer(seq);
  if (a && std::holds_alternative<link::State>(*a)) return std::get<link::State>(*a);
  return std::nullopt;
}

link::ControllerState stateOf(Session& s) {
  auto st = command(s, link::GetState{});
  if (!st) throw std::runtime_error("no STATE in answer to GET_STATE");
  return st->state;
}

std::string setText(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = toJson(ParamSet{});
  edit(j);
  return j.dump();
}

/// The default set with a custom scenario whose segments are the JSON array text `segments`
/// (written as text: building a JSON value of 100 000 elements is the test's slowest part).
std::string customScenarioSet(const std::string& segments) {
  nlohmann::json j = toJson(ParamSet{});
  j["scenario"] = {{"builtin", "custom"}, {"start", {0.1, 0.25}}, {"segments", 0}};
  std::string text = j.dump();
  const std::string slot = "\"segments\":0";
  text.replace(text.find(slot), slot.size(), "\"segments\":" + segments);
  return text;
}

/// n segments written as compactly as the format allows ({}: a line with every member
/// defaulted): 100 000 of them fit one SET_PARAMS frame.
std::string hugeSet(std::size_t n) {
  std::string segs = "[";
  for (std::size_t i = 0; i < n; ++i) segs += i ? ",{}" : "{}";
  return customScenarioSet(segs + "]");
}

/// n rests and a line (about 36 000 segments fill one frame): valid as far as the reading and
/// the bounds go, so the whole validation runs.
std::string restSet(std::size_t n) {
  std::string segs = "[";
  for (std::size_t i = 0; i < n; ++i) segs += "{\"type\":\"rest\",\"duration\":1},";
  return customScenarioSet(segs + "{\"to\":[0.1,0.3],\"duration\":1}]");
}

/// Fields of a PARAMS_REJECTED answer to `seq`, or an empty list with `what` saying what came.
std::vector<std::string> rejectedFields(Session& s, std::uint32_t seq, std::string& what,
                                        int timeoutMs = 5000) {
  auto a = s.answer(seq, timeoutMs);
  std::vector<std::string> f;
  if (!a) {
    what = "no answer";
  } else if (const auto* r = std::get_if<link::ParamsRejected>(&*a)) {
    for (const auto& v : r->violations) f.push_back(v.field);
    what = "PARAMS_REJECTED, " + std::to_string(r->violations.size()) +
           " violations, the first: " + r->violations.front().message;
  } else if (const auto* e = std::get_if<link::ErrorMessage>(&*a)) {
    what = "ERROR " + std::string(link::errorCodeName(e->code)) + ": " + e->text;
  } else {
    what = std::string(link::messageTypeName(link::messageTypeOf(*a)));
  }
  return f;
}

/// The resident memory of a process, kB (0 if unknown).
long rssKb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

/// An observer in its own thread: GET_STATE every 50 ms, the slowest answer and the longest
/// silence of the server, until stopped.
class Watcher {
 public:
  Watcher(std::uint16_t port, const std::string& secret = {}) {
    establish(s_, port, "watcher", false, secret);
    thread_ = std::thread([this] {
      while (!stop_.load()) {
        const auto t0 = Clock::now();
        const std::uint32_t seq = s_.c.send(link::GetState{});
        if (!s_.answer(seq, 5000)) {
          failed_ = true;
          return;
        }
        worstAnswerMs_ = std::max(worstAnswerMs_, msSince(t0));
        s_.pump(50);
      }
    });
  }
  ~Watcher() { finish(); }
  void finish() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  double worstAnswerMs() const { return worstAnswerMs_; }
  double maxSilenceMs() const { return s_.maxSilenceMs; }
  bool failed() const { return failed_ || s_.c.closed(); }

 private:
  Session s_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  double worstAnswerMs_ = 0;
  bool failed_ = false;
};

/// Sends garbage on a fresh connection: after a handshake, random bytes, a frame with a huge
/// length, half a frame, then hangs up.
void garbageStream(std::uint16_t port, std::uint32_t seed, const std::string& secret = {}) try {
  LinkClient bad;
  bad.connect(port);
  if (seed % 2) {
    bad.handshake("garbage", secret);
  }
  std::mt19937 rng(seed);
  link::Bytes noise(300000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  bad.sendRaw(noise);
  link::Bytes big = link::encodeFrame(link::MessageType::kSetParams, 5, {});
  for (int i = 0; i < 4; ++i) big[12 + i] = 0xFF;
  bad.sendRaw(big);
  link::Bytes half =
      link::encodeFrame(link::MessageType::kSetParams, 6, link::asBytes(std::string(4000, '{')));
  half.resize(2000);
  bad.sendRaw(half);
} catch (const std::runtime_error&) {
  // A refused or closed connection is part of the attack, not a failure of the test.
}

// ---- invalid UTF-8 quoted back ----

TEST(ControllerAttack, HelloOfOneInvalidByteWithASecretWhileTheRobotRuns) {
  const std::string secret = writeFile("secret", kSecret);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--secret-file", secret});
  Session boss;
  establish(boss, proc.port(), "boss", true, kSecret);
  ASSERT_EQ(command(boss, link::Arm{})->state, link::ControllerState::kArmed);
  ASSERT_EQ(command(boss, link::Start{})->state, link::ControllerState::kRunning);
  for (int i = 0; i < 3; ++i) {
    LinkClient bad;
    bad.connect(proc.port());
    bad.sendRaw(link::encodeFrame(link::MessageType::kHello, 0, link::Bytes{0xFF}));
    EXPECT_TRUE(bad.waitClosed(3000));
    ASSERT_TRUE(bad.lastError());
    EXPECT_EQ(bad.lastError()->code, link::ErrorCode::kBadPayload);
    EXPECT_TRUE(bad.lastError()->fatal);
    boss.pump(100);
  }
  EXPECT_TRUE(proc.alive());
  EXPECT_FALSE(boss.c.closed());
  EXPECT_EQ(stateOf(boss), link::ControllerState::kRunning);
  EXPECT_FALSE(boss.sawSafeHold);
}

TEST(ControllerAttack, SetParamsWithInvalidUtf8IsRefusedAndTheControllerLives) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss;
  establish(boss, proc.port(), "boss", true);
  for (const std::string& text : {std::string("{\"format\":\"\xff\"}"),
                                  std::string("{\"format\":\"fivebar-params\",\"x\xfe\":1}"),
                                  std::string("\xff\xff\xff"), std::string("{\"a\":\"\xc3\"}")}) {
    // Raw frames: the client's own encoder refuses to write malformed UTF-8.
    const std::uint32_t seq = boss.c.nextSequence();
    boss.c.sendRaw(link::encodeFrame(link::MessageType::kSetParams, seq, link::asBytes(text)));
    auto a = boss.answer(seq);
    ASSERT_TRUE(a) << "no answer";
    const bool refused = std::holds_alternative<link::ParamsRejected>(*a) ||
                         (std::holds_alternative<link::ErrorMessage>(*a) &&
                          std::get<link::ErrorMessage>(*a).code == link::ErrorCode::kBadPayload);
    EXPECT_TRUE(refused);
    EXPECT_TRUE(proc.alive());
    EXPECT_EQ(stateOf(boss), link::ControllerState::kIdle);
  }
  EXPECT_FALSE(boss.c.closed());
}

// ---- scenario.file: never opened ----

TEST(ControllerAttack, ScenarioFileIsRefusedNamingTheFieldAndNothingIsOpened) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss;
  establish(boss, proc.port(), "boss", true);
  const std::string png = writeFile("image.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  const std::string fifo = scratch("fifo");
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const long rssBefore = rssKb(proc.pid());
  std::vector<std::vector<link::ParamViolation>> answers;
  for (const std::string& file :
       {png, fifo, std::string("/dev/zero"), std::string("/nonexistent/scenario.json"),
        std::string("/etc/passwd"), std::string("sc\xff\xfe.json")}) {
    const std::uint32_t seq = boss.c.send(link::SetParams{setText([&](nlohmann::json& j) {
      j["scenario"]["file"] = nlohmann::json::parse(
          nlohmann::json(file).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    })});
    auto a = boss.answer(seq);
    ASSERT_TRUE(a) << file << ": no answer within 3 s";
    ASSERT_TRUE(std::holds_alternative<link::ParamsRejected>(*a)) << file;
    const auto& v = std::get<link::ParamsRejected>(*a).violations;
    ASSERT_EQ(v.size(), 1u) << file;
    EXPECT_EQ(v[0].field, "scenario.file");
    answers.push_back(v);
  }
  // The same answer whether the file exists or not (no oracle, no byte of it quoted).
  for (const auto& v : answers) {
    EXPECT_EQ(v[0].message, answers[0][0].message);
    EXPECT_EQ(v[0].bound, answers[0][0].bound);
  }
  // Nobody opened the FIFO for reading: a non-blocking writer finds no reader (ENXIO).
  const int w = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  EXPECT_EQ(w, -1);
  EXPECT_EQ(errno, ENXIO);
  if (w >= 0) ::close(w);
  // /dev/zero was not read: the memory did not grow.
  EXPECT_LT(rssKb(proc.pid()) - rssBefore, 20000) << "kB";
  EXPECT_TRUE(proc.alive());
  EXPECT_EQ(stateOf(boss), link::ControllerState::kIdle);
  ::unlink(fifo.c_str());
}

// ---- the envelope ----

TEST(ControllerAttack, EnvelopeViolationsAreAllListed) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss;
  establish(boss, proc.port(), "boss", true);
  const std::uint32_t seq = boss.c.send(link::SetParams{setText([](nlohmann::json& j) {
    j["controller"]["D"] = 50;      // engine bound [0.05, 10] (and envelope [0.3, 2])
    j["anti_windup"]["T2"] = 0.02;  // engine: < anti_windup.T1
    j["simulation"]["diverge_error"] = 10;
    j["robot"]["min_leg_sin"] = 0;
    j["robot"]["min_rod_sin"] = 0;
    j["robot"]["rod"] = {0.35, 0.4};
    j["robot"]["gravity"] = {0, 1e6};
    j["robot"]["tau_max"] = {20, 200};
  })});
  std::string what;
  const auto f = rejectedFields(boss, seq, what);
  // The engine's bounds first, in the schema's order (gravity's physical range [-1000, 1000],
  // D, T2 < T1), then every envelope violation.
  EXPECT_EQ(f, (std::vector<std::string>{"robot.gravity[1]", "controller.D", "anti_windup.T2",
                                         "robot.rod[1]", "robot.gravity[1]", "robot.tau_max[1]",
                                         "robot.min_leg_sin", "robot.min_rod_sin",
                                         "simulation.diverge_error", "controller.D"}))
      << what;
  EXPECT_TRUE(proc.alive());
}

// ---- uploads and garbage never starve the controlling session ----

class HugeUpload : public ::testing::TestWithParam<int> {};

TEST_P(HugeUpload, NeitherDropsTheControllingSessionNorStallsOthers) {
  // 100 000 segments ({}: the most one frame holds), 35 000 valid rests (beyond the segment
  // limit), or 19 000 (within it: the whole validation runs on a worker, under its time budget).
  const std::size_t rests = GetParam() == 1 ? 35000 : GetParam() == 2 ? 19000 : 0;
  const std::string text = rests ? restSet(rests) : hugeSet(100000);
  ASSERT_LE(text.size(), link::kMaxPayloadSize);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss;
  establish(boss, proc.port(), "boss", true);
  ASSERT_EQ(command(boss, link::Arm{})->state, link::ControllerState::kArmed);
  Watcher watcher(proc.port());
  // The frame is built before (encoding checks the JSON: that time is the client's, not the
  // server's), then sent raw.
  const std::uint32_t seq = boss.c.nextSequence();
  const link::Bytes frame =
      link::encodeFrame(link::MessageType::kSetParams, seq, link::asBytes(text));
  boss.pump(150);  // a heartbeat goes out just before
  boss.maxSilenceMs = 0;
  const auto t0 = Clock::now();
  boss.c.sendRaw(frame);
  std::string what;
  rejectedFields(boss, seq, what, 60000);  // refused by the engine, the workspace or a budget
  const double answerMs = msSince(t0);
  boss.pump(500);
  watcher.finish();
  std::printf(
      "%s upload answered in %.0f ms (%s); server silent at most %.0f ms (controlling "
      "session), %.0f ms (observer); slowest GET_STATE %.0f ms\n",
      rests ? (std::to_string(rests) + "-rest").c_str() : "100000-segment", answerMs,
      what.substr(0, 200).c_str(), boss.maxSilenceMs, watcher.maxSilenceMs(),
      watcher.worstAnswerMs());
  EXPECT_NE(what, "no answer");
  EXPECT_FALSE(boss.c.closed());
  EXPECT_FALSE(boss.sawSafeHold);
  EXPECT_EQ(stateOf(boss), link::ControllerState::kArmed);
  // The server kept heartbeating both sessions within their watchdog timeout (500 ms) and
  // answered the observer meanwhile.
  EXPECT_LT(boss.maxSilenceMs, 500);
  EXPECT_FALSE(watcher.failed());
  EXPECT_LT(watcher.maxSilenceMs(), 500);
  EXPECT_LT(watcher.worstAnswerMs(), 500);
}

INSTANTIATE_TEST_SUITE_P(ControllerAttack, HugeUpload, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(i.param == 0   ? "Segments100000"
                                              : i.param == 1 ? "Rests35000"
                                                             : "Rests19000");
                         });

TEST(ControllerAttack, GarbageStreamsNeitherDropTheRunningSessionNorStallIt) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss;
  establish(boss, proc.port(), "boss", true);
  ASSERT_EQ(command(boss, link::Arm{})->state, link::ControllerState::kArmed);
  ASSERT_EQ(command(boss, link::Start{})->state, link::ControllerState::kRunning);
  std::atomic<bool> done{false};
  std::thread attackers([&] {
    for (std::uint32_t i = 0; i < 12 && !done.load(); ++i) garbageStream(proc.port(), i);
    done.store(true);
  });
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (!done.load() && Clock::now() < until) boss.pump(50);
  attackers.join();
  EXPECT_TRUE(done.load());
  EXPECT_TRUE(proc.alive());
  EXPECT_FALSE(boss.c.closed());
  EXPECT_FALSE(boss.sawSafeHold);
  EXPECT_LT(boss.maxSilenceMs, 500);
  const auto s = stateOf(boss);
  EXPECT_TRUE(s == link::ControllerState::kRunning || s == link::ControllerState::kArmed);
}

// ---- authentication ----

TEST(ControllerAttack, WrongSecretIsAnsweredAfterOneSecondAndOthersAreServedMeanwhile) {
  const std::string secret = writeFile("secret2", kSecret);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--secret-file", secret});
  Watcher watcher(proc.port(), kSecret);
  for (int i = 0; i < 2; ++i) {
    LinkClient bad;
    bad.connect(proc.port());
    link::Hello h;
    h.clientName = "guesser";
    bad.send(h);
    auto ch = bad.waitFor<link::AuthChallenge>(3000);
    ASSERT_TRUE(ch);
    link::AuthResponse r;
    r.clientNonce = link::randomNonce();
    r.mac = link::clientMac(link::asBytes(std::string("not the secret, guessed")), ch->serverNonce,
                            r.clientNonce, h.clientName);
    const auto t0 = Clock::now();
    bad.send(r);
    auto e = bad.waitFor<link::ErrorMessage>(5000);
    const double ms = msSince(t0);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->code, link::ErrorCode::kAuthFailed);
    EXPECT_GE(ms, 1000) << "answered after " << ms << " ms";
    EXPECT_LT(ms, 3000);
    EXPECT_TRUE(bad.waitClosed(2000));
  }
  watcher.finish();
  EXPECT_FALSE(watcher.failed());
  EXPECT_LT(watcher.worstAnswerMs(), 500);  // the delay holds no thread that serves others
  EXPECT_TRUE(proc.alive());
}

// ---- roles and the connection limit (protocol 1.1) ----

#if FIVEBAR_HAS_ROLES
TEST(ControllerAttack, ObserverStartIsRefusedAndItsEmergencyStopWorks) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss, observer;
  establish(boss, proc.port(), "boss", true);
  establish(observer, proc.port(), "observer", false);
  ASSERT_EQ(command(boss, link::Arm{})->state, link::ControllerState::kArmed);
  // An observer may not START, ARM, upload or RESET_FAULT; the refusals do not count in its
  // error budget (six of them leave it connected).
  for (int i = 0; i < 6; ++i) {
    const std::uint32_t seq = observer.c.send(link::Start{});
    auto a = observer.answer(seq);
    ASSERT_TRUE(a && std::holds_alternative<link::ErrorMessage>(*a));
    const auto& e = std::get<link::ErrorMessage>(*a);
    EXPECT_EQ(e.code, link::ErrorCode::kCommandRefused);
    EXPECT_FALSE(e.fatal);
    EXPECT_NE(e.text.find("observer"), std::string::npos) << e.text;
  }
  const std::uint32_t up = observer.c.send(link::SetParams{setText([](nlohmann::json&) {})});
  auto a = observer.answer(up);
  ASSERT_TRUE(a && std::holds_alternative<link::ErrorMessage>(*a));
  EXPECT_EQ(std::get<link::ErrorMessage>(*a).code, link::ErrorCode::kCommandRefused);
  EXPECT_FALSE(observer.c.closed());
  EXPECT_EQ(stateOf(boss), link::ControllerState::kArmed);
  // The controlling session starts; the observer's STOP and DISARM work (emergency stop).
  ASSERT_EQ(command(boss, link::Start{})->state, link::ControllerState::kRunning);
  auto stopped = command(observer, link::Stop{});
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->state, link::ControllerState::kArmed);
  auto off = command(observer, link::Disarm{});
  ASSERT_TRUE(off);
  EXPECT_EQ(off->state, link::ControllerState::kIdle);
  EXPECT_EQ(stateOf(boss), link::ControllerState::kIdle);
}

TEST(ControllerAttack, TooManyConnectionsAreRefused) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--max-sessions", "2"});
  Session a, b;
  establish(a, proc.port(), "a", true);
  establish(b, proc.port(), "b", false);
  for (int i = 0; i < 3; ++i) {
    LinkClient extra;
    extra.connect(proc.port());
    auto r = extra.handshake("extra");
    ASSERT_TRUE(std::holds_alternative<link::ErrorMessage>(r));
    const auto& e = std::get<link::ErrorMessage>(r);
    EXPECT_EQ(e.code, link::ErrorCode::kBusy);
    EXPECT_TRUE(e.fatal);
    EXPECT_NE(e.text.find("connection limit 2 reached"), std::string::npos) << e.text;
    EXPECT_TRUE(extra.waitClosed(2000));
  }
  EXPECT_EQ(stateOf(a), link::ControllerState::kIdle);
  EXPECT_EQ(stateOf(b), link::ControllerState::kIdle);
}
#endif

// ---- SIGTERM still stops the process during an attack ----

TEST(ControllerAttack, SigtermStopsTheProcessDuringAnAttack) {
  ControllerProcess proc(FIVEBAR_CONTROLLER, {});
  Session boss;
  establish(boss, proc.port(), "boss", true);
  ASSERT_EQ(command(boss, link::Arm{})->state, link::ControllerState::kArmed);
  // In flight: a huge upload, a FIFO scenario, a half frame that never ends, idle handshakes.
  boss.c.send(link::SetParams{restSet(35000)});
  boss.c.send(
      link::SetParams{setText([](nlohmann::json& j) { j["scenario"]["file"] = "/dev/zero"; })});
  std::vector<std::unique_ptr<LinkClient>> idle;
  for (int i = 0; i < 4; ++i) {
    idle.push_back(std::make_unique<LinkClient>());
    idle.back()->connect(proc.port());
  }
  link::Bytes half =
      link::encodeFrame(link::MessageType::kHello, 0, link::asBytes(std::string(5000, ' ')));
  half.resize(1000);
  idle.back()->sendRaw(half);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto t0 = Clock::now();
  const int status = proc.terminate(5000);
  std::printf("SIGTERM: stopped in %.0f ms\n", msSince(t0));
  ASSERT_NE(status, -1) << "the controller did not stop within 5 s of SIGTERM";
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

// ---- the 4 kHz loop during the attacks ----

TEST(ControllerAttack, LoopPeriodDuringTheAttacks) {
  // --report-jitter: from the first SUBSCRIBE on, the controller records 8 s of loop periods and
  // prints their statistics; the attacks run meanwhile. The figures are printed for the record
  // (timing goals belong in bench/jitter, not in a test); the test checks that the loop ran
  // every period, that the telemetry kept flowing and that the attacked controller still serves.
  const std::string secret = writeFile("secret3", kSecret);
  ControllerProcess proc(FIVEBAR_CONTROLLER, {"--report-jitter", "8", "--secret-file", secret});
  Session boss;
  establish(boss, proc.port(), "boss", true, kSecret);
  ASSERT_EQ(command(boss, link::Arm{})->state, link::ControllerState::kArmed);
  ASSERT_EQ(command(boss, link::Start{})->state, link::ControllerState::kRunning);
  const std::uint32_t sub = boss.c.send(link::Subscribe{4, 0});
  ASSERT_TRUE(boss.answer(sub));
  std::atomic<bool> stop{false};
  std::thread attackers([&] {
    std::uint32_t i = 100;
    while (!stop.load()) {
      garbageStream(proc.port(), i++, kSecret);
      try {
        LinkClient bad;  // a HELLO of one invalid byte, before authentication
        bad.connect(proc.port());
        bad.sendRaw(link::encodeFrame(link::MessageType::kHello, 0, link::Bytes{0xFF}));
        bad.waitClosed(1000);
      } catch (const std::runtime_error&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the port is gone
      }
    }
  });
  Watcher watcher(proc.port(), kSecret);
  std::uint64_t rows = 0, expected = 0, gaps = 0;
  const auto until = Clock::now() + std::chrono::seconds(9);
  while (Clock::now() < until) {
    auto m = boss.next(100);
    if (const auto* t = m ? std::get_if<link::Telemetry>(&*m) : nullptr) {
      if (t->firstRowSeq != expected) ++gaps;
      expected = t->firstRowSeq + t->rowCount;
      rows += t->rowCount;
    }
    if (const auto* s = m ? std::get_if<link::State>(&*m) : nullptr) {
      if (s->reason == link::StateReason::kRunComplete) boss.c.send(link::Start{});
    }
  }
  stop.store(true);
  attackers.join();
  watcher.finish();
  const std::string jitter = proc.readLine(5000);
  std::printf("during the attacks: %s\n", jitter.c_str());
  std::printf("telemetry: %llu rows at decimation 4, %llu gaps; server silent at most %.0f ms\n",
              static_cast<unsigned long long>(rows), static_cast<unsigned long long>(gaps),
              boss.maxSilenceMs);
  EXPECT_EQ(jitter.rfind("jitter: 32000 periods at 4000 Hz: median ", 0), 0u) << jitter;
  EXPECT_GT(rows, 7000u);  // 9 s at 1 kHz, generously
  EXPECT_FALSE(boss.c.closed());
  EXPECT_FALSE(boss.sawSafeHold);
  EXPECT_FALSE(watcher.failed());
  EXPECT_TRUE(proc.alive());
}

}  // namespace
