#include "ui/link/controller_link.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/param_files.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/client_session.hpp"
#include "core/params/param_json.hpp"
#include "ui/atomic_save.h"
#include "ui/link/link_worker.h"

namespace fivebar::ui {

namespace {

using namespace fivebar::link;

QString q(const std::string& s) {
  return QString::fromStdString(s);
}
QString q(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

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

ControllerLink::ControllerLink(QObject* parent) : QObject(parent) {
  std::fill(std::begin(rtt_), std::end(rtt_), std::numeric_limits<double>::quiet_NaN());
  thread_ = new QThread(this);
  thread_->setObjectName(QStringLiteral("controller link"));
  worker_ = new LinkWorker(this);
  worker_->moveToThread(thread_);
  thread_->start();
}

ControllerLink::~ControllerLink() {
  // Nothing may reach the (half-destroyed) receivers of our signals from here on.
  blockSignals(true);
  if (recorder_) stopRecording();
  // BYE and close on the link's thread, then the worker goes with its thread.
  LinkWorker* w = worker_;
  QMetaObject::invokeMethod(
      w,
      [w] {
        w->shutdown();
        delete w;
      },
      Qt::BlockingQueuedConnection);
  thread_->quit();
  thread_->wait();
}

template <typename F>
void ControllerLink::post(F&& f) {
  QMetaObject::invokeMethod(worker_, std::forward<F>(f), Qt::QueuedConnection);
}

bool ControllerLink::connectTo(const LinkSettings& settings) {
  ClientConfig probe;
  probe.secret = settings.secret.toStdString();
  probe.clientName = settings.clientName.toStdString();
  if (const auto bad = checkClientConfig(probe)) {
    lastError_ = q(*bad);
    emit logMessage(lastError_, true);
    return false;
  }
  if (settings.host.trimmed().isEmpty()) {
    lastError_ = tr("host: expected a name or an address, got nothing");
    emit logMessage(lastError_, true);
    return false;
  }
  if (uploading_) {
    uploading_ = false;
    UploadResult r;
    r.message = tr("upload not confirmed: reconnecting");
    emit uploadFinished(r);
  }
  settings_ = settings;
  settings_.decimation = std::clamp(settings_.decimation, 0, 65535);
  const quint64 gen = ++generation_;
  sessions_ = 0;
  attempt_ = 1;
  retrying_ = false;
  rowsReceived_ = rowsLost_ = 0;
  decimation_ = 0;
  role_ = LinkRole{};
  lastError_.clear();
  status_ = Status::Connecting;
  LinkWorker* w = worker_;
  const LinkSettings st = settings_;
  post([w, st, gen] { w->connectTo(st, gen); });
  emit statusChanged(status_);
  emit statsChanged();
  return true;
}

void ControllerLink::disconnectFrom() {
  const quint64 gen = ++generation_;
  LinkWorker* w = worker_;
  post([w, gen] { w->disconnectFrom(gen); });
  if (uploading_) {
    uploading_ = false;
    UploadResult r;
    r.message = tr("upload not confirmed: disconnected");
    emit uploadFinished(r);
  }
  retrying_ = false;
  decimation_ = 0;
  role_ = LinkRole{};
  if (status_ != Status::Disconnected) {
    status_ = Status::Disconnected;
    emit statusChanged(status_);
  }
  emit statsChanged();
}

void ControllerLink::apply(const LinkUpdate& u) {
  if (u.generation != generation_) return;  // from before the latest connectTo/disconnectFrom
  using K = LinkUpdate::Kind;
  switch (u.kind) {
    case K::kStatus: {
      const auto s = static_cast<Status>(u.status);
      lastError_ = u.text;
      if (u.welcome) welcome_ = u.welcome;
      sessions_ = u.sessions;
      attempt_ = u.attempt;
      retrying_ = u.retrying;
      retryAt_ = u.retryAt;
      if (s != Status::Connected) {
        decimation_ = 0;
        if (role_.supported) {
          role_ = LinkRole{};
          emit roleChanged();
        }
      }
      if (s != status_) {
        status_ = s;
        emit statusChanged(s);
      }
      emit statsChanged();
      return;
    }
    case K::kState: {
      const bool report = !u.logTransition;
      const bool changed = !state_ || *state_ != *u.state || !report;
      if (!u.reason) {
        reason_.reset();
        stateCycle_ = u.stateCycle;
      } else {
        reason_ = u.reason;
        stateCycle_ = u.stateCycle;
      }
      state_ = u.state;
      if (!u.text.isEmpty()) emit logMessage(u.text, false);
      if (changed) emit controllerStateChanged();
      emit statsChanged();
      return;
    }
    case K::kParams: {
      ctlJson_ = u.paramsJson;
      ctlHash_ = u.paramsHash;
      try {
        ctlParams_ = std::make_unique<ParamSet>(paramsFromText(ctlJson_, "the controller's set"));
      } catch (const std::exception& ex) {
        ctlParams_.reset();
        emit logMessage(tr("the controller's set is not one this studio reads: %1")
                            .arg(QString::fromUtf8(ex.what())),
                        true);
      }
      emit controllerParamsChanged();
      return;
    }
    case K::kUpload:
      uploading_ = false;
      emit uploadFinished(u.upload);
      return;
    case K::kRefused:
      emit commandRefused(u.text);
      return;
    case K::kTelemetry:
      batch_ = u.rows;
      if (!batch_.empty()) last_ = batch_.back();
      if (recorder_) record(u);
      emit telemetryReceived();
      return;
    case K::kLog:
      emit logMessage(u.text, u.error);
      return;
    case K::kRole:
      role_ = u.role;
      emit roleChanged();
      return;
    case K::kStats:
      std::copy(std::begin(u.rtt), std::end(u.rtt), std::begin(rtt_));
      rowsReceived_ = u.rowsReceived;
      rowsLost_ = u.rowsLost;
      decimation_ = u.decimation;
      emit statsChanged();
      return;
  }
}

void ControllerLink::record(const LinkUpdate& u) {
  if (u.rawColumns == 0) return;
  char buf[32];
  for (size_t i = 0; i < u.rows.size(); ++i) {
    QByteArray line = QByteArray::number(static_cast<qulonglong>(u.rows[i].rowSeq));
    for (size_t c = 0; c < u.rawColumns && i * u.rawColumns + c < u.raw.size(); ++c) {
      std::snprintf(buf, sizeof buf, ",%.17g", u.raw[i * u.rawColumns + c]);
      line += buf;
    }
    line += '\n';
    try {
      recorder_->file.write(std::string_view(line.constData(), line.size()));
    } catch (const std::exception& e) {
      const QString why = tr("recording: writing %1 failed: %2 (the recording is dropped, the "
                             "previous file, if any, is kept)")
                              .arg(recorder_->path, QString::fromLocal8Bit(e.what()));
      recorder_.reset();
      emit logMessage(why, true);
      return;
    }
    ++recorder_->rows;
  }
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
      if (!retrying_) return tr("lost: %1").arg(lastError_);
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                          retryAt_ - std::chrono::steady_clock::now())
                          .count();
      const double left = static_cast<double>(std::max<long long>(0, ms)) / 1000.0;
      return tr("lost: %1; reconnecting in %2 s (attempt %3)")
          .arg(lastError_)
          .arg(left, 0, 'f', 1)
          .arg(attempt_ + 1);
    }
  }
  return {};
}

