#pragma once
// The studio's end of the controller link (docs/link-protocol.md, protocol 1.1). The protocol
// is core/link's ClientSession (handshake with the secret's challenge and response and the
// server's proof checked, heartbeats and watchdog, upload and read-back, telemetry gaps,
// round-trip statistics, CONTROL); the socket, the timers and the reconnection are a
// LinkWorker on a thread of its own (ui/link/link_worker.h), so that a stalled GUI thread
// never stops the heartbeats and never trips the controller's watchdog.
//
// ControllerLink is the GUI thread's face of it: its getters answer from a copy of the
// worker's state that queued updates bring, in the order the worker saw them; its requests
// are queued to the worker. Telemetry recording to CSV runs here, on the GUI thread (a stall
// delays rows, it loses none).

#include <QByteArray>
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QStringList>
#include <QThread>
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/link/controller_state.hpp"
#include "core/link/message.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/trace.hpp"

namespace fivebar::ui {

class LinkWorker;

struct LinkSettings {
  QString host = QStringLiteral("127.0.0.1");
  quint16 port = link::kDefaultPort;
  /// Shared secret; empty: no authentication (a controller that asks for one is refused).
  QByteArray secret;
  /// Reconnect after a loss (not after a refusal: wrong secret, other protocol version).
  bool reconnect = true;
  /// Proposed heartbeat period and watchdog timeout (the controller's WELCOME decides).
  int heartbeatMs = 100;
  int watchdogMs = 500;
  /// Telemetry decimation: 1 = every cycle (4 kHz), 0 = no telemetry.
  int decimation = 4;
  QString clientName = QStringLiteral("fivebar-studio 0.1.0");
};

/// One telemetry row: the row sequence number, the controller cycle and the trace columns of
/// core/sim/trace.hpp (those the controller does not send are NaN).
struct TelemetrySample {
  std::uint64_t rowSeq = 0;
  std::uint64_t cycle = 0;
  Trace::Row row;
};

/// A parameter upload's outcome.
struct UploadResult {
  bool ok = false;
  /// "in force from cycle 123456, hash 9f2c…, read back identical", or why not.
  QString message;
  /// PARAMS_REJECTED: one line per violation, "field: message".
  QStringList violations;
  /// The fields of the violations, for marking them in the parameter panel.
  QStringList fields;
  std::string hash;
  std::uint64_t appliedCycle = 0;
};

/// The session's role under protocol 1.1 (CONTROL): who may upload, ARM, START.
struct LinkRole {
  /// The controller knows roles (WELCOME protocol_minor >= 1 and the "control" capability).
  bool supported = false;
  bool inControl = false;
  /// Some session holds control, and which (0: none or not known).
  bool held = false;
  std::uint32_t holderSessionId = 0;
  /// This session's id (WELCOME session_id; 0 if not given).
  std::uint32_t sessionId = 0;
};

/// What the worker tells the GUI thread (internal to ControllerLink and LinkWorker).
struct LinkUpdate {
  enum class Kind {
    kStatus,     // status, lastError, welcome, sessions, attempt, retry
    kState,      // state, reason, stateCycle (the controller changed state or reported it)
    kParams,     // paramsJson, paramsHash
    kUpload,     // upload
    kRefused,    // text
    kTelemetry,  // rows
    kLog,        // text, error
    kRole,       // role
    kStats,      // rtt, rows counters, decimation
  };
  Kind kind = Kind::kStats;
  quint64 generation = 0;
  int status = 0;
  QString text;
  bool error = false;
  std::optional<link::Welcome> welcome;
  int sessions = 0;
  int attempt = 0;
  bool retrying = false;
  std::chrono::steady_clock::time_point retryAt{};
  std::optional<link::ControllerState> state;
  std::optional<link::StateReason> reason;
  std::uint64_t stateCycle = 0;
  bool logTransition = false;
  link::ControllerState previous = link::ControllerState::kIdle;
  std::string paramsJson, paramsHash;
  UploadResult upload;
  std::vector<TelemetrySample> rows;
  /// The frame's values as they came (all WELCOME columns, row-major), for recording.
  std::vector<double> raw;
  std::size_t rawColumns = 0;
  LinkRole role;
  double rtt[4] = {0, 0, 0, 0};  // last, min, median, max (NaN before the first)
  std::uint64_t rowsReceived = 0, rowsLost = 0;
  int decimation = 0;
};

class ControllerLink : public QObject {
  Q_OBJECT

 public:
  enum class Status { Disconnected, Connecting, Handshake, Connected, Lost };
  Q_ENUM(Status)

  explicit ControllerLink(QObject* parent = nullptr);
  ~ControllerLink() override;

  /// Connects (or reconnects with new settings). A secret shorter than 16 bytes is refused
  /// here, before anything is sent, with the reason in lastError().
  bool connectTo(const LinkSettings& settings);
  /// Says BYE and closes; no reconnection.
  void disconnectFrom();

  Status status() const { return status_; }
  /// Lost, with a reconnection scheduled.
  bool reconnecting() const { return status_ == Status::Lost && retrying_; }
  static QString statusName(Status s);
  /// One line for the panel: "connected to …", "lost: …; reconnecting in 1.0 s (attempt 3)".
  QString statusText() const;
  /// The last error of the link (refusals, losses, protocol errors), empty if none.
  QString lastError() const { return lastError_; }
  const LinkSettings& settings() const { return settings_; }
  /// WELCOME of the current (or last) session.
  const std::optional<link::Welcome>& welcome() const { return welcome_; }
  std::optional<link::ControllerState> controllerState() const { return state_; }
  std::optional<link::StateReason> controllerReason() const { return reason_; }
  /// Cycle at which the controller entered its current state.
  std::uint64_t stateCycle() const { return stateCycle_; }
  /// Controller sample time from WELCOME (s); 0 before the first.
  double sampleTime() const { return welcome_ ? welcome_->sampleTime : 0.0; }

