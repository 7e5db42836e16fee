#include "ui/link/link_worker.h"

#include <QTcpSocket>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <limits>

namespace fivebar::ui {

using namespace fivebar::link;
namespace ev = fivebar::link::client_event;

namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

constexpr int kTickMs = 10;
constexpr int kConnectTimeoutMs = 3000;
constexpr int kMaxRetryDelayMs = 2000;

}  // namespace

LinkWorker::LinkWorker(ControllerLink* gui) : gui_(gui) {
  socket_ = new QTcpSocket(this);
  tick_ = new QTimer(this);
  tick_->setInterval(kTickMs);
  tick_->setTimerType(Qt::PreciseTimer);
  retry_ = new QTimer(this);
  retry_->setSingleShot(true);
  connect(socket_, &QTcpSocket::connected, this, &LinkWorker::onConnected);
  connect(socket_, &QTcpSocket::readyRead, this, &LinkWorker::onReadyRead);
  connect(socket_, &QTcpSocket::disconnected, this, &LinkWorker::onSocketClosed);
  connect(socket_, &QTcpSocket::errorOccurred, this, &LinkWorker::onSocketError);
  connect(tick_, &QTimer::timeout, this, &LinkWorker::onTick);
  connect(retry_, &QTimer::timeout, this, &LinkWorker::open);
}

LinkWorker::~LinkWorker() = default;

bool LinkWorker::live() const {
  return session_ && (session_->phase() == ClientSession::Phase::kHandshake ||
                      session_->phase() == ClientSession::Phase::kEstablished);
}

// ---------------------------------------------------------------- updates to the GUI

void LinkWorker::post(LinkUpdate u) {
  u.generation = generation_;
  QMetaObject::invokeMethod(
      gui_, [g = gui_, u = std::move(u)] { g->apply(u); }, Qt::QueuedConnection);
}

void LinkWorker::postLog(const QString& text, bool error) {
  LinkUpdate u;
  u.kind = LinkUpdate::Kind::kLog;
  u.text = text;
  u.error = error;
  post(std::move(u));
}

void LinkWorker::postStats() {
  LinkUpdate u;
  u.kind = LinkUpdate::Kind::kStats;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  u.rtt[0] = u.rtt[1] = u.rtt[2] = u.rtt[3] = nan;
  u.rowsReceived = receivedBefore_;
  u.rowsLost = lostBefore_;
  if (session_) {
    u.rtt[0] = session_->rttLastMs();
    u.rtt[1] = session_->rttMinMs();
    u.rtt[2] = session_->rttMedianMs();
    u.rtt[3] = session_->rttMaxMs();
    u.rowsReceived += session_->telemetry().rowsReceived();
    u.rowsLost += session_->telemetry().rowsLost();
    u.decimation =
        session_->phase() == ClientSession::Phase::kEstablished ? session_->decimationInForce() : 0;
  }
  lastStats_ = now();
  post(std::move(u));
}

void LinkWorker::postRole() {
  LinkUpdate u;
  u.kind = LinkUpdate::Kind::kRole;
  if (session_) {
    u.role.supported = session_->rolesSupported();
    u.role.inControl = session_->inControl();
    u.role.held = session_->controlHeld();
    u.role.holderSessionId = session_->holderSessionId();
    u.role.sessionId = session_->sessionId();
  }
  post(std::move(u));
}

void LinkWorker::setStatus(Status s) {
  status_ = s;
  LinkUpdate u;
  u.kind = LinkUpdate::Kind::kStatus;
  u.status = static_cast<int>(s);
  u.text = lastError_;
  u.welcome = welcome_;
  u.sessions = sessions_;
  u.attempt = attempt_;
  u.retrying = retry_->isActive();
  u.retryAt = retryAt_;
  post(std::move(u));
}

// ---------------------------------------------------------------- requests from the GUI

