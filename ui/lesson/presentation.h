#pragma once
// Presentation mode (issue #16): for a projector. One or two chosen plots fill the window (the
// lesson step's first plots, else the last-clicked plot and the actuation), every panel, dock,
// toolbar and the status bar hidden, and every font, line width and marker of the plots scaled
// by a factor (View > Presentation scale: 1.25, 1.5, 2). F5 enters and leaves, Escape leaves;
// leaving restores the layout, the toolbars and the plots' own fonts and pens.

#include <QByteArray>
#include <QObject>
#include <QPointer>
#include <QStringList>
#include <functional>
#include <vector>

class QLabel;
class QSplitter;
class QWidget;

namespace fivebar::ui {

class MainWindow;
class PlotPanel;

class PresentationMode : public QObject {
  Q_OBJECT

 public:
  explicit PresentationMode(MainWindow* window);
  ~PresentationMode() override;

  bool active() const { return active_; }
  double scale() const { return scale_; }
  /// The factor for fonts, pens and markers (1 to 3); applied at once when active.
  void setScale(double s);
  /// The plots shown while active (ids; the first largest). Empty: the last-clicked plot and
  /// the actuation. Applied at once when active.
  void setPlots(const QStringList& ids);
  /// The caption above the plots (a lesson's step), empty: none.
  void setCaption(const QString& text);
  /// Called for each plot after entering, leaving or a new arrangement (and again once the new
  /// layout has settled): true when it gave the plot its view (a lesson step's PlotView);
  /// false, or none set: the plot is fitted to its data.
  void setViewKeeper(std::function<bool(PlotPanel*)> keeper) { keeper_ = std::move(keeper); }
  /// The plots on screen (or that enter() would show).
  QStringList shownPlots() const;
  /// The last plot clicked (empty: none yet).
  const QString& lastClicked() const { return lastClicked_; }

  void enter();
  void leave();
  void toggle() { active_ ? leave() : enter(); }

  /// Scales `panel`'s fonts, pens and markers by `factor` (1 restores what the plot drew).
  static void scalePlot(PlotPanel* panel, double factor);

 signals:
  void activeChanged(bool active);

 private:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void arrange();
  void putBack();
  void refit(const std::vector<PlotPanel*>& plots);

  MainWindow* w_;
  bool active_ = false;
  double scale_ = 1.5;
  QStringList plots_;
  QString lastClicked_;
  QString caption_;
  QByteArray savedState_;
  std::vector<QPointer<QWidget>> hiddenBars_;
  QWidget* stage_ = nullptr;
  QLabel* captionLabel_ = nullptr;
  QSplitter* splitter_ = nullptr;
  std::vector<PlotPanel*> onStage_;
  std::function<bool(PlotPanel*)> keeper_;
};

}  // namespace fivebar::ui
