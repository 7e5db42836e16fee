#include "ui/widgets/metrics_table.h"

#include <QHeaderView>
#include <QStyle>
#include <algorithm>
#include <cmath>

#include "ui/model/mode_style.h"
#include "ui/model/sweep_worker.h"

namespace fivebar::ui {

MetricsTable::MetricsTable(QWidget* parent) : QTableWidget(parent) {
  setObjectName("metrics_table");
  QStringList heads;
  for (const std::string& m : metricNames()) heads << metricAxisTitle(m);
  heads << tr("diverged");
  setColumnCount(static_cast<int>(heads.size()));
  setHorizontalHeaderLabels(heads);
  for (int c = 0; c < columnCount(); ++c)
    if (c < static_cast<int>(metricNames().size()))
      horizontalHeaderItem(c)->setToolTip(
          QString::fromStdString(metricNames()[static_cast<size_t>(c)]));
  setEditTriggers(QAbstractItemView::NoEditTriggers);
  setSelectionBehavior(QAbstractItemView::SelectRows);
  // The columns are sized here, by the widths of their texts (fitColumns), not by the header's
  // ResizeToContents, which lays out every cell again at each change of a value (a parameter
  // change, many per second while a slider is dragged). Rows hold one line each.
  horizontalHeader()->setSectionResizeMode(QHeaderView::Interactive);
  horizontalHeader()->setStretchLastSection(true);
  verticalHeader()->setSectionResizeMode(QHeaderView::Fixed);
  // As tall as a row's contents (the text, the 16 px mode icon), as ResizeToContents made them.
  const int rowHeight = std::max(fontMetrics().height(), 16) + 6;
  verticalHeader()->setMinimumSectionSize(
      std::min(verticalHeader()->minimumSectionSize(), rowHeight));
  verticalHeader()->setDefaultSectionSize(rowHeight);
  setAlternatingRowColors(true);
  for (int c = 0; c < columnCount(); ++c)
    horizontalHeader()->resizeSection(c, horizontalHeader()->sectionSizeHint(c));
}

QString MetricsTable::columnTitle(int column) const {
  const QTableWidgetItem* h = horizontalHeaderItem(column);
  return h ? h->text() : QString();
}

void MetricsTable::setCell(int row, int column, const QString& text, const QColor& color,
                           const QString& tip) {
  QTableWidgetItem* item = this->item(row, column);
  if (!item) {
    item = new QTableWidgetItem;
    if (column < static_cast<int>(metricNames().size()))
      item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    setItem(row, column, item);
  }
  // Each setter tells the view: only what changed.
  if (item->text() != text) item->setText(text);
  if (!color.isValid()) {
    // The default colour: the role cleared (an empty brush would draw no text at all).
    if (item->data(Qt::ForegroundRole).isValid()) item->setData(Qt::ForegroundRole, QVariant());
  } else if (item->foreground() != QBrush(color)) {
    item->setForeground(color);
  }
  if (item->toolTip() != tip) item->setToolTip(tip);
}

void MetricsTable::fitColumns(bool shrink) {
  // As wide as the widest text of the column and its header (the last one stretches); while
  // the same modes are shown (a slider dragged), a column only grows: it does not jump back
  // and forth with the digits of its values.
  const QFontMetrics fm(font());
  const int pad = 2 * style()->pixelMetric(QStyle::PM_FocusFrameHMargin, nullptr, this) + 10;
  // The headers' hints once per font and style (the header asks the style for each: 0.1 ms
  // a study); the header texts are set once, in the constructor.
  if (headerHints_.size() != static_cast<size_t>(columnCount()) || headerFont_ != font() ||
      headerStyle_ != style()) {
    headerHints_.clear();
    for (int c = 0; c < columnCount(); ++c)
      headerHints_.push_back(horizontalHeader()->sectionSizeHint(c));
    headerFont_ = font();
    headerStyle_ = style();
  }
  for (int c = 0; c + 1 < columnCount(); ++c) {
    int w = headerHints_[static_cast<size_t>(c)];
    for (int row = 0; row < rowCount(); ++row)
      if (const QTableWidgetItem* it = item(row, c))
        w = std::max(w, fm.horizontalAdvance(it->text()) + pad);
    const int now = horizontalHeader()->sectionSize(c);
    if (w > now || (shrink && w < now)) horizontalHeader()->resizeSection(c, w);
  }
}

void MetricsTable::setStudy(const StudyResult& r) {
  QStringList modes;
  for (const ModeRun& run : r.runs) modes << QString::fromStdString(run.mode);
  const bool newModes = modes != modes_;
  modes_ = modes;
  if (rowCount() != static_cast<int>(r.runs.size())) setRowCount(static_cast<int>(r.runs.size()));
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const ModeRun& run = r.runs[i];
    const int row = static_cast<int>(i);
    if (newModes || !verticalHeaderItem(row))
      setVerticalHeaderItem(row, new QTableWidgetItem(modeIcon(run.mode), modeLabel(run.mode)));
    const QColor grey = run.diverged() ? QColor(160, 160, 160) : QColor();
    for (size_t c = 0; c < metricNames().size(); ++c) {
      const std::string& m = metricNames()[c];
      QString text;
      if (!run.error.empty())
        text = tr("error");
      else {
        const double v = metricValue(run.metrics, m) * metricDisplayScale(m);
        text = std::isfinite(v) ? QString::number(v, 'g', 4) : tr("–");
      }
      setCell(row, static_cast<int>(c), text, grey);
    }
    if (run.diverged())
      setCell(row, columnCount() - 1, tr("at %1 s").arg(run.metrics.t_diverged, 0, 'f', 3),
              QColor(190, 30, 30), QString::fromStdString(run.metrics.reason));
    else
      setCell(row, columnCount() - 1, tr("no"), QColor());
  }
  fitColumns(newModes);
}

}  // namespace fivebar::ui
