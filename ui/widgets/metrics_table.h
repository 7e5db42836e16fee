#pragma once
// The absolute metrics of every mode of the study on screen (issue #18, beside the normalized
// Fig. 14 bars): one row per mode, one column per metric of Section V with its unit (d_max in
// mm, Delta_A in mm^2, ...), as `fivebar run --metrics` gives them; diverged runs say so.

#include <QFont>
#include <QTableWidget>
#include <vector>

#include "ui/model/study.h"

namespace fivebar::ui {

class MetricsTable : public QTableWidget {
  Q_OBJECT

 public:
  explicit MetricsTable(QWidget* parent = nullptr);
  void setStudy(const StudyResult& r);
  /// The header of metric column i ("d_max [mm]").
  QString columnTitle(int column) const;

 private:
  /// Sets a cell's text, colour (invalid: the default) and tool tip where they differ.
  void setCell(int row, int column, const QString& text, const QColor& color,
               const QString& tip = {});
  /// Widens each column to its widest text; `shrink`: narrows it too.
  void fitColumns(bool shrink);

  QStringList modes_;  ///< the modes of the rows shown
  // The header sections' size hints, for this font and style.
  std::vector<int> headerHints_;
  QFont headerFont_;
  const QStyle* headerStyle_ = nullptr;
};

}  // namespace fivebar::ui
