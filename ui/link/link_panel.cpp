#include "ui/link/link_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTableWidget>
#include <QTime>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>

#include "core/io/read_file.hpp"
#include "core/params/param_json.hpp"
#include "ui/link/telemetry_overlay.h"
#include "ui/model/studio_document.h"

namespace fivebar::ui {

namespace {

using link::ControllerState;
using link::MessageType;

QString q(const std::string& s) {
  return QString::fromStdString(s);
}
QString q(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

/// The dialog of the upload: what changes on the controller, field by field.
bool confirmWithDialog(QWidget* parent, const std::vector<JsonDifference>& diffs,
                       const QString& summary) {
  QDialog dlg(parent);
  dlg.setWindowTitle(QObject::tr("Upload the parameter set to the controller"));
  auto* lay = new QVBoxLayout(&dlg);
  auto* head = new QLabel(summary, &dlg);
  head->setWordWrap(true);
  lay->addWidget(head);
  if (!diffs.empty()) {
    auto* table = new QTableWidget(static_cast<int>(diffs.size()), 3, &dlg);
    table->setHorizontalHeaderLabels({QObject::tr("field"), QObject::tr("the controller runs"),
                                      QObject::tr("after the upload")});
    for (int i = 0; i < static_cast<int>(diffs.size()); ++i) {
      const auto& d = diffs[static_cast<size_t>(i)];
      table->setItem(i, 0, new QTableWidgetItem(q(d.path)));
      table->setItem(i, 1, new QTableWidgetItem(q(diffValueText(d.before))));
      table->setItem(i, 2, new QTableWidgetItem(q(diffValueText(d.after))));
    }
    table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    table->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    table->horizontalHeader()->setStretchLastSection(true);
    table->verticalHeader()->hide();
    table->setMinimumSize(560, 220);
    lay->addWidget(table);
  }
  auto* buttons = new QDialogButtonBox(&dlg);
  buttons->addButton(QObject::tr("Upload"), QDialogButtonBox::AcceptRole);
  buttons->addButton(QDialogButtonBox::Cancel);
  QObject::connect(buttons, &QDialogButtonBox::accepted, &dlg, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &dlg, &QDialog::reject);
  lay->addWidget(buttons);
  return dlg.exec() == QDialog::Accepted;
}

QString stateColour(ControllerState s) {
  switch (s) {
    case ControllerState::kIdle:
      return QStringLiteral("#595959");
    case ControllerState::kArmed:
      return QStringLiteral("#b36b00");
    case ControllerState::kRunning:
      return QStringLiteral("#1f77b4");
    case ControllerState::kSafeHold:
      return QStringLiteral("#9467bd");
    case ControllerState::kFault:
      return QStringLiteral("#d62728");
  }
  return QStringLiteral("#000000");
}

}  // namespace

LinkPanel::LinkPanel(ControllerLink* link, TelemetryOverlay* overlay, StudioDocument* doc,
                     QWidget* parent)
    : QWidget(parent), link_(link), overlay_(overlay), doc_(doc) {
  confirm_ = [this](const std::vector<JsonDifference>& d, const QString& s) {
    return confirmWithDialog(this, d, s);
  };
  auto* top = new QVBoxLayout(this);
  top->setContentsMargins(6, 6, 6, 6);

  // ---- connection
  auto* conn = new QGroupBox(tr("Connection"), this);
  auto* cl = new QGridLayout(conn);
  host_ = new QLineEdit(QStringLiteral("127.0.0.1"), conn);
  host_->setToolTip(tr("Host name or IPv4 address of the fivebar-controller"));
  port_ = new QSpinBox(conn);
  port_->setRange(1, 65535);
  port_->setValue(link::kDefaultPort);
  port_->setToolTip(tr("TCP port (fivebar-controller --port; default %1)").arg(link::kDefaultPort));
  secret_ = new QLineEdit(conn);
  secret_->setEchoMode(QLineEdit::Password);
  secret_->setPlaceholderText(tr("none (loopback)"));
  secret_->setToolTip(
      tr("Shared secret of a controller started with --secret-file (at least 16 bytes). "
         "It never travels on the link: the controller checks it by challenge and response."));
  auto* secretFile = new QPushButton(tr("File…"), conn);
  secretFile->setToolTip(tr("Read the secret from a file (the controller's --secret-file)"));
  reconnect_ = new QCheckBox(tr("Reconnect after a loss"), conn);
  reconnect_->setChecked(true);
  connect_ = new QPushButton(tr("Connect"), conn);
  cl->addWidget(new QLabel(tr("Host"), conn), 0, 0);
  cl->addWidget(host_, 0, 1);
  cl->addWidget(new QLabel(tr("Port"), conn), 0, 2);
  cl->addWidget(port_, 0, 3);
  cl->addWidget(new QLabel(tr("Secret"), conn), 1, 0);
  cl->addWidget(secret_, 1, 1, 1, 2);
  cl->addWidget(secretFile, 1, 3);
  cl->addWidget(reconnect_, 2, 0, 1, 2);
  cl->addWidget(connect_, 2, 2, 1, 2);
  cl->setColumnStretch(1, 1);
  top->addWidget(conn);

  // ---- status
  auto* stat = new QGroupBox(tr("Status"), this);
  auto* sf = new QFormLayout(stat);
  auto mk = [stat]() {
    auto* l = new QLabel(QStringLiteral("—"), stat);
    l->setWordWrap(true);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
    return l;
  };
  linkLabel_ = mk();
  robotLabel_ = mk();
  stateLabel_ = mk();
  rttLabel_ = mk();
  telemetryLabel_ = mk();
  setLabel_ = mk();
  roleLabel_ = mk();
  control_ = new QPushButton(tr("Take control"), stat);
  control_->setToolTip(
      tr("Protocol 1.1: one session at a time may upload, ARM, START and reset faults; the others "
         "observe (STOP and DISARM are emergency actions every session may send). Uploading, "
         "arming or starting takes control by itself when no other session holds it."));
  auto* roleRow = new QHBoxLayout;
  roleRow->addWidget(roleLabel_, 1);
  roleRow->addWidget(control_);
  sf->addRow(tr("Link"), linkLabel_);
  sf->addRow(tr("Robot"), robotLabel_);
  sf->addRow(tr("Role"), roleRow);
  sf->addRow(tr("Controller"), stateLabel_);
  sf->addRow(tr("Round trip"), rttLabel_);
  sf->addRow(tr("Telemetry"), telemetryLabel_);
  sf->addRow(tr("Parameter set"), setLabel_);
  top->addWidget(stat);

  // ---- controller
  auto* ctl = new QGroupBox(tr("Controller"), this);
  auto* gl = new QGridLayout(ctl);
  upload_ = new QPushButton(tr("Upload set…"), ctl);
  upload_->setToolTip(
      tr("Send the studio's parameter set to the controller, after a diff against what it runs; "
         "the controller validates it, switches at a cycle boundary and the studio reads it back"));
  arm_ = new QPushButton(tr("Arm"), ctl);
  start_ = new QPushButton(tr("Start"), ctl);
  stop_ = new QPushButton(tr("Stop"), ctl);
  disarm_ = new QPushButton(tr("Disarm"), ctl);
  reset_ = new QPushButton(tr("Reset fault"), ctl);
  arm_->setToolTip(tr("Close the loop around the current position (idle → armed)"));
  start_->setToolTip(tr("Run the scenario of the active set (armed → running)"));
  stop_->setToolTip(tr("Stop the run and hold position (running → armed)"));
  disarm_->setToolTip(tr("Disable the drives (→ idle); never refused"));
  reset_->setToolTip(tr("Leave the fault state once its cause has cleared"));
  gl->addWidget(upload_, 0, 0, 1, 3);
  gl->addWidget(arm_, 1, 0);
  gl->addWidget(start_, 1, 1);
  gl->addWidget(stop_, 1, 2);
  gl->addWidget(disarm_, 2, 0);
  gl->addWidget(reset_, 2, 1);
  rate_ = new QComboBox(ctl);
  for (int d : {1, 2, 4, 8, 16, 40}) rate_->addItem(QString(), d);
  rate_->addItem(tr("off"), 0);
  rate_->setCurrentIndex(2);
  rate_->setToolTip(tr("Telemetry: every D-th controller cycle (1 = full rate)"));
  record_ = new QPushButton(tr("Record CSV…"), ctl);
  record_->setCheckable(true);
  record_->setToolTip(
      tr("Write every telemetry row to a CSV file (row_seq, then the trace columns)"));
  overlay_cb_ = new QCheckBox(tr("Overlay the controller's run on the plots"), ctl);
  overlay_cb_->setChecked(true);
  gl->addWidget(new QLabel(tr("Telemetry rate"), ctl), 3, 0);
  gl->addWidget(rate_, 3, 1, 1, 2);
  gl->addWidget(record_, 4, 0, 1, 3);
  gl->addWidget(overlay_cb_, 5, 0, 1, 3);
  top->addWidget(ctl);

  log_ = new QPlainTextEdit(this);
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(500);
  log_->setPlaceholderText(tr("Link log"));
  top->addWidget(log_, 1);

  // ---- wiring
  connect(connect_, &QPushButton::clicked, this, [this] {
    const auto s = link_->status();
    if (s == ControllerLink::Status::Disconnected ||
        (s == ControllerLink::Status::Lost && !link_->reconnecting()))
      connectNow();
    else
      link_->disconnectFrom();
  });
  connect(secretFile, &QPushButton::clicked, this, &LinkPanel::loadSecretFile);
  connect(secret_, &QLineEdit::textEdited, this, [this] {
    // A typed secret replaces the file's.
    fileSecret_.clear();
    secret_->setPlaceholderText(tr("none (loopback)"));
  });
  connect(upload_, &QPushButton::clicked, this, &LinkPanel::uploadNow);
  connect(control_, &QPushButton::clicked, this, [this] {
    if (link_->role().inControl)
      link_->releaseControl();
    else
      link_->takeControl();
  });
  connect(arm_, &QPushButton::clicked, this, [this] { link_->sendCommand(MessageType::kArm); });
  connect(start_, &QPushButton::clicked, this, [this] { link_->sendCommand(MessageType::kStart); });
  connect(stop_, &QPushButton::clicked, this, [this] { link_->sendCommand(MessageType::kStop); });
  connect(disarm_, &QPushButton::clicked, this,
          [this] { link_->sendCommand(MessageType::kDisarm); });
  connect(reset_, &QPushButton::clicked, this,
          [this] { link_->sendCommand(MessageType::kResetFault); });
  connect(rate_, &QComboBox::activated, this,
          [this](int i) { link_->setDecimation(rate_->itemData(i).toInt()); });
  connect(record_, &QPushButton::clicked, this, &LinkPanel::onRecordClicked);
  connect(overlay_cb_, &QCheckBox::toggled, this, &LinkPanel::overlayToggled);

  connect(link_, &ControllerLink::statusChanged, this, &LinkPanel::refresh);
  connect(link_, &ControllerLink::controllerStateChanged, this, &LinkPanel::refresh);
  connect(link_, &ControllerLink::controllerParamsChanged, this, &LinkPanel::refresh);
  connect(link_, &ControllerLink::roleChanged, this, &LinkPanel::refresh);
  connect(link_, &ControllerLink::telemetryReceived, this, [this] {
    const auto& rows = link_->latestRows();
    if (rows.empty()) return;
    const bool preparing =
        link_->controllerState() == link::ControllerState::kRunning && rows.back().row[kSdot] == 0;
    if (preparing != preparing_) {
      preparing_ = preparing;
      refresh();
    }
  });
  connect(link_, &ControllerLink::logMessage, this, &LinkPanel::appendLog);
  connect(link_, &ControllerLink::uploadFinished, this, [this](const UploadResult& r) {
    if (!r.ok && !r.fields.isEmpty()) emit uploadRefused(r.fields, r.violations);
    refresh();
  });
  connect(doc_, &StudioDocument::paramsChanged, this, &LinkPanel::refresh);
  connect(overlay_, &TelemetryOverlay::runFinished, this, [this] {
    const Metrics& m = overlay_->metrics();
    QString text = tr("controller run %1: %2 rows")
                       .arg(overlay_->runs())
                       .arg(overlay_->trace() ? overlay_->trace()->size() : 0);
    if (m.diverged)
      text +=
          tr(", %1 at t = %2 s").arg(QString::fromStdString(m.reason)).arg(m.t_diverged, 0, 'f', 3);
    else
      text += tr(", d_max %1 mm, Δ_A %2 mm², lateral %3 mm, cycle time %4 s")
                  .arg(m.d_max * 1e3, 0, 'f', 3)
                  .arg(m.area * 1e6, 0, 'f', 2)
                  .arg(m.d_lat_max * 1e3, 0, 'f', 3)
                  .arg(m.cycle_time, 0, 'f', 3);
    if (!overlay_->incomplete().isEmpty())
      text += QStringLiteral(" (") + overlay_->incomplete() + QStringLiteral(")");
    appendLog(text, m.diverged);
    if (!overlay_->note().isEmpty()) appendLog(overlay_->note(), true);
  });
  // The counters at 5 Hz: they change with every telemetry frame.
  statsTimer_ = new QTimer(this);
  statsTimer_->setInterval(200);
  connect(statsTimer_, &QTimer::timeout, this, &LinkPanel::refreshStats);
  statsTimer_->start();

  refresh();
}

void LinkPanel::restoreSettings() {
  remember_ = true;
  QSettings st;
  host_->setText(st.value(QStringLiteral("link/host"), host_->text()).toString());
  port_->setValue(st.value(QStringLiteral("link/port"), port_->value()).toInt());
  reconnect_->setChecked(st.value(QStringLiteral("link/reconnect"), true).toBool());
}

void LinkPanel::saveFields() {
  if (!remember_) return;
  QSettings st;
  st.setValue(QStringLiteral("link/host"), host_->text());
  st.setValue(QStringLiteral("link/port"), port_->value());
  st.setValue(QStringLiteral("link/reconnect"), reconnect_->isChecked());
}

QPushButton* LinkPanel::commandButton(MessageType command) const {
  switch (command) {
    case MessageType::kArm:
      return arm_;
    case MessageType::kStart:
      return start_;
    case MessageType::kStop:
      return stop_;
    case MessageType::kDisarm:
      return disarm_;
    case MessageType::kResetFault:
      return reset_;
    default:
      return nullptr;
  }
}

bool LinkPanel::overlayEnabled() const {
  return overlay_cb_->isChecked();
}
void LinkPanel::setOverlayEnabled(bool on) {
  overlay_cb_->setChecked(on);
}
QString LinkPanel::logText() const {
  return log_->toPlainText();
}

bool LinkPanel::connectNow() {
  LinkSettings s;
  s.host = host_->text().trimmed();
  s.port = static_cast<quint16>(port_->value());
  s.secret = secret_->text().isEmpty() ? fileSecret_ : secret_->text().toUtf8();
  s.reconnect = reconnect_->isChecked();
  s.decimation = rate_->currentData().toInt();
  saveFields();
  const bool ok = link_->connectTo(s);
  refresh();
  return ok;
}

void LinkPanel::loadSecretFile() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Shared secret file"));
  if (path.isEmpty()) return;
  // As the controller reads it: the whole file, byte for byte, through the bounded reader (a
  // FIFO or a device is refused, never waited on).
  try {
    const std::string s = readBoundedTextFile(path.toStdString(), "secret file");
    setSecret(QByteArray(s.data(), static_cast<qsizetype>(s.size())), path);
  } catch (const std::exception& e) {
    appendLog(tr("secret: cannot read %1: %2").arg(path, QString::fromUtf8(e.what())), true);
  }
}

void LinkPanel::setSecret(const QByteArray& secret, const QString& from) {
  fileSecret_ = secret;
  secret_->clear();
  secret_->setPlaceholderText(
      tr("from %1 (%2 bytes)").arg(QFileInfo(from).fileName()).arg(secret.size()));
  appendLog(tr("secret read from %1 (%2 bytes)").arg(from).arg(secret.size()), false);
}

std::vector<JsonDifference> LinkPanel::differences() const {
  if (link_->controllerParamsJson().empty()) return {};
  try {
    return diffJson(nlohmann::json::parse(link_->controllerParamsJson()), toJson(doc_->params()));
  } catch (const std::exception&) {
    return {};
  }
}

bool LinkPanel::uploadNow() {
  if (link_->status() != ControllerLink::Status::Connected) {
    appendLog(tr("upload: connect to a controller first"), true);
    return false;
  }
  const auto diffs = differences();
  QString summary;
  if (link_->controllerParamsJson().empty())
    summary = tr("The controller's set has not been read yet: the whole set will be sent.");
  else if (diffs.empty())
    summary = tr("The controller already runs this set (same values); upload it again?");
  else
    summary = tr("%n field(s) differ from what the controller runs:", nullptr,
                 static_cast<int>(diffs.size()));
  if (const auto st = link_->controllerState(); st && *st == ControllerState::kRunning)
    summary += QStringLiteral("\n") +
               tr("The controller is running: it refuses a new set until it is stopped.");
  if (!confirm_(diffs, summary)) {
    appendLog(tr("upload cancelled"), false);
    return false;
  }
  if (!link_->upload(doc_->params())) {
    appendLog(link_->lastError(), true);
    return false;
  }
  refresh();
  return true;
}

bool LinkPanel::recordTo(const QString& path) {
  QString err;
  const bool ok = link_->startRecording(path, &err);
  if (!ok) appendLog(err, true);
  refreshStats();  // the button follows link_->recording()
  return ok;
}

void LinkPanel::onRecordClicked() {
  if (link_->recording()) {
    link_->stopRecording();
    refreshStats();
    return;
  }
  const QString path = QFileDialog::getSaveFileName(
      this, tr("Record telemetry"),
      QStringLiteral("telemetry-%1.csv").arg(QTime::currentTime().toString("HHmmss")),
      tr("CSV (*.csv)"));
  if (path.isEmpty())
    refreshStats();  // unchecks the button again
  else
    recordTo(path);
}

void LinkPanel::appendLog(const QString& text, bool error) {
  const QString stamp = QTime::currentTime().toString(QStringLiteral("HH:mm:ss.zzz"));
  log_->appendHtml(QStringLiteral("<span style='color:%1'>%2 %3</span>")
                       .arg(error ? QStringLiteral("#d62728") : QStringLiteral("#303030"), stamp,
                            text.toHtmlEscaped()));
}

void LinkPanel::refresh() {
  using S = ControllerLink::Status;
  const S s = link_->status();
  const bool up = s == S::Connected;
  const bool trying = s == S::Connecting || s == S::Handshake || link_->reconnecting();
  connect_->setText(up || trying ? tr("Disconnect") : tr("Connect"));
  host_->setEnabled(!up && !trying);
  port_->setEnabled(!up && !trying);
  secret_->setEnabled(!up && !trying);
  QString colour = up ? QStringLiteral("#2ca02c")
                      : (s == S::Lost ? QStringLiteral("#d62728") : QStringLiteral("#595959"));
  linkLabel_->setText(QStringLiteral("<span style='color:%1'>●</span> %2")
                          .arg(colour, link_->statusText().toHtmlEscaped()));
  if (const auto& w = link_->welcome())
    robotLabel_->setText(tr("%1 · %2 · Ts %3 ms")
                             .arg(q(w->robot.id), q(w->robot.plant))
                             .arg(w->sampleTime * 1e3, 0, 'g', 4));
  const LinkRole& role = link_->role();
  const QString roleText = link_->roleText();
  roleLabel_->setText(!up              ? QStringLiteral("—")
                      : role.supported ? roleText
                                       : tr("no roles (protocol 1.0 controller)"));
  control_->setVisible(up && role.supported);
  control_->setText(role.inControl ? tr("Release control") : tr("Take control"));
  const auto st = link_->controllerState();
  if (st && up) {
    QString reason;
    if (const auto r = link_->controllerReason())
      reason = tr(" (%1 at cycle %2)").arg(q(link::stateReasonName(*r))).arg(link_->stateCycle());
    if (*st == link::ControllerState::kRunning && preparing_)
      reason += tr(", preparing the governed run");
    stateLabel_->setText(
        QStringLiteral("<b style='color:%1'>%2</b>%3")
            .arg(stateColour(*st), q(link::controllerStateName(*st)), reason.toHtmlEscaped()));
  } else {
    stateLabel_->setText(st ? tr("%1 (last known)").arg(q(link::controllerStateName(*st)))
                            : QStringLiteral("—"));
  }
  // Commands that the state machine (table 9.1) allows.
  auto allowed = [&](MessageType c) {
    return up && st && link::commandTransition(*st, c).has_value();
  };
  arm_->setEnabled(allowed(MessageType::kArm));
  start_->setEnabled(allowed(MessageType::kStart));
  stop_->setEnabled(allowed(MessageType::kStop));
  disarm_->setEnabled(up);
  reset_->setEnabled(up && st && *st == ControllerState::kFault);
  upload_->setEnabled(up && !link_->uploading());
  const double Ts = link_->sampleTime() > 0 ? link_->sampleTime() : 0.00025;
  for (int i = 0; i < rate_->count(); ++i) {
    const int d = rate_->itemData(i).toInt();
    if (d == 1)
      rate_->setItemText(i, tr("every cycle (%1 Hz)").arg(1.0 / Ts, 0, 'f', 0));
    else if (d == 2)
      rate_->setItemText(i, tr("every 2nd cycle (%1 Hz)").arg(1.0 / (Ts * d), 0, 'f', 0));
    else if (d > 0)
      rate_->setItemText(i, tr("every %1th cycle (%2 Hz)").arg(d).arg(1.0 / (Ts * d), 0, 'f', 0));
  }
  // The set: does the controller run the studio's?
  if (link_->controllerParamsHash().empty()) {
    setLabel_->setText(up ? tr("not read yet") : QStringLiteral("—"));
  } else {
    const QString h = q(link_->controllerParamsHash().substr(0, 12));
    if (link_->controllerRuns(doc_->params())) {
      setLabel_->setText(
          tr("<span style='color:#2ca02c'>✓</span> the studio's set (hash %1…)").arg(h));
    } else {
      const auto d = differences();
      QString first;
      if (!d.empty()) first = tr(", first %1").arg(q(d.front().path));
      setLabel_->setText(tr("<span style='color:#d62728'>≠</span> hash %1…: %n field(s) differ "
                            "from the studio's%2",
                            nullptr, static_cast<int>(d.size()))
                             .arg(h, first.toHtmlEscaped()));
    }
  }
  refreshStats();
}

void LinkPanel::refreshStats() {
  const bool up = link_->status() == ControllerLink::Status::Connected;
  if (link_->status() == ControllerLink::Status::Lost)
    linkLabel_->setText(QStringLiteral("<span style='color:#d62728'>●</span> %1")
                            .arg(link_->statusText().toHtmlEscaped()));
  const double rtt = link_->rttMs();
  rttLabel_->setText(up && std::isfinite(rtt) ? tr("%1 ms (last 20: min %2, median %3, max %4 ms)")
                                                    .arg(rtt, 0, 'f', 2)
                                                    .arg(link_->rttMinMs(), 0, 'f', 2)
                                                    .arg(link_->rttMedianMs(), 0, 'f', 2)
                                                    .arg(link_->rttMaxMs(), 0, 'f', 1)
                                              : QStringLiteral("—"));
  rttLabel_->setToolTip(
      tr("A GET_STATE every second, timed on the link's own thread (not delayed by the GUI)"));
  if (up || link_->rowsReceived() > 0) {
    const int d = link_->decimationInForce();
    QString rate = d > 0 ? tr("every %1th cycle").arg(d) : tr("off");
    if (d == 2) rate = tr("every 2nd cycle");
    if (d == 1) rate = tr("full rate");
    telemetryLabel_->setText(
        tr("%1 · %2 rows · %3 lost").arg(rate).arg(link_->rowsReceived()).arg(link_->rowsLost()));
  } else {
    telemetryLabel_->setText(QStringLiteral("—"));
  }
  record_->setChecked(link_->recording());
  record_->setText(link_->recording() ? tr("Stop recording (%1 rows)").arg(link_->recordedRows())
                                      : tr("Record CSV…"));
}

}  // namespace fivebar::ui
