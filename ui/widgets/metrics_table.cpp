#include "ui/widgets/metrics_table.h"

#include <QHeaderView>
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
  horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  horizontalHeader()->setStretchLastSection(true);
  verticalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  setAlternatingRowColors(true);
}

QString MetricsTable::columnTitle(int column) const {
  const QTableWidgetItem* h = horizontalHeaderItem(column);
  return h ? h->text() : QString();
}

void MetricsTable::setStudy(const StudyResult& r) {
  setRowCount(static_cast<int>(r.runs.size()));
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const ModeRun& run = r.runs[i];
    const int row = static_cast<int>(i);
    auto* head = new QTableWidgetItem(modeIcon(run.mode), modeLabel(run.mode));
    setVerticalHeaderItem(row, head);
    for (size_t c = 0; c < metricNames().size(); ++c) {
      const std::string& m = metricNames()[c];
      QString text;
      if (!run.error.empty())
        text = tr("error");
      else {
        const double v = metricValue(run.metrics, m) * metricDisplayScale(m);
        text = std::isfinite(v) ? QString::number(v, 'g', 4) : tr("–");
      }
      auto* item = new QTableWidgetItem(text);
      item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      if (run.diverged()) item->setForeground(QColor(160, 160, 160));
      setItem(row, static_cast<int>(c), item);
    }
    auto* d = new QTableWidgetItem(
        run.diverged() ? tr("at %1 s").arg(run.metrics.t_diverged, 0, 'f', 3) : tr("no"));
    if (run.diverged()) {
      d->setForeground(QColor(190, 30, 30));
      d->setToolTip(QString::fromStdString(run.metrics.reason));
    }
    setItem(row, columnCount() - 1, d);
  }
}

}  // namespace fivebar::ui
