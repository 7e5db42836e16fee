#pragma once
// Theory panes (issue #16): every plot's "?" opens a short explanation for a student with the
// paper at hand: what the plot shows, its equation (with the paper's number), how to read it,
// one thing to try. The texts are a table in theory.cpp, checked against the paper and the code.

#include <QDialog>
#include <QString>

class QTextBrowser;

namespace fivebar::ui {

class PlotPanel;

struct TheoryText {
  QString title;
  QString html;  ///< empty: no text for this plot
};

/// The explanation of the plot with this id ("workspace", "actuation", ..., "sweep").
TheoryText theoryFor(const QString& plotId);

/// The non-modal window of a plot's explanation (one per plot, a child of it).
class TheoryPopup : public QDialog {
  Q_OBJECT

 public:
  explicit TheoryPopup(PlotPanel* plot);
  QTextBrowser* browser() const { return browser_; }

 private:
  QTextBrowser* browser_ = nullptr;
};

/// Opens (or raises) the explanation of `plot`; returns it.
TheoryPopup* showTheory(PlotPanel* plot);

}  // namespace fivebar::ui
