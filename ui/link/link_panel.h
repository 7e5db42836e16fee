#pragma once
// The studio's link panel (a dock): connect to a fivebar-controller (host, port, secret),
// see the link (state, round-trip time, telemetry received and lost, the controller's state
// and whether it runs the studio's set), upload the current set after a field-by-field diff
// against what the controller runs and a confirmation, command the controller (arm, start,
// stop, disarm, reset fault), choose the telemetry rate, record telemetry to CSV, and overlay
// the controller's run on the local simulation.

#include <QWidget>
#include <functional>
#include <vector>

#include "core/params/param_diff.hpp"
#include "ui/link/controller_link.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QPushButton;
class QSpinBox;
class QTimer;

namespace fivebar::ui {

class StudioDocument;
class TelemetryOverlay;

class LinkPanel : public QWidget {
  Q_OBJECT

 public:
  LinkPanel(ControllerLink* link, TelemetryOverlay* overlay, StudioDocument* doc,
            QWidget* parent = nullptr);

  /// Asked before an upload with the differences (controller -> studio); true uploads. The
  /// default shows a dialog with the table of differences. Tests replace it.
  using Confirmer =
      std::function<bool(const std::vector<JsonDifference>& diffs, const QString& summary)>;
  void setConfirmer(Confirmer c) { confirm_ = std::move(c); }

  /// The differences between what the controller runs and the studio's set (empty when the
  /// controller's set is not known yet).
  std::vector<JsonDifference> differences() const;

  ControllerLink* link() const { return link_; }
  bool overlayEnabled() const;
  void setOverlayEnabled(bool on);

  // widgets, for tests and the main window
  QLineEdit* hostEdit() const { return host_; }
  QSpinBox* portEdit() const { return port_; }
  QLineEdit* secretEdit() const { return secret_; }
  QPushButton* connectButton() const { return connect_; }
  QPushButton* uploadButton() const { return upload_; }
  QPushButton* commandButton(link::MessageType command) const;
  QPushButton* recordButton() const { return record_; }
  QComboBox* rateCombo() const { return rate_; }
  QLabel* linkLabel() const { return linkLabel_; }
  QLabel* controllerLabel() const { return stateLabel_; }
  QLabel* rttLabel() const { return rttLabel_; }
  QLabel* telemetryLabel() const { return telemetryLabel_; }
  QLabel* setLabel() const { return setLabel_; }
  /// "in control" / "observer — session N holds control" (protocol 1.1 roles).
  QLabel* roleLabel() const { return roleLabel_; }
  /// Take control (as an observer) / Release control (in control).
  QPushButton* controlButton() const { return control_; }
  QString logText() const;

  /// A secret as bytes (a file's content: it may be binary). Typing in the field replaces it.
  void setSecret(const QByteArray& secret, const QString& from);

  /// Restores host, port and the reconnect choice of the last session; from then on they are
  /// remembered (QSettings) on every connection.
  void restoreSettings();

  /// Connects with the fields' values (what the Connect button does).
  bool connectNow();
  /// Uploads after confirmation (what the Upload button does); false if not sent.
  bool uploadNow();
  /// Starts recording to `path` (the Record button asks for it).
  bool recordTo(const QString& path);

 signals:
  /// The upload was refused on these fields (the parameter panel marks them).
  void uploadRefused(const QStringList& fields, const QStringList& messages);
  void overlayToggled(bool on);

 private:
  void refresh();
  void refreshStats();
  void appendLog(const QString& text, bool error);
  void onRecordClicked();
  void loadSecretFile();
  void saveFields();

  ControllerLink* link_;
  TelemetryOverlay* overlay_;
  StudioDocument* doc_;
  Confirmer confirm_;
  bool remember_ = false;
  QByteArray fileSecret_;  // the secret read from a file (raw bytes), empty if typed

  QLineEdit* host_ = nullptr;
  QSpinBox* port_ = nullptr;
  QLineEdit* secret_ = nullptr;
  QCheckBox* reconnect_ = nullptr;
  QPushButton* connect_ = nullptr;
  QLabel* linkLabel_ = nullptr;
  QLabel* robotLabel_ = nullptr;
  QLabel* stateLabel_ = nullptr;
  /// The latest row says a governed run is being prepared (running, sdot 0: link 1.2).
  bool preparing_ = false;
  QLabel* rttLabel_ = nullptr;
  QLabel* telemetryLabel_ = nullptr;
  QLabel* setLabel_ = nullptr;
  QLabel* roleLabel_ = nullptr;
  QPushButton* control_ = nullptr;
  QComboBox* rate_ = nullptr;
  QPushButton* upload_ = nullptr;
  QPushButton* arm_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* stop_ = nullptr;
  QPushButton* disarm_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPushButton* record_ = nullptr;
  QCheckBox* overlay_cb_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QTimer* statsTimer_ = nullptr;
};

}  // namespace fivebar::ui
