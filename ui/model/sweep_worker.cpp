#include "ui/model/sweep_worker.h"

#include <QElapsedTimer>
#include <QThread>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/params/schema.hpp"

namespace fivebar::ui {
namespace {

bool nearlyEqual(double a, double b) {
  // Reached and not reached (a cycle time against NaN) differ; two NaN are the same outcome.
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (!std::isfinite(a) || !std::isfinite(b)) return a == b;
  return std::abs(a - b) <= kFlatTolerance * std::max(std::abs(a), std::abs(b));
}

bool sameOutcome(const tune::PointResult& a, const tune::PointResult& b) {
  if (a.metrics.diverged != b.metrics.diverged) return false;
  for (const std::string& m : metricNames())
    if (m != "delta_max" && !nearlyEqual(metricValue(a.metrics, m), metricValue(b.metrics, m)))
      return false;
  return nearlyEqual(a.max_overload, b.max_overload);
}

}  // namespace

tune::SweepAxis makeSweepAxis(const std::string& path, double lo, double hi, int n, bool log) {
  std::string text = path + "=" + numberText(lo) + ":" + numberText(hi) + ":" + std::to_string(n);
  if (log) text += ":log";
  return tune::parseSweepAxis(text, "--vary");
}

const std::vector<std::string>& sweepMetrics() {
  static const std::vector<std::string> m = [] {
    std::vector<std::string> v = metricNames();
    v.emplace_back(kMaxOverload);
    return v;
  }();
  return m;
}

double metricDisplayScale(const std::string& metric) {
  const std::string u = metricUnit(metric);
  if (metric == kMaxOverload) return 1.0;
  if (u == "mm") return 1e3;
  if (u == "mm^2") return 1e6;
  return 1.0;
}

QString metricDisplayUnit(const std::string& metric) {
  if (metric == kMaxOverload) return QStringLiteral("× speed");
  return QString::fromStdString(metricUnit(metric))
      .replace(QStringLiteral("^2"), QStringLiteral("²"));
}

QString metricDisplayLabel(const std::string& metric) {
  if (metric == kMaxOverload) return QStringLiteral("largest speed factor survived");
  return QString::fromStdString(metricLabel(metric));
}

QString metricAxisTitle(const std::string& metric) {
  return QStringLiteral("%1 [%2]").arg(metricDisplayLabel(metric), metricDisplayUnit(metric));
}

double sweepMetricValue(const tune::SweepRow& row, const std::string& metric) {
  if (metric == kMaxOverload) return row.result.max_overload;
  if (row.result.metrics.diverged) return std::nan("");
  return metricValue(row.result.metrics, metric) * metricDisplayScale(metric);
}

std::vector<bool> flatAxes(const tune::SweepResult& r) {
  const size_t axes = r.paths.size();
  std::vector<bool> flat(axes, false);
  if (axes == 0 || r.rows.empty()) return flat;
  // The grid's shape from the rows: the distinct values of each axis, in order.
  std::vector<std::vector<double>> vals(axes);
  for (const auto& row : r.rows)
    for (size_t k = 0; k < axes && k < row.values.size(); ++k)
      if (std::find(vals[k].begin(), vals[k].end(), row.values[k]) == vals[k].end())
        vals[k].push_back(row.values[k]);
  for (size_t k = 0; k < axes; ++k) {
    if (vals[k].size() < 2) continue;
    // Rows that agree on every other axis and on the mode must give the same outcome as the
    // first row of their line along axis k.
    std::map<std::pair<std::vector<double>, int>, const tune::SweepRow*> first;
    bool same = true;
    size_t compared = 0;
    for (const auto& row : r.rows) {
      std::vector<double> others;
      for (size_t j = 0; j < axes; ++j)
        if (j != k) others.push_back(row.values[j]);
      const auto [it, fresh] =
          first.try_emplace({std::move(others), static_cast<int>(row.mode)}, &row);
      if (fresh) continue;
      ++compared;
      if (!sameOutcome(it->second->result, row.result)) {
        same = false;
        break;
      }
    }
    flat[k] = same && compared > 0;
  }
  return flat;
}

QString flatDirectionWhy(const std::string& path) {
  if (path == "anti_windup.T1")
    return QStringLiteral(
        "eq. (14): T1 scales only the effect of delta = u - v (H_delta, eq. 17: "
        "||H_delta||_1 = T1), not the path; with T2 < T1 it bounds where T2 may go");
  return QStringLiteral(
             "No metric of this scenario depends on %1 over the swept range: the closed loop "
             "follows the same path for every value.")
      .arg(QString::fromStdString(path));
}

SweepWorker::SweepWorker(QObject* parent) : QObject(parent) {
  qRegisterMetaType<SweepRunPtr>("fivebar::ui::SweepRunPtr");
}

SweepWorker::~SweepWorker() {
  cancel_ = true;
  if (thread_) {
    thread_->wait();
    delete thread_.data();
  }
}

bool SweepWorker::start(tune::SweepSpec spec, std::string metric, std::string baseHash,
                        QString label, int threads) {
  if (busy_.exchange(true)) return false;
  if (thread_) {
    // The previous sweep's thread has posted its result and is ending: join it.
    thread_->wait();
    delete thread_.data();
  }
  cancel_ = false;
  done_ = 0;
  total_ = 0;
  progressPending_ = false;
  auto run = std::make_shared<SweepRun>();
  run->spec = std::move(spec);
  run->metric = std::move(metric);
  run->baseHash = std::move(baseHash);
  run->label = std::move(label);
  thread_ = QThread::create([this, run, threads] {
    QElapsedTimer clock;
    clock.start();
    tune::SweepCallbacks cb;
    cb.cancel = [this] { return cancel_.load(std::memory_order_relaxed); };
    cb.progress = [this](size_t done, size_t total) {
      done_ = done;
      total_ = total;
      if (progressPending_.exchange(true)) return;
      QMetaObject::invokeMethod(
          this,
          [this] {
            progressPending_ = false;
            emit progress(done_.load(), total_.load());
          },
          Qt::QueuedConnection);
    };
    QString error;
    try {
      run->result = tune::runSweep(run->spec, cb, threads);
    } catch (const std::exception& e) {
      error = QString::fromLocal8Bit(e.what());
    }
    run->elapsedMs = static_cast<double>(clock.nsecsElapsed()) * 1e-6;
    SweepRunPtr done = run;
    QMetaObject::invokeMethod(
        this,
        [this, done, error] {
          busy_ = false;
          if (error.isEmpty())
            emit finished(done);
          else
            emit failed(error);
        },
        Qt::QueuedConnection);
  });
  thread_->setObjectName(QStringLiteral("sweep"));
  thread_->start(QThread::LowPriority);
  return true;
}

void SweepWorker::cancel() {
  cancel_ = true;
}

bool SweepWorker::waitForIdle(int timeoutMs) {
  return !thread_ || thread_->wait(QDeadlineTimer(timeoutMs));
}

}  // namespace fivebar::ui