  /// Round trip of a GET_STATE (ms), timed on the link's thread: the latest and the median,
  /// smallest and largest of the last 20; NaN before the first answer.
  double rttMs() const { return rtt_[0]; }
  double rttMinMs() const { return rtt_[1]; }
  double rttMedianMs() const { return rtt_[2]; }
  double rttMaxMs() const { return rtt_[3]; }
  /// Telemetry rows received and lost (gaps in the row sequence), counted from connectTo()
  /// over every subscription and reconnection since; the decimation in force (0: none).
  std::uint64_t rowsReceived() const { return rowsReceived_; }
  std::uint64_t rowsLost() const { return rowsLost_; }
  int decimationInForce() const { return decimation_; }
  /// Connections made since connectTo() (1 after the first WELCOME, 2 after a reconnection).
  int sessions() const { return sessions_; }

  /// Protocol 1.1 roles: whether this studio is in control, or an observer (and who holds it).
  const LinkRole& role() const { return role_; }
  /// "in control", "observer — session 2 holds control", "observer", or "" (no roles).
  QString roleText() const;
  /// CONTROL take / release (the answer comes as roleChanged() or a log line).
  bool takeControl();
  bool releaseControl();

  /// The controller's active set (PARAMS), once read: canonical JSON text and its hash.
  const std::string& controllerParamsJson() const { return ctlJson_; }
  const std::string& controllerParamsHash() const { return ctlHash_; }
  /// The controller's active set parsed, null if not read or not a valid set for this studio.
  const ParamSet* controllerParams() const { return ctlParams_.get(); }
  /// Whether the controller runs exactly `p` (same hash of the canonical JSON).
  bool controllerRuns(const ParamSet& p) const;

  /// Uploads the whole set (a file scenario inlined first: the controller opens no file),
  /// taking control first if this session is an observer, then reads it back (GET_PARAMS) and
  /// checks the hash and the values; uploadFinished() tells. False (with lastError) when not
  /// connected or an upload is in flight.
  bool upload(const ParamSet& p);
  bool uploading() const { return uploading_; }
  void requestParams();
  /// The state commands (ARM, START, STOP, DISARM, RESET_FAULT); refusals come as
  /// commandRefused(). ARM, START and RESET_FAULT take control first if this session is an
  /// observer; STOP and DISARM are emergency actions any session may send.
  bool sendCommand(link::MessageType command);
  /// SUBSCRIBE with a new decimation (0: UNSUBSCRIBE).
  void setDecimation(int decimation);

  /// The rows of the latest TELEMETRY frame (valid during telemetryReceived()).
  const std::vector<TelemetrySample>& latestRows() const { return batch_; }
  /// The latest row received, if any.
  const std::optional<TelemetrySample>& lastSample() const { return last_; }
  /// Column names of the session (WELCOME), for recording.
  QStringList columnNames() const;

  /// Records every telemetry row to CSV (header: row_seq then the WELCOME columns, full
  /// precision), through the core's atomic writer (core/io/atomic_file.hpp): the rows go to an
  /// unnamed temporary in the target's directory that becomes path when the recording stops,
  /// so a crash never leaves a half file, under the final name or any other. A symlink is
  /// written through and kept; a read-only or non-regular target is refused here.
  bool startRecording(const QString& path, QString* error = nullptr);
  /// Stops and commits; returns the rows written (-1 if not recording or the commit failed).
  long stopRecording(QString* error = nullptr);
  bool recording() const { return recorder_ != nullptr; }
  QString recordingPath() const;
  long recordedRows() const;

  /// The thread the socket and the session run on (tests check it is not the GUI's).
  QThread* linkThread() const { return thread_; }

 signals:
  void statusChanged(fivebar::ui::ControllerLink::Status status);
  /// The controller changed state (or reported it); cycle: when it entered the state.
  void controllerStateChanged();
  /// PARAMS received: the controller's set is known (or changed).
  void controllerParamsChanged();
  void uploadFinished(const fivebar::ui::UploadResult& result);
  void commandRefused(const QString& text);
  void telemetryReceived();
  /// This session's role changed (protocol 1.1).
  void roleChanged();
  /// RTT, telemetry counters.
  void statsChanged();
  /// A line for the panel's log (errors of the controller, refusals, reconnections).
  void logMessage(const QString& text, bool error);

 private:
  friend class LinkWorker;
  /// Called on the GUI thread, in order, for each update the worker posted.
  void apply(const LinkUpdate& u);
  void record(const LinkUpdate& u);
  bool requestControl(bool take);
  template <typename F>
  void post(F&& f);

  LinkSettings settings_;
  QThread* thread_ = nullptr;
  LinkWorker* worker_ = nullptr;
  quint64 generation_ = 0;

  Status status_ = Status::Disconnected;
  QString lastError_;
  std::optional<link::Welcome> welcome_;
  int sessions_ = 0;
  int attempt_ = 0;
  bool retrying_ = false;
  std::chrono::steady_clock::time_point retryAt_{};
  std::optional<link::ControllerState> state_;
  std::optional<link::StateReason> reason_;
  std::uint64_t stateCycle_ = 0;
  LinkRole role_;
  double rtt_[4];
  std::uint64_t rowsReceived_ = 0, rowsLost_ = 0;
  int decimation_ = 0;
  bool uploading_ = false;

  std::string ctlJson_, ctlHash_;
  std::unique_ptr<ParamSet> ctlParams_;

  std::vector<TelemetrySample> batch_;
  std::optional<TelemetrySample> last_;

  struct Recorder;
  std::unique_ptr<Recorder> recorder_;
};

}  // namespace fivebar::ui
