#include "ui/document_files.h"

#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QMap>
#include <QMenu>
#include <QMessageBox>
#include <QSettings>
#include <QTimer>

#include "core/common/error.hpp"
#include "core/io/export.hpp"
#include "core/io/param_files.hpp"
#include "core/io/trace_file.hpp"
#include "core/params/param_json.hpp"
#include "ui/model/autosave.h"
#include "ui/model/param_fields.h"
#include "ui/model/studio_document.h"
#include "ui/plots/plot_panel.h"
#include "ui/widgets/restore_dialog.h"

namespace fivebar::ui {
namespace {

constexpr int kMaxRecent = 8;

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

}  // namespace

DocumentFiles::DocumentFiles(QWidget* window, StudioDocument* doc, StudioOptions options,
                             std::vector<PlotPanel*> plots, std::function<NamedTraces()> traces)
    : QObject(window),
      window_(window),
      doc_(doc),
      options_(std::move(options)),
      plots_(std::move(plots)),
      traces_(std::move(traces)) {
  if (options_.autosave) autosave_ = std::make_unique<Autosave>(options_.autosaveDir);
}

DocumentFiles::~DocumentFiles() = default;

bool DocumentFiles::openFile(const QString& path, QString* error) {
  try {
    doc_->open(path);
    addRecent(path);
    return true;
  } catch (const ParamError& e) {
    const QString msg = tr("%1\n\nField %2: expected %3, got %4.")
                            .arg(friendlyError(QString::fromUtf8(e.what())), q(e.field()),
                                 q(e.bound()), q(e.value()));
    if (error)
      *error = QString::fromUtf8(e.what());
    else
      QMessageBox::critical(window_, tr("Cannot open %1").arg(QFileInfo(path).fileName()), msg);
  } catch (const std::exception& e) {
    if (error)
      *error = QString::fromUtf8(e.what());
    else
      QMessageBox::critical(window_, tr("Cannot open %1").arg(QFileInfo(path).fileName()),
                            QString::fromUtf8(e.what()));
  }
  return false;
}

bool DocumentFiles::saveFile(const QString& path, QString* error) {
  try {
    doc_->saveAs(path);  // the title follows the document's signals
    addRecent(path);
    return true;
  } catch (const std::exception& e) {
    if (error)
      *error = QString::fromUtf8(e.what());
    else
      QMessageBox::critical(window_, tr("Cannot save"), QString::fromUtf8(e.what()));
    return false;
  }
}

void DocumentFiles::openDialog() {
  if (!confirmDiscard()) return;
  const QString path = QFileDialog::getOpenFileName(window_, tr("Open parameter set"), QString(),
                                                    tr("Parameter sets (*.json);;All files (*)"));
  if (!path.isEmpty()) openFile(path);
}

bool DocumentFiles::saveDialog(bool saveAs) {
  QString path = doc_->filePath();
  if (saveAs || path.isEmpty()) {
    path = QFileDialog::getSaveFileName(window_, tr("Save parameter set"),
                                        path.isEmpty() ? "fivebar.json" : path,
                                        tr("Parameter sets (*.json)"));
    if (path.isEmpty()) return false;
    if (QFileInfo(path).suffix().isEmpty()) path += ".json";
  }
  return saveFile(path);
}

void DocumentFiles::exportPlotDialog(PlotPanel* p) {
  const QString path = QFileDialog::getSaveFileName(
      window_, tr("Export %1").arg(p->title()), p->id() + ".png",
      tr("PNG image (*.png);;PDF document (*.pdf);;SVG drawing (*.svg)"));
  if (path.isEmpty()) return;
  QString err;
  if (!p->exportImage(path, &err))
    QMessageBox::warning(window_, tr("Export failed"), err);
  else
    emit wrote(tr("Wrote %1").arg(path));
}

void DocumentFiles::exportAllPlotsDialog() {
  const QString dir =
      QFileDialog::getExistingDirectory(window_, tr("Export all plots (PNG, PDF, SVG) to"));
  if (dir.isEmpty()) return;
  QStringList failed;
  for (PlotPanel* p : plots_)
    for (const char* ext : {"png", "pdf", "svg"}) {
      const QString path = QDir(dir).filePath(p->id() + "." + ext);
      if (!p->exportImage(path)) failed << path;
    }
  if (failed.isEmpty())
    emit wrote(tr("Wrote %1 plots to %2").arg(plots_.size() * 3).arg(dir));
  else
    QMessageBox::warning(window_, tr("Export failed"), failed.join('\n'));
}

QStringList DocumentFiles::exportTraces(const QString& basePath, QString* error) {
  QStringList files;
  QString base = basePath;
  if (base.endsWith(".csv", Qt::CaseInsensitive)) base.chop(4);
  const NamedTraces traces = traces_();
  if (traces.empty()) {
    if (error) *error = tr("No trace to export yet");
    return files;
  }
  for (const NamedTrace& t : traces)
    if (t.decimated) {
      // Only the rows kept for drawing are in memory: exporting them as the trace would lose
      // samples without saying so.
      if (error)
        *error = tr("The %1 run has %2 samples; the studio keeps only %3 of them, decimated for "
                    "drawing. Export the whole trace with: fivebar run --params FILE --mode %1 "
                    "--trace OUT.csv")
                     .arg(q(t.mode))
                     .arg(t.samples)
                     .arg(t.trace->size());
      return files;
    }
  try {
    for (const NamedTrace& t : traces) {
      const QString path = base + "-" + q(t.mode) + ".csv";
      writeTraceCsv(path.toStdString(), *t.trace);
      files << path;
    }
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
  }
  return files;
}

void DocumentFiles::exportTracesDialog() {
  const QString path = QFileDialog::getSaveFileName(
      window_, tr("Export traces: one CSV per mode (<name>-<mode>.csv)"), "trace.csv",
      tr("CSV files (*.csv)"));
  if (path.isEmpty()) return;
  QString err;
  const QStringList files = exportTraces(path, &err);
  if (!err.isEmpty())
    QMessageBox::warning(window_, tr("Export failed"), err);
  else
    emit wrote(tr("Wrote %1").arg(files.join(", ")));
}

bool DocumentFiles::exportParameters(const QString& path, const QString& format, QString* error) {
  try {
    writeFileAtomic(path.toStdString(), exportParams(doc_->params(), format.toStdString()));
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

void DocumentFiles::exportParametersDialog(const QString& format) {
  const QMap<QString, QString> ext{{"c", "h"}, {"octave", "m"}, {"yaml", "yaml"}, {"json", "json"}};
  const QString suffix = ext.value(format);
  const QString path = QFileDialog::getSaveFileName(
      window_, tr("Export parameters (%1)").arg(format), defaultExportName(format),
      tr("%1 files (*.%2)").arg(format, suffix));
  if (path.isEmpty()) return;
  QString err;
  if (!exportParameters(path, format, &err))
    QMessageBox::warning(window_, tr("Export failed"), friendlyError(err));
  else
    emit wrote(tr("Wrote %1").arg(path));
}

void DocumentFiles::setRecentMenu(QMenu* menu) {
  recentMenu_ = menu;
  rebuildRecentMenu();
}

void DocumentFiles::addRecent(const QString& path) {
  if (!options_.useSettings) return;
  QSettings s;
  QStringList recent = s.value("files/recent").toStringList();
  const QString abs = QFileInfo(path).absoluteFilePath();
  recent.removeAll(abs);
  recent.prepend(abs);
  while (recent.size() > kMaxRecent) recent.removeLast();
  s.setValue("files/recent", recent);
  rebuildRecentMenu();
}

void DocumentFiles::rebuildRecentMenu() {
  if (!recentMenu_) return;
  recentMenu_->clear();
  const QStringList recent =
      options_.useSettings ? QSettings().value("files/recent").toStringList() : QStringList();
  for (int i = 0; i < recent.size(); ++i) {
    const QString path = recent[i];
    auto* a = recentMenu_->addAction(
        QStringLiteral("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()), this, [this, path] {
          if (confirmDiscard()) openFile(path);
        });
    a->setToolTip(path);
  }
  if (recent.isEmpty()) recentMenu_->addAction(tr("(none)"))->setEnabled(false);
}

bool DocumentFiles::confirmDiscard() {
  if (!options_.confirmClose || !doc_->modified()) return true;
  const auto b = QMessageBox::question(
      window_, tr("Unsaved changes"), tr("The parameter set has unsaved changes. Save them?"),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (b == QMessageBox::Save) return saveDialog(false);
  return b == QMessageBox::Discard;
}

void DocumentFiles::beginAutosave() {
  if (!autosave_) return;
  QString err;
  if (!autosave_->begin(&err)) {
    autosaveFailed_ = true;
    tell(tr("Changes are not autosaved: %1").arg(err), false);
  } else {
    autosave_->setDocumentPath(doc_->filePath());
    connect(doc_, &StudioDocument::filePathChanged, this, [this](const QString& path) {
      if (autosave_) autosave_->setDocumentPath(path);
    });
  }
  // From the event loop: a FILE given on the command line is open by then.
  if (options_.offerRestore) QTimer::singleShot(0, this, &DocumentFiles::offerRestore);
}

void DocumentFiles::tell(const QString& message, bool dialog) {
  notices_ << message;
  emit autosaveProblem(message);
  if (options_.notify)
    options_.notify(message);
  else if (dialog)
    QMessageBox::warning(window_, tr("Autosave"), message);
}

void DocumentFiles::offerRestore() {
  if (!autosave_ || restoreOffered_) return;
  restoreOffered_ = true;
  std::vector<CorruptAutosave> corrupt;
  std::vector<AutosaveOrphan> found = autosave_->takeOrphans(&corrupt);
  for (const CorruptAutosave& c : corrupt) tell(corruptText(c), true);
  // One that holds nothing unsaved (the same as its file, or an untitled set of defaults)
  // has nothing to restore.
  std::vector<AutosaveOrphan> orphans;
  for (AutosaveOrphan& o : found) {
    if (o.differences.empty())
      autosave_->discardOrphan(o.id);
    else
      orphans.push_back(std::move(o));
  }
  if (orphans.empty()) return;
  const RestoreChoice choice = options_.chooseRestore ? options_.chooseRestore(orphans)
                                                      : RestoreDialog::choose(window_, orphans);
  for (const AutosaveOrphan& o : orphans) {
    if (o.id == choice.restore) {
      // The file it belonged to, with the autosaved changes on top (unsaved, one undo step).
      if (o.documentParams) doc_->reset(*o.documentParams, o.documentPath);
      doc_->change(o.params, tr("Restore autosave"));
      // Its content lives on in this instance's autosave before its own goes.
      if (autosave_->write(doc_->params()))
        autosave_->discardOrphan(o.id);
      else
        autosave_->keepOrphan(o.id);
    } else if (choice.discard.contains(o.id)) {
      autosave_->discardOrphan(o.id);
    } else {
      autosave_->keepOrphan(o.id);
    }
  }
}

void DocumentFiles::autosave() {
  if (!autosave_ || !autosave_->active()) return;
  QString err;
  if (autosave_->write(doc_->params(), &err)) {
    autosaveFailed_ = false;
  } else if (!autosaveFailed_) {
    autosaveFailed_ = true;  // told once (on the status bar), until a write succeeds again
    tell(tr("Changes are not autosaved: %1").arg(err), false);
  }
}

void DocumentFiles::cleanExit() {
  if (autosave_) autosave_->cleanExit();
}

void DocumentFiles::restoreLastParams(const QSettings& s) {
  if (!s.contains("params/last")) return;
  ParamSet last;
  try {
    last = paramsFromText(s.value("params/last").toString().toStdString(), "settings");
  } catch (const std::exception&) {
    return;  // an unreadable last set: start from the defaults
  }
  // The set is tied to its file again (title, Save), if that file still reads: what differed
  // from it at exit is one undo step of unsaved changes.
  const QString file = s.value("params/lastFile").toString();
  if (!file.isEmpty() && QFileInfo::exists(file)) {
    try {
      const ParamSet onDisk = readParamsFile(file.toStdString());
      doc_->reset(onDisk, file);
      if (!sameParams(onDisk, last)) doc_->change(last, tr("Unsaved changes of the last session"));
      return;
    } catch (const std::exception&) {
      // The file no longer reads: the set comes back untitled.
    }
  }
  doc_->reset(last);
}

void DocumentFiles::saveLastParams(QSettings& s) const {
  s.setValue("params/last", q(toJson(doc_->params()).dump()));
  s.setValue("params/lastFile", doc_->filePath());
}

QString DocumentFiles::defaultExportName(const QString& format) {
  // The names docs/export.md gives (the command line's examples).
  static const QMap<QString, QString> names{{"c", "fivebar_controller.h"},
                                            {"octave", "fivebar_params.m"},
                                            {"yaml", "fivebar_controller.yaml"},
                                            {"json", "fivebar_controller.json"}};
  return names.value(format);
}

}  // namespace fivebar::ui
