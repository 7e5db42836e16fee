#pragma once
// The studio's files: opening and saving parameter sets (asking before unsaved changes are
// discarded), the recent files, the exports (plots, traces, the parameters for a controller),
// the autosave with its offer to restore after an unclean exit, and the last parameter set
// kept in QSettings.

#include <QObject>
#include <QSize>
#include <QString>
#include <QStringList>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/sim/trace.hpp"
#include "ui/model/autosave.h"

class QMenu;
class QSettings;
class QWidget;

namespace fivebar::ui {

class PlotPanel;
class StudioDocument;

/// What to do with the orphaned autosaves offered at start (ui/model/autosave.h).
struct RestoreChoice {
  QString restore;      ///< the id of the one restored into the window (empty: none)
  QStringList discard;  ///< ids whose files are removed; the others are offered again next start
};
using RestoreChooser = std::function<RestoreChoice(const std::vector<AutosaveOrphan>&)>;

struct StudioOptions {
  bool useSettings = true;   ///< restore and keep the layout, last parameters, recent files
  bool autosave = true;      ///< write every change to this instance's autosave file
  bool offerRestore = true;  ///< offer the autosaves of instances that died
  bool confirmClose = true;  ///< ask before discarding unsaved changes
  QString autosaveDir;       ///< empty: QStandardPaths::AppDataLocation
  /// The window's size before it is first shown (empty: 1600x960). The default layout is built
  /// for its width, so that the window is shown at exactly this size (`--size`).
  QSize initialSize;
  /// Decides about the orphaned autosaves (empty: the restore dialog).
  RestoreChooser chooseRestore;
  /// Tells the user about an autosave that could not be read and was kept aside (empty: a
  /// warning dialog), or could not be written (empty: the status bar only). The status bar
  /// shows both.
  std::function<void(const QString&)> notify;
};

class DocumentFiles : public QObject {
  Q_OBJECT

 public:
  /// The traces on screen, by mode (the exported traces).
  struct NamedTrace {
    std::string mode;
    const Trace* trace = nullptr;
    bool decimated = false;  ///< only the rows kept for drawing (a long run)
    long samples = 0;        ///< the run's samples
  };
  using NamedTraces = std::vector<NamedTrace>;

  /// `window`: the parent of the dialogs; `plots`: what Export Plot offers.
  DocumentFiles(QWidget* window, StudioDocument* doc, StudioOptions options,
                std::vector<PlotPanel*> plots, std::function<NamedTraces()> traces);
  ~DocumentFiles() override;

  /// Opens a parameter file; on failure shows the error (naming the field) unless `error` is
  /// given, and returns false.
  bool openFile(const QString& path, QString* error = nullptr);
  bool saveFile(const QString& path, QString* error = nullptr);
  /// Writes one CSV per traced mode: <base>-<mode>.csv. Returns the files.
  QStringList exportTraces(const QString& basePath, QString* error = nullptr);
  /// Writes the parameter set for a real controller (json, c, octave, yaml).
  bool exportParameters(const QString& path, const QString& format, QString* error = nullptr);

  void openDialog();
  /// False when cancelled or failed.
  bool saveDialog(bool saveAs);
  void exportPlotDialog(PlotPanel* plot);
  void exportAllPlotsDialog();
  void exportTracesDialog();
  void exportParametersDialog(const QString& format);
  /// The menu that lists the recent files (kept up to date).
  void setRecentMenu(QMenu* menu);
  /// Unsaved changes: asks whether to save them. False: keep the document (cancelled).
  bool confirmDiscard();

  /// Takes this instance's autosave lock, then (from the event loop, after a FILE of the command
  /// line is open) offers the orphaned autosaves: offerRestore().
  void beginAutosave();
  /// Offers every autosave of an instance that died (once): the unreadable ones are kept aside
  /// and reported, the others given to the chooser (the restore dialog).
  void offerRestore();
  bool restoreOffered() const { return restoreOffered_; }
  /// What the user was told about the autosaves (kept aside, not written), in order.
  const QStringList& autosaveNotices() const { return notices_; }
  /// This instance's autosave (null when autosave is off).
  const Autosave* autosaveFiles() const { return autosave_.get(); }
  /// Writes the document to the autosave file.
  void autosave();
  /// A clean exit: the autosave is not offered next time.
  void cleanExit();
  /// The parameter set of the last session (an unreadable one is ignored), tied to its file
  /// when it had one that still reads (unsaved changes come back as one undo step).
  void restoreLastParams(const QSettings& s);
  void saveLastParams(QSettings& s) const;
  /// What Export Parameters suggests for `format` (json, c, octave, yaml): docs/export.md's names.
  static QString defaultExportName(const QString& format);

 signals:
  /// A file was written ("Wrote ...").
  void wrote(const QString& message);
  /// A problem with the autosave the user must know of (for the status bar).
  void autosaveProblem(const QString& message);

 private:
  void addRecent(const QString& path);
  /// Tells the user (status bar, StudioOptions::notify, else a warning dialog if `dialog`).
  void tell(const QString& message, bool dialog);
  void rebuildRecentMenu();

  QWidget* window_;
  StudioDocument* doc_;
  StudioOptions options_;
  std::vector<PlotPanel*> plots_;
  std::function<NamedTraces()> traces_;
  std::unique_ptr<Autosave> autosave_;
  QMenu* recentMenu_ = nullptr;
  bool restoreOffered_ = false;
  bool autosaveFailed_ = false;
  QStringList notices_;
};

}  // namespace fivebar::ui
