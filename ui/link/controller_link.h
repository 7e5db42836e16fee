#pragma once
// The studio's end of the controller link (docs/link-protocol.md): a QTcpSocket client that
// speaks protocol version 1 through the codec of core/link. It handshakes (with challenge and
// response when a secret is given, and checks the server's proof), sends heartbeats and
// watches the controller's, measures the round-trip time with a GET_STATE every second,
// subscribes to telemetry and counts lost rows, uploads whole parameter sets and confirms them
// by reading them back with their hash, sends the state commands, and reconnects after a loss
// until told to disconnect.
//
// Everything runs on the thread that owns the object (the GUI thread): the socket is
// asynchronous, and a TELEMETRY frame at full rate is decoded in a few microseconds.

#include <QByteArray>
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QStringList>
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/link/controller_state.hpp"
#include "core/link/error_budget.hpp"
#include "core/link/frame_decoder.hpp"
#include "core/link/message.hpp"
#include "core/link/telemetry_gap.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/trace.hpp"

class QTcpSocket;
class QTimer;

namespace fivebar::ui {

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

class ControllerLink : public QObject {
  Q_OBJECT

 public:
  enum class Status { Disconnected, Connecting, Handshake, Connected, Lost };
  Q_ENUM(Status)

  explicit ControllerLink(QObject* parent = nullptr);
  ~ControllerLink() override;

  /// Connects (or reconnects with new settings). A secret shorter than 16 bytes is refused
  /// here, with the reason in lastError().
  bool connectTo(const LinkSettings& settings);
  /// Says BYE and closes; no reconnection.
  void disconnectFrom();

  Status status() const { return status_; }
  /// Lost, with a reconnection scheduled.
  bool reconnecting() const;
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

  /// Round trip of a GET_STATE (ms): the latest and the median of the last 20; NaN before the
  /// first answer.
  double rttMs() const { return rttLast_; }
  double rttMedianMs() const;
  /// Smallest and largest of the last 20 (the smallest is the network's; the others include
  /// the time the studio's event loop was busy).
  double rttMinMs() const;
  double rttMaxMs() const;
  /// Telemetry of the current subscription: rows received and rows lost (gaps in the row
  /// sequence), and the decimation in force (0: not subscribed).
  /// Both count from connectTo(), over every subscription and reconnection since.
  std::uint64_t rowsReceived() const { return gap_.rowsReceived() + receivedBefore_; }
  std::uint64_t rowsLost() const { return gap_.rowsLost() + lostBefore_; }
  int decimationInForce() const { return decimation_; }
  /// Connections made since connectTo() (1 after the first WELCOME, 2 after a reconnection).
  int sessions() const { return sessions_; }

  /// The controller's active set (PARAMS), once read: canonical JSON text and its hash.
  const std::string& controllerParamsJson() const { return ctlJson_; }
  const std::string& controllerParamsHash() const { return ctlHash_; }
  /// The controller's active set parsed, null if not read or not a valid set for this studio.
  const ParamSet* controllerParams() const { return ctlParams_.get(); }
  /// Whether the controller runs exactly `p` (same hash of the canonical JSON).
  bool controllerRuns(const ParamSet& p) const;

  /// Uploads the whole set (SET_PARAMS), then reads it back (GET_PARAMS) and checks the hash
  /// and the values; uploadFinished() tells. False (with lastError) when not connected or an
  /// upload is in flight.
  bool upload(const ParamSet& p);
  bool uploading() const { return uploadSeq_.has_value() || verifySeq_.has_value(); }
  void requestParams();
  /// The state commands (ARM, START, STOP, DISARM, RESET_FAULT); refusals come as
  /// commandRefused().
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

