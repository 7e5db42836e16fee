#pragma once
// The socket side of ControllerLink, on the link's own thread: a QTcpSocket, a 10 ms tick and
// the reconnection timer around core/link's ClientSession, which does the protocol. It owns
// nothing of the GUI: what happens goes to ControllerLink as queued LinkUpdates, and the
// GUI's requests come as queued calls. A stalled GUI thread delays those, never the
// heartbeats, the watchdog or the answers to the controller.

#include <QObject>
#include <chrono>
#include <memory>
#include <vector>

#include "core/link/client_session.hpp"
#include "ui/link/controller_link.h"

class QTcpSocket;
class QTimer;

namespace fivebar::ui {

class LinkWorker : public QObject {
  Q_OBJECT

 public:
  /// `gui` receives the updates (on its own thread); it is not the parent.
  explicit LinkWorker(ControllerLink* gui);
  ~LinkWorker() override;

  // Called on the link's thread (queued from ControllerLink).
  void connectTo(const LinkSettings& settings, quint64 generation);
  void disconnectFrom(quint64 generation);
  void upload(std::string json);
  void requestParams();
  void command(link::MessageType command);
  void subscribe(int decimation);
  void control(bool take);
  /// BYE if connected, then close: the studio is closing.
  void shutdown();

 private:
  using Status = ControllerLink::Status;
  using TimePoint = link::ClientSession::TimePoint;
  static TimePoint now() { return link::ClientSession::Clock::now(); }

  void open();
  void onConnected();
  void onReadyRead();
  void onSocketClosed();
  void onSocketError();
  void onTick();
  /// Writes what the session has to send, then turns its events into updates.
  void flush();
  void lose(const QString& why, bool final = false);
  /// BYE (if the session is live), written and flushed; the session is closed.
  void sayBye(const char* text);
  void setStatus(Status s);
  void post(LinkUpdate u);
  void postLog(const QString& text, bool error);
  void postStats();
  void postRole();
  void established(const link::Welcome& w);
  bool live() const;

  ControllerLink* gui_;
  QTcpSocket* socket_;
  QTimer* tick_;   // 10 ms: the session's time, the connect time limit
  QTimer* retry_;  // reconnection
  LinkSettings settings_;
  quint64 generation_ = 0;
  Status status_ = Status::Disconnected;
  bool wanted_ = false;
  int attempt_ = 0;
  int sessions_ = 0;
  QString lastError_;
  TimePoint connectStart_{};
  std::chrono::steady_clock::time_point retryAt_{};
  int retryDelayMs_ = 0;
  std::unique_ptr<link::ClientSession> session_;
  std::optional<link::Welcome> welcome_;

  // telemetry: counters over every subscription and reconnection since connectTo()
  std::uint64_t receivedBefore_ = 0, lostBefore_ = 0;
  std::vector<int> columnMap_;  // WELCOME column -> Col, -1 if unknown
  int cycleColumn_ = -1;        // the WELCOME column "t"
  TimePoint lastStats_{};
};

}  // namespace fivebar::ui