void LinkWorker::connectTo(const LinkSettings& settings, quint64 generation) {
  sayBye("reconnecting with new settings");
  socket_->abort();
  session_.reset();
  generation_ = generation;
  settings_ = settings;
  wanted_ = true;
  attempt_ = 0;
  sessions_ = 0;
  receivedBefore_ = lostBefore_ = 0;
  lastError_.clear();
  welcome_.reset();
  retry_->stop();
  open();
}

void LinkWorker::disconnectFrom(quint64 generation) {
  generation_ = generation;
  wanted_ = false;
  retry_->stop();
  sayBye("disconnected by the user");
  tick_->stop();
  socket_->abort();
  session_.reset();
  setStatus(Status::Disconnected);
}

void LinkWorker::sayBye(const char* text) {
  if (!live()) return;
  session_->close(text);
  const Bytes out = session_->takeOutput();
  if (socket_->state() == QAbstractSocket::ConnectedState) {
    socket_->write(reinterpret_cast<const char*>(out.data()), static_cast<qint64>(out.size()));
    socket_->flush();
  }
}

void LinkWorker::shutdown() {
  wanted_ = false;
  retry_->stop();
  tick_->stop();
  sayBye("studio closed");
  socket_->disconnect(this);
  socket_->abort();
  session_.reset();
}

void LinkWorker::upload(std::string json) {
  if (!session_ || !session_->upload(std::move(json), now())) {
    LinkUpdate u;
    u.kind = LinkUpdate::Kind::kUpload;
    u.upload.message =
        session_ ? q(session_->lastRefusal()) : tr("upload: expected a connected controller");
    postLog(u.upload.message, true);
    post(std::move(u));
    return;
  }
  flush();
}

void LinkWorker::requestParams() {
  if (session_ && session_->requestParams(now())) flush();
}

void LinkWorker::command(MessageType c) {
  if (!session_ || !session_->command(c, now())) {
    const QString why = session_ ? q(session_->lastRefusal())
                                 : tr("%1: expected a connected controller")
                                       .arg(QString::fromUtf8(messageTypeName(c).data()));
    LinkUpdate u;
    u.kind = LinkUpdate::Kind::kRefused;
    u.text = why;
    post(std::move(u));
    postLog(why, true);
    return;
  }
  flush();
}

void LinkWorker::subscribe(int decimation) {
  settings_.decimation = std::clamp(decimation, 0, 65535);
  if (session_ && session_->phase() == ClientSession::Phase::kEstablished &&
      session_->subscribe(static_cast<std::uint16_t>(settings_.decimation), now()))
    flush();
}

void LinkWorker::control(bool take) {
  if (!session_) return;
  const bool sent = take ? session_->takeControl(now()) : session_->releaseControl(now());
  if (!sent) {
    postLog(q(session_->lastRefusal()), true);
    return;
  }
  flush();
}

// ---------------------------------------------------------------- the connection

void LinkWorker::open() {
  if (!wanted_) return;
  ++attempt_;
  socket_->abort();
  if (session_) {
    receivedBefore_ += session_->telemetry().rowsReceived();
    lostBefore_ += session_->telemetry().rowsLost();
  }
  session_.reset();
  connectStart_ = now();
  tick_->start();
  setStatus(Status::Connecting);
  socket_->connectToHost(settings_.host, settings_.port);
}

void LinkWorker::onConnected() {
  socket_->setSocketOption(QAbstractSocket::LowDelayOption, 1);  // TCP_NODELAY (section 2)
  ClientConfig c;
  c.clientName = settings_.clientName.toStdString();
  c.secret = settings_.secret.toStdString();
  c.heartbeatPeriodMs = static_cast<std::uint32_t>(std::clamp(settings_.heartbeatMs, 1, 60000));
  c.watchdogTimeoutMs = static_cast<std::uint32_t>(std::clamp(settings_.watchdogMs, 1, 60000));
  c.decimation = static_cast<std::uint16_t>(std::clamp(settings_.decimation, 0, 65535));
  session_ = std::make_unique<ClientSession>(std::move(c));
  setStatus(Status::Handshake);
  session_->start(now());
  flush();
}