 signals:
  void statusChanged(fivebar::ui::ControllerLink::Status status);
  /// The controller changed state (or reported it); cycle: when it entered the state.
  void controllerStateChanged();
  /// PARAMS received: the controller's set is known (or changed).
  void controllerParamsChanged();
  void uploadFinished(const fivebar::ui::UploadResult& result);
  void commandRefused(const QString& text);
  void telemetryReceived();
  /// RTT, telemetry counters.
  void statsChanged();
  /// A line for the panel's log (errors of the controller, refusals, reconnections).
  void logMessage(const QString& text, bool error);

 private:
  void open();
  void onConnected();
  void onReadyRead();
  void onSocketClosed();
  void onTick();
  void onHeartbeat();
  void handle(const link::Message& m, std::uint32_t seq);
  void handleHandshake(const link::Message& m);
  void established(const link::Welcome& w);
  void onFrameError(const link::FrameError& e, std::uint32_t requestSeq = link::kNoRequest);
  /// The link is gone: close, show why, schedule a reconnection unless `final`.
  void lose(const QString& why, bool final = false);
  void setStatus(Status s);
  std::uint32_t send(const link::Message& m);
  /// A request in flight: answered within timeoutMs, or the link counts as failed.
  void track(std::uint32_t seq, link::MessageType type, int timeoutMs);
  void sendError(link::ErrorCode code, bool fatal, std::uint32_t requestSeq,
                 const std::string& text);
  void onTelemetry(const link::Telemetry& t);
  void onParams(const link::Params& p);
  void finishUpload(UploadResult r);
  void failPending(const QString& why);

  LinkSettings settings_;
  QTcpSocket* socket_ = nullptr;
  QTimer* tick_ = nullptr;       // 20 ms: watchdog, request timeouts, RTT probes
  QTimer* heartbeat_ = nullptr;  // P'
  QTimer* retry_ = nullptr;      // reconnection
  Status status_ = Status::Disconnected;
  bool wanted_ = false;  // the user wants a connection
  int attempt_ = 0;
  int sessions_ = 0;
  QString lastError_;
  QElapsedTimer phaseClock_;  // since connect / handshake start
  QElapsedTimer rxClock_;     // since the last good frame
  QElapsedTimer retryClock_;
  int retryDelayMs_ = 0;

  link::FrameDecoder decoder_;
  link::ErrorBudget budget_;
  std::uint32_t txSeq_ = 0;
  std::uint64_t peerSentNs_ = 0;
  link::Nonce clientNonce_{}, serverNonce_{};
  bool challenged_ = false;
  std::optional<link::Welcome> welcome_;
  int watchdogMs_ = 500;

  std::optional<link::ControllerState> state_;
  std::optional<link::StateReason> reason_;
  std::uint64_t stateCycle_ = 0;

  // requests in flight: sequence -> (what, when)
  struct Pending {
    link::MessageType type;
    QElapsedTimer sent;
    int timeoutMs;
  };
  std::map<std::uint32_t, Pending> pending_;
  std::optional<std::uint32_t> probeSeq_;
  QElapsedTimer probeClock_;
  double rttLast_;
  std::deque<double> rtts_;

  // upload
  std::optional<std::uint32_t> uploadSeq_, verifySeq_;
  std::string uploadJson_, uploadHash_;
  UploadResult uploadResult_;

  std::string ctlJson_, ctlHash_;
  std::unique_ptr<ParamSet> ctlParams_;

  // telemetry
  int decimation_ = 0;
  std::optional<std::uint32_t> subscribeSeq_;
  link::TelemetryGapDetector gap_;
  std::uint64_t lostBefore_ = 0;  // rows lost in earlier subscriptions of this connectTo()
  std::uint64_t receivedBefore_ = 0;
  std::vector<int> columnMap_;  // WELCOME column -> Col, -1 if unknown
  int cycleColumn_ = -1;        // the WELCOME column "t"
  std::vector<TelemetrySample> batch_;
  std::optional<TelemetrySample> last_;

  struct Recorder;
  std::unique_ptr<Recorder> recorder_;
};

}  // namespace fivebar::ui