QString ControllerLink::roleText() const {
  if (status_ != Status::Connected || !role_.supported) return {};
  if (role_.inControl) return tr("in control");
  if (role_.held && role_.holderSessionId != 0)
    return tr("observer — session %1 holds control").arg(role_.holderSessionId);
  return tr("observer");
}

// ---------------------------------------------------------------- requests

bool ControllerLink::takeControl() {
  return requestControl(true);
}

bool ControllerLink::releaseControl() {
  return requestControl(false);
}

bool ControllerLink::requestControl(bool take) {
  if (status_ != Status::Connected) {
    lastError_ = tr("CONTROL: expected a connected controller, got %1").arg(statusName(status_));
    return false;
  }
  LinkWorker* w = worker_;
  post([w, take] { w->control(take); });
  return true;
}

bool ControllerLink::upload(const ParamSet& p) {
  if (status_ != Status::Connected) {
    lastError_ = tr("upload: expected a connected controller, got %1").arg(statusName(status_));
    return false;
  }
  if (uploading_) {
    lastError_ = tr("upload: the previous upload is not confirmed yet");
    return false;
  }
  // The controller never opens a path named by a client: a file scenario travels inline.
  std::string json;
  try {
    json = toJson(withScenarioInlined(p)).dump();
  } catch (const std::exception& ex) {
    lastError_ =
        tr("upload: the scenario file could not be inlined: %1").arg(QString::fromUtf8(ex.what()));
    return false;
  }
  uploading_ = true;
  LinkWorker* w = worker_;
  post([w, json = std::move(json)]() mutable { w->upload(std::move(json)); });
  return true;
}

void ControllerLink::requestParams() {
  if (status_ != Status::Connected) return;
  LinkWorker* w = worker_;
  post([w] { w->requestParams(); });
}

bool ControllerLink::sendCommand(MessageType command) {
  if (status_ != Status::Connected) {
    lastError_ = tr("%1: expected a connected controller, got %2")
                     .arg(q(messageTypeName(command)), statusName(status_));
    return false;
  }
  switch (command) {
    case MessageType::kArm:
    case MessageType::kStart:
    case MessageType::kStop:
    case MessageType::kDisarm:
    case MessageType::kResetFault:
      break;
    default:
      return false;
  }
  LinkWorker* w = worker_;
  post([w, command] { w->command(command); });
  return true;
}

void ControllerLink::setDecimation(int decimation) {
  settings_.decimation = std::clamp(decimation, 0, 65535);
  LinkWorker* w = worker_;
  const int d = settings_.decimation;
  post([w, d] { w->subscribe(d); });
}

bool ControllerLink::controllerRuns(const ParamSet& p) const {
  if (ctlHash_.empty()) return false;
  std::string json;
  try {
    json = toJson(p.scenario.file.empty() ? p : withScenarioInlined(p)).dump();
  } catch (const std::exception&) {
    return false;
  }
  const Decoded<std::string> h = parameterSetHash(json);
  return h && h.value() == ctlHash_;
}

QStringList ControllerLink::columnNames() const {
  QStringList out;
  if (welcome_)
    for (const auto& c : welcome_->traceColumns) out << q(c);
  return out;
}

}  // namespace fivebar::ui
