#include "ui/link/controller_link.h"

#include <QHostAddress>
#include <QTcpSocket>
#include <QTimer>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/common/error.hpp"
#include "core/common/sha256.hpp"
#include "core/io/atomic_file.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/challenge_response.hpp"
#include "core/params/param_diff.hpp"
#include "core/params/param_json.hpp"
#include "ui/atomic_save.h"

namespace fivebar::ui {

namespace {

using namespace fivebar::link;

std::uint64_t monotonicNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

QString q(const std::string& s) {
  return QString::fromStdString(s);
}
QString q(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

constexpr int kConnectTimeoutMs = 3000;
constexpr int kHandshakeTimeoutMs = 5000;
constexpr int kRequestTimeoutMs = 2000;  // section 5: a missing answer after 2 s is a failure
constexpr int kUploadTimeoutMs = 5000;   // validation and the switch at a cycle boundary
constexpr int kProbePeriodMs = 1000;
constexpr int kMaxRetryDelayMs = 2000;

}  // namespace

// ---------------------------------------------------------------- recording

// The rows stream through the core's atomic writer: nothing appears under the final name (nor
// any other name) until the recording stops; a crash or a failed write leaves the old file.
struct ControllerLink::Recorder {
  QString path;
  AtomicFile file;
  long rows = 0;
};

bool ControllerLink::startRecording(const QString& path, QString* error) {
  auto fail = [&](const QString& why) {
    if (error) *error = why;
    return false;
  };
  if (recorder_) return fail(tr("already recording to %1").arg(recorder_->path));
  if (path.isEmpty()) return fail(tr("recording: expected a file name, got nothing"));
  auto r = std::make_unique<Recorder>();
  r->path = path;
  QStringList header{QStringLiteral("row_seq")};
  header << (welcome_ ? columnNames() : QStringList());
  if (!welcome_)
    for (std::string_view c : link::kTraceColumns) header << q(c);
  try {
    r->file.open(localPath(path));
    r->file.write((header.join(',') + '\n').toStdString());
  } catch (const std::exception& e) {
    return fail(tr("recording: %1").arg(QString::fromLocal8Bit(e.what())));
  }
  recorder_ = std::move(r);
  emit logMessage(tr("recording telemetry to %1").arg(path), false);
  return true;
}

long ControllerLink::stopRecording(QString* error) {
  if (!recorder_) return -1;
  std::unique_ptr<Recorder> r = std::move(recorder_);
  const long rows = r->rows;
  try {
    r->file.commit();
  } catch (const std::exception& e) {
    const QString why =
        tr("recording: could not finish %1: %2 (the previous file, if any, is kept)")
            .arg(r->path, QString::fromLocal8Bit(e.what()));
    if (error) *error = why;
    emit logMessage(why, true);
    return -1;
  }
  emit logMessage(tr("recorded %1 rows to %2").arg(rows).arg(r->path), false);
  return rows;
}

QString ControllerLink::recordingPath() const {
  return recorder_ ? recorder_->path : QString();
}
long ControllerLink::recordedRows() const {
  return recorder_ ? recorder_->rows : 0;
}

// ---------------------------------------------------------------- life cycle

ControllerLink::ControllerLink(QObject* parent)
    : QObject(parent), rttLast_(std::numeric_limits<double>::quiet_NaN()) {
  socket_ = new QTcpSocket(this);
  tick_ = new QTimer(this);
  tick_->setInterval(20);
  heartbeat_ = new QTimer(this);
  retry_ = new QTimer(this);
  retry_->setSingleShot(true);
  connect(socket_, &QTcpSocket::connected, this, &ControllerLink::onConnected);
  connect(socket_, &QTcpSocket::readyRead, this, &ControllerLink::onReadyRead);
  connect(socket_, &QTcpSocket::disconnected, this, &ControllerLink::onSocketClosed);
  connect(socket_, &QTcpSocket::errorOccurred, this, [this](QAbstractSocket::SocketError e) {
    // waitForReadyRead(0) in onTick() reports "timed out" when nothing is waiting: no error.
    if (e == QAbstractSocket::SocketTimeoutError) return;
    if (status_ == Status::Connecting || status_ == Status::Handshake ||
        status_ == Status::Connected)
      lose(socket_->errorString());
  });
  connect(tick_, &QTimer::timeout, this, &ControllerLink::onTick);
  connect(heartbeat_, &QTimer::timeout, this, &ControllerLink::onHeartbeat);
  connect(retry_, &QTimer::timeout, this, &ControllerLink::open);
}

ControllerLink::~ControllerLink() {
  // Nothing may reach the (half-destroyed) receivers of our signals from here on.
  blockSignals(true);
  socket_->disconnect(this);
  if (recorder_) stopRecording();
  if (status_ == Status::Connected) {
    Bye b;
    b.text = "studio closed";
    send(b);
    socket_->flush();
  }
  status_ = Status::Disconnected;
  socket_->abort();
}

bool ControllerLink::connectTo(const LinkSettings& settings) {
  if (!settings.secret.isEmpty() &&
      static_cast<std::size_t>(settings.secret.size()) < kMinSecretSize) {
    lastError_ = tr("secret: expected at least %1 bytes, got %2")
                     .arg(kMinSecretSize)
                     .arg(settings.secret.size());
    emit logMessage(lastError_, true);
    return false;
  }
  if (settings.host.trimmed().isEmpty()) {
    lastError_ = tr("host: expected a name or an address, got nothing");
    emit logMessage(lastError_, true);
    return false;
  }
  if (status_ != Status::Disconnected && status_ != Status::Lost) disconnectFrom();
  settings_ = settings;
  settings_.decimation = std::clamp(settings_.decimation, 0, 65535);
  wanted_ = true;
  attempt_ = 0;
  sessions_ = 0;
  gap_.reset();
  lostBefore_ = 0;
  receivedBefore_ = 0;
  lastError_.clear();
  retry_->stop();
  open();
  return true;
}

void ControllerLink::disconnectFrom() {
  wanted_ = false;
  retry_->stop();
  if (status_ == Status::Connected || status_ == Status::Handshake) {
    Bye b;
    b.text = "disconnected by the user";
    send(b);
    socket_->flush();
  }
  tick_->stop();
  heartbeat_->stop();
  socket_->abort();
  failPending(tr("disconnected"));
  setStatus(Status::Disconnected);
}

void ControllerLink::open() {
  if (!wanted_) return;
  ++attempt_;
  socket_->abort();
  decoder_ = FrameDecoder();
  budget_.reset();
  txSeq_ = 0;
  peerSentNs_ = 0;
  pending_.clear();
  probeSeq_.reset();
  subscribeSeq_.reset();
  lostBefore_ += gap_.rowsLost();
  receivedBefore_ += gap_.rowsReceived();
  gap_.reset();
  decimation_ = 0;
  challenged_ = false;
  setStatus(Status::Connecting);
  phaseClock_.start();
  tick_->start();
  socket_->connectToHost(settings_.host, settings_.port);
}

void ControllerLink::onConnected() {
  socket_->setSocketOption(QAbstractSocket::LowDelayOption, 1);  // TCP_NODELAY (section 2)
  setStatus(Status::Handshake);
  phaseClock_.start();
  rxClock_.start();
  Hello h;
  h.clientName = settings_.clientName.toStdString();
  h.heartbeatPeriodMs = static_cast<std::uint32_t>(std::clamp(settings_.heartbeatMs, 1, 60000));
  h.watchdogTimeoutMs = static_cast<std::uint32_t>(std::clamp(settings_.watchdogMs, 1, 60000));
  send(h);
}

void ControllerLink::onSocketClosed() {
  if (status_ == Status::Connected || status_ == Status::Handshake || status_ == Status::Connecting)
    lose(tr("the controller closed the connection"));
}

void ControllerLink::setStatus(Status s) {
  if (s == status_) return;
  status_ = s;
  emit statusChanged(s);
  emit statsChanged();
}

void ControllerLink::lose(const QString& why, bool final) {
  if (status_ == Status::Disconnected || status_ == Status::Lost) return;
  const bool wasConnected = status_ == Status::Connected;
  // Mark the loss first: abort() below may emit disconnected() re-entrantly.
  status_ = Status::Lost;
  lastError_ = why;
  tick_->stop();
  heartbeat_->stop();
  socket_->abort();
  failPending(why);
  if (final) wanted_ = false;
  Status next = final ? Status::Disconnected : Status::Lost;
  if (wanted_ && settings_.reconnect) {
    // Quick first retry (a restarting controller), then 0.5, 1, 2, 2, ... s.
    retryDelayMs_ =
        wasConnected ? 250 : std::min(kMaxRetryDelayMs, 250 << std::clamp(attempt_, 0, 3));
    if (wasConnected) attempt_ = 0;
    retryClock_.start();
    retry_->start(retryDelayMs_);
  } else {
    wanted_ = false;
  }
  status_ = next;
  emit statusChanged(next);
  emit statsChanged();
  emit logMessage(tr("link lost: %1").arg(why), true);
}

void ControllerLink::failPending(const QString& why) {
  if (uploadSeq_ || verifySeq_) {
    UploadResult r;
    r.ok = false;
    r.message = tr("upload not confirmed: %1").arg(why);
    uploadSeq_.reset();
    verifySeq_.reset();
    emit uploadFinished(r);
  }
  pending_.clear();
  probeSeq_.reset();
}

bool ControllerLink::reconnecting() const {
  return status_ == Status::Lost && retry_->isActive();
}

QString ControllerLink::statusName(Status s) {
  switch (s) {
    case Status::Disconnected:
      return tr("disconnected");
    case Status::Connecting:
      return tr("connecting");
    case Status::Handshake:
      return tr("handshake");
    case Status::Connected:
      return tr("connected");
    case Status::Lost:
      return tr("lost");
  }
  return {};
}

QString ControllerLink::statusText() const {
  const QString where = QStringLiteral("%1:%2").arg(settings_.host).arg(settings_.port);
  switch (status_) {
    case Status::Disconnected:
      return lastError_.isEmpty() ? tr("disconnected") : tr("disconnected: %1").arg(lastError_);
    case Status::Connecting:
      return attempt_ > 1 ? tr("connecting to %1 (attempt %2)").arg(where).arg(attempt_)
                          : tr("connecting to %1").arg(where);
    case Status::Handshake:
      return tr("handshake with %1").arg(where);
    case Status::Connected:
      return tr("connected to %1 at %2").arg(welcome_ ? q(welcome_->serverName) : QString(), where);
    case Status::Lost: {
      if (!retry_->isActive()) return tr("lost: %1").arg(lastError_);
      const double left = std::max<qint64>(0, retryDelayMs_ - retryClock_.elapsed()) / 1000.0;
      return tr("lost: %1; reconnecting in %2 s (attempt %3)")
          .arg(lastError_)
          .arg(left, 0, 'f', 1)
          .arg(attempt_ + 1);
    }
  }
  return {};
}

// ---------------------------------------------------------------- sending

void ControllerLink::track(std::uint32_t seq, MessageType type, int timeoutMs) {
  Pending pd{type, {}, timeoutMs};
  pd.sent.start();
  pending_[seq] = pd;
}

std::uint32_t ControllerLink::send(const Message& m) {
  const std::uint32_t seq = txSeq_++;
  const Bytes bytes = encodeMessage(m, seq);
  socket_->write(reinterpret_cast<const char*>(bytes.data()), static_cast<qint64>(bytes.size()));
  return seq;
}

void ControllerLink::sendError(ErrorCode code, bool fatal, std::uint32_t requestSeq,
                               const std::string& text) {
  ErrorMessage e;
  e.code = code;
  e.fatal = fatal;
  e.requestSeq = requestSeq;
  e.text = text.substr(0, kMaxErrorTextBytes);
  send(e);
}

void ControllerLink::onHeartbeat() {
  if (status_ != Status::Connected) return;
  Heartbeat hb;
  hb.sentNs = monotonicNs();
  hb.echoNs = peerSentNs_;
  send(hb);
}

bool ControllerLink::upload(const ParamSet& p) {
  if (status_ != Status::Connected) {
    lastError_ = tr("upload: expected a connected controller, got %1").arg(statusName(status_));
    return false;
  }
  if (uploading()) {
    lastError_ = tr("upload: the previous upload is not confirmed yet");
    return false;
  }
  uploadJson_ = toJson(p).dump();
  const Decoded<std::string> h = parameterSetHash(uploadJson_);
  if (!h) {
    lastError_ = tr("upload: the set is not valid JSON: %1").arg(q(h.error().message));
    return false;
  }
  uploadHash_ = h.value();
  SetParams sp;
  sp.json = uploadJson_;
  uploadResult_ = UploadResult{};
  const std::uint32_t seq = send(sp);
  uploadSeq_ = seq;
  track(seq, MessageType::kSetParams, kUploadTimeoutMs);
  emit logMessage(tr("uploading the set (hash %1…)").arg(q(uploadHash_.substr(0, 12))), false);
  return true;
}

void ControllerLink::requestParams() {
  if (status_ != Status::Connected) return;
  const std::uint32_t seq = send(GetParams{});
  track(seq, MessageType::kGetParams, kRequestTimeoutMs);
}

bool ControllerLink::sendCommand(MessageType command) {
  if (status_ != Status::Connected) {
    lastError_ = tr("%1: expected a connected controller, got %2")
                     .arg(q(messageTypeName(command)), statusName(status_));
    return false;
  }
  std::uint32_t seq = 0;
  switch (command) {
    case MessageType::kArm:
      seq = send(Arm{});
      break;
    case MessageType::kStart:
      seq = send(Start{});
      break;
    case MessageType::kStop:
      seq = send(Stop{});
      break;
    case MessageType::kDisarm:
      seq = send(Disarm{});
      break;
    case MessageType::kResetFault:
      seq = send(ResetFault{});
      break;
    default:
      return false;
  }
  track(seq, command, kRequestTimeoutMs);
  return true;
}

void ControllerLink::setDecimation(int decimation) {
  settings_.decimation = std::clamp(decimation, 0, 65535);
  if (status_ != Status::Connected) return;
  std::uint32_t seq;
  if (settings_.decimation == 0) {
    seq = send(Unsubscribe{});
  } else {
    Subscribe s;
    s.decimation = static_cast<std::uint16_t>(settings_.decimation);
    seq = send(s);
  }
  subscribeSeq_ = seq;
  track(seq, MessageType::kSubscribe, kRequestTimeoutMs);
}

// ---------------------------------------------------------------- receiving

void ControllerLink::onReadyRead() {
  const QByteArray data = socket_->readAll();
  decoder_.feed(std::string_view(data.constData(), static_cast<std::size_t>(data.size())));
  while (status_ == Status::Handshake || status_ == Status::Connected) {
    auto ev = decoder_.next();
    if (!ev) break;
    if (const auto* err = std::get_if<FrameError>(&*ev)) {
      onFrameError(*err);
      continue;
    }
    const Frame& f = std::get<Frame>(*ev);
    rxClock_.start();  // the watchdog restarts on every frame that passed the checks
    const Decoded<Message> m = decodeMessage(f);
    if (!m) {
      if (f.type == static_cast<std::uint8_t>(MessageType::kError)) {
        // A malformed ERROR is logged, never answered (no error loops, section 4).
        emit logMessage(tr("malformed ERROR from the controller: %1").arg(q(m.error().message)),
                        true);
        if (status_ == Status::Handshake)
          lose(tr("malformed ERROR from the controller in the handshake"));
        continue;
      }
      onFrameError(FrameError{m.error().code, m.error().message, 0, false}, f.sequence);
      continue;
    }
    if (status_ == Status::Handshake)
      handleHandshake(m.value());
    else
      handle(m.value(), f.sequence);
  }
}

void ControllerLink::onFrameError(const FrameError& e, std::uint32_t requestSeq) {
  const std::string text = "studio: " + e.message;
  if (status_ != Status::Connected || e.fatal) {
    sendError(e.code, true, kNoRequest, text);
    lose(tr("protocol error from the controller: %1").arg(q(e.message)));
    return;
  }
  emit logMessage(tr("protocol error from the controller: %1").arg(q(e.message)), true);
  if (budget_.record(ErrorBudget::Clock::now())) {
    sendError(ErrorCode::kTooManyErrors, true, kNoRequest, "studio: 5 errors within 10 s");
    lose(tr("too many protocol errors from the controller"));
    return;
  }
  sendError(e.code, false, requestSeq, text);
}

void ControllerLink::handleHandshake(const Message& m) {
  if (const auto* ch = std::get_if<AuthChallenge>(&m)) {
    if (settings_.secret.isEmpty()) {
      Bye b;
      b.text = "no shared secret configured for this controller";
      send(b);
      socket_->flush();
      lose(tr("the controller requires a shared secret: enter it and connect again"), true);
      return;
    }
    AuthResponse r;
    clientNonce_ = randomNonce();
    r.clientNonce = clientNonce_;
    const ByteView secret(reinterpret_cast<const std::uint8_t*>(settings_.secret.constData()),
                          static_cast<std::size_t>(settings_.secret.size()));
    r.mac = clientMac(secret, ch->serverNonce, clientNonce_, settings_.clientName.toStdString());
    serverNonce_ = ch->serverNonce;
    challenged_ = true;
    send(r);
    return;
  }
  if (const auto* w = std::get_if<Welcome>(&m)) {
    if (w->protocolVersion != kProtocolVersion) {
      sendError(ErrorCode::kUnsupportedVersion, true, kNoRequest,
                "expected protocol version 1, got " + std::to_string(w->protocolVersion));
      lose(tr("the controller speaks protocol version %1, the studio 1").arg(w->protocolVersion),
           true);
      return;
    }
    if (!settings_.secret.isEmpty()) {
      const ByteView secret(reinterpret_cast<const std::uint8_t*>(settings_.secret.constData()),
                            static_cast<std::size_t>(settings_.secret.size()));
      const bool proven =
          challenged_ && w->serverProof &&
          macEqual(*w->serverProof, serverProof(secret, serverNonce_, clientNonce_,
                                                settings_.clientName.toStdString()));
      if (!proven) {
        sendError(ErrorCode::kAuthFailed, true, kNoRequest,
                  "the server's proof is missing or wrong");
        lose(tr("the controller could not prove it holds the secret (impostor?)"), true);
        return;
      }
    }
    established(*w);
    return;
  }
  if (const auto* e = std::get_if<ErrorMessage>(&m)) {
    const QString text = q(e->text);
    switch (e->code) {
      case ErrorCode::kAuthFailed:
        lose(tr("the controller refused the secret: %1").arg(text), true);
        return;
      case ErrorCode::kUnsupportedVersion:
        lose(tr("protocol version refused: %1").arg(text), true);
        return;
      case ErrorCode::kBusy:
        lose(tr("the controller is busy with another client: %1").arg(text));
        return;
      default:
        lose(tr("refused: %1 (%2)").arg(text, q(errorCodeName(e->code))));
        return;
    }
  }
  if (const auto* b = std::get_if<Bye>(&m)) {
    lose(tr("the controller said BYE: %1").arg(q(b->text)));
    return;
  }
  sendError(ErrorCode::kUnexpectedMessage, true, kNoRequest,
            "expected AUTH_CHALLENGE, WELCOME or ERROR, got " +
                std::string(messageTypeName(messageTypeOf(m))));
  lose(tr("unexpected %1 in the handshake").arg(q(messageTypeName(messageTypeOf(m)))));
}

void ControllerLink::established(const Welcome& w) {
  welcome_ = w;
  watchdogMs_ = static_cast<int>(w.watchdogTimeoutMs);
  state_ = w.state;
  reason_.reset();
  stateCycle_ = 0;
  columnMap_.assign(w.traceColumns.size(), -1);
  cycleColumn_ = -1;
  const auto& names = traceColumnNames();
  for (size_t i = 0; i < w.traceColumns.size(); ++i) {
    for (int c = 0; c < kNumCols; ++c)
      if (w.traceColumns[i] == names[static_cast<size_t>(c)]) columnMap_[i] = c;
    if (w.traceColumns[i] == "t") cycleColumn_ = static_cast<int>(i);
  }
  ++sessions_;
  attempt_ = 0;
  lastError_.clear();
  heartbeat_->start(static_cast<int>(w.heartbeatPeriodMs));
  setStatus(Status::Connected);
  onHeartbeat();
  emit logMessage(tr("connected to %1, robot %2 (%3), Ts = %4 ms, state %5")
                      .arg(q(w.serverName), q(w.robot.id), q(w.robot.plant))
                      .arg(w.sampleTime * 1e3, 0, 'g', 4)
                      .arg(q(controllerStateName(w.state))),
                  false);
  emit controllerStateChanged();
  requestParams();
  if (settings_.decimation > 0) setDecimation(settings_.decimation);
  probeClock_.start();
  probeSeq_ = send(GetState{});
  track(*probeSeq_, MessageType::kGetState, kRequestTimeoutMs);
}

void ControllerLink::handle(const Message& m, std::uint32_t seq) {
  if (const auto* hb = std::get_if<Heartbeat>(&m)) {
    peerSentNs_ = hb->sentNs;
    return;
  }
  if (const auto* t = std::get_if<Telemetry>(&m)) {
    onTelemetry(*t);
    return;
  }
  if (const auto* s = std::get_if<State>(&m)) {
    auto it = pending_.find(s->requestSeq);
    if (it != pending_.end()) {
      if (probeSeq_ && *probeSeq_ == s->requestSeq) {
        rttLast_ = it->second.sent.nsecsElapsed() / 1e6;
        rtts_.push_back(rttLast_);
        if (rtts_.size() > 20) rtts_.pop_front();
        probeSeq_.reset();
      }
      pending_.erase(it);
    }
    const bool changed = !state_ || *state_ != s->state || s->reason != StateReason::kReport;
    if (s->reason == StateReason::kReport && state_ && *state_ != s->state) {
      // A change we did not see (a lost STATE): the old reason and cycle no longer hold.
      reason_.reset();
      stateCycle_ = s->cycle;
    }
    state_ = s->state;
    if (s->reason != StateReason::kReport) {
      reason_ = s->reason;
      stateCycle_ = s->cycle;
      emit logMessage(tr("controller: %1 → %2 (%3) at cycle %4")
                          .arg(q(controllerStateName(s->previous)),
                               q(controllerStateName(s->state)), q(stateReasonName(s->reason)))
                          .arg(s->cycle),
                      false);
    }
    if (changed) emit controllerStateChanged();
    emit statsChanged();
    return;
  }
  if (const auto* a = std::get_if<ParamsAccepted>(&m)) {
    pending_.erase(a->requestSeq);
    if (!uploadSeq_ || *uploadSeq_ != a->requestSeq) return;
    uploadSeq_.reset();
    uploadResult_.hash = a->hash;
    uploadResult_.appliedCycle = a->appliedCycle;
    if (a->hash != uploadHash_) {
      UploadResult r = uploadResult_;
      r.message = tr("the controller accepted a different set: hash %1…, sent %2…")
                      .arg(q(a->hash.substr(0, 12)), q(uploadHash_.substr(0, 12)));
      finishUpload(r);
      requestParams();  // what does it run, then?
      return;
    }
    const std::uint32_t getSeq = send(GetParams{});
    verifySeq_ = getSeq;
    track(getSeq, MessageType::kGetParams, kRequestTimeoutMs);
    return;
  }
  if (const auto* r = std::get_if<ParamsRejected>(&m)) {
    pending_.erase(r->requestSeq);
    if (!uploadSeq_ || *uploadSeq_ != r->requestSeq) return;
    uploadSeq_.reset();
    UploadResult res;
    res.ok = false;
    for (const auto& v : r->violations) {
      res.violations << (v.field.empty() ? q(v.message)
                                         : q(v.field) + QStringLiteral(": ") + q(v.message));
      res.fields << q(v.field);
    }
    res.message = tr("the controller refused the set (%n violation(s))", nullptr,
                     static_cast<int>(r->violations.size()));
    finishUpload(res);
    return;
  }
  if (const auto* p = std::get_if<Params>(&m)) {
    pending_.erase(p->requestSeq);
    onParams(*p);
    return;
  }
  if (const auto* s = std::get_if<Subscribed>(&m)) {
    pending_.erase(s->requestSeq);
    if (subscribeSeq_ && *subscribeSeq_ == s->requestSeq) subscribeSeq_.reset();
    lostBefore_ += gap_.rowsLost();
    receivedBefore_ += gap_.rowsReceived();
    gap_.reset();
    decimation_ = s->decimation;
    emit statsChanged();
    return;
  }
  if (const auto* e = std::get_if<ErrorMessage>(&m)) {
    auto it = pending_.find(e->requestSeq);
    const QString text = q(e->text);
    if (it != pending_.end()) {
      const MessageType type = it->second.type;
      pending_.erase(it);
      if ((uploadSeq_ && *uploadSeq_ == e->requestSeq) ||
          (verifySeq_ && *verifySeq_ == e->requestSeq)) {
        uploadSeq_.reset();
        verifySeq_.reset();
        UploadResult r;
        r.message = tr("upload failed: %1").arg(text);
        finishUpload(r);
      } else if (type == MessageType::kArm || type == MessageType::kStart ||
                 type == MessageType::kStop || type == MessageType::kResetFault ||
                 type == MessageType::kDisarm) {
        emit commandRefused(text);
        emit logMessage(text, true);
      } else {
        emit logMessage(tr("controller error: %1").arg(text), true);
      }
    } else {
      emit logMessage(tr("controller error %1: %2").arg(q(errorCodeName(e->code)), text), true);
    }
    if (e->fatal) lose(tr("the controller closed the link: %1").arg(text));
    return;
  }
  if (const auto* b = std::get_if<Bye>(&m)) {
    lose(tr("the controller said BYE%1")
             .arg(b->text.empty() ? QString() : QStringLiteral(": ") + q(b->text)));
    return;
  }
  // A valid message that a server must not send (HELLO, SET_PARAMS, ...): non-fatal, counted.
  onFrameError(FrameError{ErrorCode::kUnexpectedMessage,
                          "unexpected " + std::string(messageTypeName(messageTypeOf(m))) +
                              " from the server",
                          0, false},
               seq);
}

void ControllerLink::onParams(const Params& p) {
  const bool verifying = verifySeq_ && *verifySeq_ == p.requestSeq;
  if (verifying) verifySeq_.reset();
  const bool selfConsistent = sha256Hex(p.json) == p.hash;
  if (!selfConsistent)
    emit logMessage(
        tr("the controller's PARAMS text does not match its hash %1…").arg(q(p.hash.substr(0, 12))),
        true);
  ctlJson_ = p.json;
  ctlHash_ = p.hash;
  try {
    ctlParams_ = std::make_unique<ParamSet>(paramsFromText(p.json, "the controller's set"));
  } catch (const std::exception& ex) {
    ctlParams_.reset();
    emit logMessage(tr("the controller's set is not one this studio reads: %1")
                        .arg(QString::fromUtf8(ex.what())),
                    true);
  }
  emit controllerParamsChanged();
  if (!verifying) return;
  UploadResult r = uploadResult_;
  if (!selfConsistent || p.hash != uploadHash_) {
    r.ok = false;
    r.message = tr("read back a different set: hash %1…, sent %2…")
                    .arg(q(p.hash.substr(0, 12)), q(uploadHash_.substr(0, 12)));
  } else {
    const auto diffs = diffJson(nlohmann::json::parse(uploadJson_), nlohmann::json::parse(p.json));
    if (!diffs.empty()) {
      r.ok = false;
      r.message = tr("read back with the same hash but %1 different values (first: %2)")
                      .arg(diffs.size())
                      .arg(q(diffs.front().path));
    } else {
      r.ok = true;
      r.message = tr("in force from cycle %1, hash %2…, read back identical")
                      .arg(r.appliedCycle)
                      .arg(q(p.hash.substr(0, 12)));
    }
  }
  finishUpload(r);
}

void ControllerLink::finishUpload(UploadResult r) {
  uploadSeq_.reset();
  verifySeq_.reset();
  emit logMessage(
      r.message +
          (r.violations.isEmpty() ? QString() : QStringLiteral(": ") + r.violations.join("; ")),
      !r.ok);
  emit uploadFinished(r);
}

void ControllerLink::onTelemetry(const Telemetry& t) {
  if (const auto g = gap_.observe(t)) {
    if (g->backwards)
      emit logMessage(
          tr("telemetry went backwards: row %1 came, %2 was due").arg(g->received).arg(g->expected),
          true);
  }
  batch_.clear();
  batch_.reserve(t.rowCount);
  const double Ts = sampleTime();
  const size_t cols = std::min<size_t>(t.columnCount, columnMap_.size());
  for (std::uint16_t i = 0; i < t.rowCount; ++i) {
    const auto row = t.row(i);
    TelemetrySample s;
    s.rowSeq = t.firstRowSeq + i;
    s.row.fill(std::numeric_limits<double>::quiet_NaN());
    for (size_t c = 0; c < cols; ++c)
      if (columnMap_[c] >= 0) s.row[static_cast<size_t>(columnMap_[c])] = row[c];
    if (cycleColumn_ >= 0 && static_cast<size_t>(cycleColumn_) < row.size() && Ts > 0) {
      const double tc = row[static_cast<size_t>(cycleColumn_)];
      if (std::isfinite(tc) && tc >= 0 && tc < 1e12)
        s.cycle = static_cast<std::uint64_t>(std::llround(tc / Ts));
    }
    batch_.push_back(s);
    if (recorder_) {
      QByteArray line = QByteArray::number(static_cast<qulonglong>(s.rowSeq));
      char buf[32];
      for (size_t c = 0; c < row.size(); ++c) {
        std::snprintf(buf, sizeof buf, ",%.17g", row[c]);
        line += buf;
      }
      line += '\n';
      try {
        recorder_->file.write(std::string_view(line.constData(), line.size()));
        ++recorder_->rows;
      } catch (const std::exception& e) {
        const QString why = tr("recording: writing %1 failed: %2 (the recording is dropped, the "
                               "previous file, if any, is kept)")
                                .arg(recorder_->path, QString::fromLocal8Bit(e.what()));
        recorder_.reset();
        emit logMessage(why, true);
      }
    }
  }
  if (!batch_.empty()) last_ = batch_.back();
  emit telemetryReceived();
}

void ControllerLink::onTick() {
  if (status_ == Status::Connecting && phaseClock_.elapsed() > kConnectTimeoutMs) {
    lose(tr("no answer from %1:%2 within %3 s")
             .arg(settings_.host)
             .arg(settings_.port)
             .arg(kConnectTimeoutMs / 1000));
    return;
  }
  if (status_ == Status::Handshake && phaseClock_.elapsed() > kHandshakeTimeoutMs) {
    lose(tr("no WELCOME within %1 s").arg(kHandshakeTimeoutMs / 1000));
    return;
  }
  if (status_ != Status::Connected) return;
  // After a stall of the GUI thread, frames may be waiting in the socket: read them before
  // judging the watchdog and the requests.
  if (rxClock_.elapsed() > watchdogMs_ / 2 || !pending_.empty()) {
    socket_->waitForReadyRead(0);
    if (status_ != Status::Connected) return;
  }
  if (rxClock_.elapsed() > watchdogMs_) {
    sendError(ErrorCode::kWatchdogTimeout, true, kNoRequest,
              "studio: no frame from the controller within " + std::to_string(watchdogMs_) + " ms");
    lose(tr("no frame from the controller within %1 ms (watchdog)").arg(watchdogMs_));
    return;
  }
  for (const auto& [seq, pd] : pending_) {
    if (pd.sent.elapsed() > pd.timeoutMs) {
      lose(tr("no answer to %1 within %2 s")
               .arg(q(messageTypeName(pd.type)))
               .arg(pd.timeoutMs / 1000.0));
      return;
    }
  }
  if (!probeSeq_ && probeClock_.elapsed() >= kProbePeriodMs) {
    probeClock_.start();
    const std::uint32_t seq = send(GetState{});
    probeSeq_ = seq;
    track(seq, MessageType::kGetState, kRequestTimeoutMs);
  }
}

double ControllerLink::rttMedianMs() const {
  if (rtts_.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v(rtts_.begin(), rtts_.end());
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double ControllerLink::rttMinMs() const {
  return rtts_.empty() ? std::numeric_limits<double>::quiet_NaN()
                       : *std::min_element(rtts_.begin(), rtts_.end());
}
double ControllerLink::rttMaxMs() const {
  return rtts_.empty() ? std::numeric_limits<double>::quiet_NaN()
                       : *std::max_element(rtts_.begin(), rtts_.end());
}

bool ControllerLink::controllerRuns(const ParamSet& p) const {
  if (ctlHash_.empty()) return false;
  const Decoded<std::string> h = parameterSetHash(toJson(p).dump());
  return h && h.value() == ctlHash_;
}

QStringList ControllerLink::columnNames() const {
  QStringList out;
  if (welcome_)
    for (const auto& c : welcome_->traceColumns) out << q(c);
  return out;
}

}  // namespace fivebar::ui