void LinkWorker::onReadyRead() {
  const QByteArray data = socket_->readAll();
  if (!session_) return;
  session_->receive(std::string_view(data.constData(), static_cast<std::size_t>(data.size())),
                    now());
  flush();
}

void LinkWorker::onSocketClosed() {
  if (live()) {
    session_->transportClosed("the controller closed the connection");
    flush();
  } else if (status_ == Status::Connecting) {
    lose(tr("the controller closed the connection"));
  }
}

void LinkWorker::onSocketError() {
  if (status_ == Status::Connecting)
    lose(tr("cannot connect to %1:%2: %3")
             .arg(settings_.host)
             .arg(settings_.port)
             .arg(socket_->errorString()));
  else if (live() && socket_->state() != QAbstractSocket::ConnectedState)
    onSocketClosed();
}

void LinkWorker::onTick() {
  if (status_ == Status::Connecting &&
      now() - connectStart_ > std::chrono::milliseconds(kConnectTimeoutMs)) {
    lose(tr("no answer from %1:%2 within %3 s")
             .arg(settings_.host)
             .arg(settings_.port)
             .arg(kConnectTimeoutMs / 1000));
    return;
  }
  if (!session_) return;
  // Bytes already in the socket count before the watchdog is judged.
  if (socket_->bytesAvailable() > 0) onReadyRead();
  if (!session_) return;
  session_->tick(now());
  flush();
  if (session_ && now() - lastStats_ > std::chrono::milliseconds(250)) postStats();
}

void LinkWorker::lose(const QString& why, bool final) {
  if (status_ == Status::Disconnected || status_ == Status::Lost) return;
  const bool wasConnected = status_ == Status::Connected;
  status_ = Status::Lost;  // first: abort() below may emit disconnected() re-entrantly
  lastError_ = why;
  tick_->stop();
  socket_->abort();
  if (session_) {
    receivedBefore_ += session_->telemetry().rowsReceived();
    lostBefore_ += session_->telemetry().rowsLost();
    session_.reset();
  }
  if (final) wanted_ = false;
  if (wanted_ && settings_.reconnect) {
    // Quick first retry (a restarting controller), then 0.5, 1, 2, 2, ... s.
    retryDelayMs_ =
        wasConnected ? 250 : std::min(kMaxRetryDelayMs, 250 << std::clamp(attempt_, 0, 3));
    if (wasConnected) attempt_ = 0;
    retryAt_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(retryDelayMs_);
    retry_->start(retryDelayMs_);
  } else {
    wanted_ = false;
  }
  postStats();
  setStatus(final ? Status::Disconnected : Status::Lost);
  postLog(tr("link lost: %1").arg(why), true);
}

void LinkWorker::established(const Welcome& w) {
  welcome_ = w;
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
  setStatus(Status::Connected);
  postLog(tr("connected to %1, robot %2 (%3), Ts = %4 ms, state %5")
              .arg(q(w.serverName), q(w.robot.id), q(w.robot.plant))
              .arg(w.sampleTime * 1e3, 0, 'g', 4)
              .arg(q(std::string(controllerStateName(w.state)))),
          false);
  LinkUpdate u;
  u.kind = LinkUpdate::Kind::kState;
  u.state = w.state;
  post(std::move(u));
  postRole();
}

