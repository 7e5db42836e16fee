#pragma once
// The studio's files: opening and saving parameter sets (asking before unsaved changes are
// discarded), the recent files, the exports (plots, traces, the parameters for a controller),
// the autosave with its offer to restore after an unclean exit, and the last parameter set
// kept in QSettings.

#include <QObject>
#include <QString>
#include <QStringList>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/sim/trace.hpp"

class QMenu;
class QSettings;
class QWidget;

namespace fivebar::ui {

class Autosave;
class PlotPanel;
class StudioDocument;

struct StudioOptions {
  bool useSettings = true;   ///< restore and keep the layout, last parameters, recent files
  bool autosave = true;      ///< write every change to the autosave file
  bool offerRestore = true;  ///< ask to restore an autosave after an unclean exit
  bool confirmClose = true;  ///< ask before discarding unsaved changes
  QString autosaveDir;       ///< empty: QStandardPaths::AppDataLocation
};

class DocumentFiles : public QObject {
  Q_OBJECT

 public:
  /// The traces on screen, by mode (the exported traces).
  using NamedTraces = std::vector<std::pair<std::string, const Trace*>>;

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

  /// Offers an autosave left by an unclean exit, then marks this session as running.
  void beginAutosave();
  /// Writes the document to the autosave file.
  void autosave();
  /// A clean exit: the autosave is not offered next time.
  void cleanExit();
  /// The parameter set of the last session (an unreadable one is ignored).
  void restoreLastParams(const QSettings& s);
  void saveLastParams(QSettings& s) const;

 signals:
  /// A file was written ("Wrote ...").
  void wrote(const QString& message);

 private:
  void addRecent(const QString& path);
  void rebuildRecentMenu();

  QWidget* window_;
  StudioDocument* doc_;
  StudioOptions options_;
  std::vector<PlotPanel*> plots_;
  std::function<NamedTraces()> traces_;
  std::unique_ptr<Autosave> autosave_;
  QMenu* recentMenu_ = nullptr;
};

}  // namespace fivebar::ui