void LinkWorker::flush() {
  if (!session_) return;
  const Bytes out = session_->takeOutput();
  if (!out.empty() && socket_->state() == QAbstractSocket::ConnectedState)
    socket_->write(reinterpret_cast<const char*>(out.data()), static_cast<qint64>(out.size()));
  auto events = session_->takeEvents();
  bool stats = false;
  for (auto& e : events) {
    if (auto* est = std::get_if<ev::Established>(&e)) {
      established(est->welcome);
    } else if (auto* closed = std::get_if<ev::Closed>(&e)) {
      socket_->flush();
      lose(q(closed->why), closed->final);
      return;  // the session is gone
    } else if (auto* sc = std::get_if<ev::StateChanged>(&e)) {
      const State& st = sc->state;
      LinkUpdate u;
      u.kind = LinkUpdate::Kind::kState;
      u.state = st.state;
      u.previous = st.previous;
      u.reason = session_->controllerReason();
      u.stateCycle = session_->stateCycle();
      u.logTransition = st.reason != StateReason::kReport;
      if (u.logTransition)
        u.text = tr("controller: %1 → %2 (%3) at cycle %4")
                     .arg(q(std::string(controllerStateName(st.previous))),
                          q(std::string(controllerStateName(st.state))),
                          q(std::string(stateReasonName(st.reason))))
                     .arg(st.cycle);
      post(std::move(u));
      stats = true;
    } else if (auto* p = std::get_if<ev::ParamsChanged>(&e)) {
      LinkUpdate u;
      u.kind = LinkUpdate::Kind::kParams;
      u.paramsJson = std::move(p->params.json);
      u.paramsHash = std::move(p->params.hash);
      post(std::move(u));
    } else if (auto* up = std::get_if<ev::UploadFinished>(&e)) {
      LinkUpdate u;
      u.kind = LinkUpdate::Kind::kUpload;
      UploadResult& r = u.upload;
      r.ok = up->outcome.ok;
      r.message = q(up->outcome.message);
      r.hash = up->outcome.hash;
      r.appliedCycle = up->outcome.appliedCycle;
      for (const auto& v : up->outcome.violations) {
        r.violations << (v.field.empty() ? q(v.message)
                                         : q(v.field) + QStringLiteral(": ") + q(v.message));
        r.fields << q(v.field);
      }
      post(std::move(u));
    } else if (auto* r = std::get_if<ev::CommandRefused>(&e)) {
      LinkUpdate u;
      u.kind = LinkUpdate::Kind::kRefused;
      u.text = q(r->text);
      post(std::move(u));
    } else if (auto* t = std::get_if<ev::TelemetryRows>(&e)) {
      const Telemetry& f = t->frame;
      LinkUpdate u;
      u.kind = LinkUpdate::Kind::kTelemetry;
      u.rows.reserve(f.rowCount);
      const double Ts = welcome_ ? welcome_->sampleTime : 0.0;
      const size_t cols = std::min<size_t>(f.columnCount, columnMap_.size());
      for (std::uint16_t i = 0; i < f.rowCount; ++i) {
        const auto row = f.row(i);
        TelemetrySample s;
        s.rowSeq = f.firstRowSeq + i;
        s.row.fill(std::numeric_limits<double>::quiet_NaN());
        for (size_t c = 0; c < cols; ++c)
          if (columnMap_[c] >= 0) s.row[static_cast<size_t>(columnMap_[c])] = row[c];
        if (cycleColumn_ >= 0 && static_cast<size_t>(cycleColumn_) < row.size() && Ts > 0) {
          const double tc = row[static_cast<size_t>(cycleColumn_)];
          if (std::isfinite(tc) && tc >= 0 && tc < 1e12)
            s.cycle = static_cast<std::uint64_t>(std::llround(tc / Ts));
        }
        u.rows.push_back(s);
      }
      u.rawColumns = f.columnCount;
      u.raw = std::move(t->frame.values);
      post(std::move(u));
      stats = true;
    } else if (auto* sd = std::get_if<ev::Subscribed>(&e)) {
      receivedBefore_ += sd->rowsReceivedBefore;
      lostBefore_ += sd->rowsLostBefore;
      stats = true;
    } else if (auto* rc = std::get_if<ev::RoleChanged>(&e)) {
      const ControlState& cs = rc->state;
      postLog(cs.role == SessionRole::kController
                  ? tr("in control (session %1)").arg(session_->sessionId())
                  : (cs.held ? tr("observer: session %1 holds control").arg(cs.holderSessionId)
                             : tr("observer: no session holds control")),
              false);
      postRole();
    } else if (std::holds_alternative<ev::ControlRefused>(e)) {
      postRole();
    } else if (auto* l = std::get_if<ev::Log>(&e)) {
      postLog(q(l->text), l->error);
    }
  }
  if (stats) postStats();
}

}  // namespace fivebar::ui
