#pragma once
// The immutable results the studio draws: one simulated scenario for several modes, and the
// geometry that goes with it. Produced by SimulationWorker (instant runs) and, frame by frame,
// read out of RealtimeRunner (real-time runs); plots only draw these.

#include <QMetaType>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/analysis/analysis.hpp"
#include "core/control/trajectory.hpp"
#include "core/model/workspace_boundary.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/trace.hpp"

namespace fivebar::ui {

/// One mode's run.
struct ModeRun {
  std::string mode;
  /// Never null (empty when the run could not start). A long run's trace is decimated for
  /// drawing (TraceDecimator: the extreme rows of each pixel column), see `decimated`.
  std::shared_ptr<const Trace> trace;
  long samples = 0;        ///< controller samples the run produced (trace->size() unless decimated)
  bool decimated = false;  ///< trace holds only the rows kept for drawing
  /// Time each axis (x, y) spent saturated over the whole run (axisSaturationTime), counted
  /// as the run went: a decimated trace cannot tell it.
  std::array<double, 2> axisSaturation{0.0, 0.0};
  Metrics metrics;
  std::string error;       ///< set when the run could not start (e.g. a ParamError)
  std::string errorField;  ///< ParamError::field() of that error
  bool diverged() const { return metrics.diverged; }
};

struct StudyResult {
  unsigned long long generation = 0;
  ParamSet params;
  std::vector<ModeRun> runs;                          ///< in the requested order
  std::shared_ptr<const Trajectory> trajectory;       ///< null when it could not be built
  std::shared_ptr<const WorkspaceBoundary> boundary;  ///< never null after a run
  /// The frequency-domain analysis (Nyquist loci, -1/N, harmonic balance) of the same set;
  /// null when it failed (analysisError).
  std::shared_ptr<const analysis::AnalysisResult> analysis;
  std::string analysisError;
  std::string error;  ///< the whole study failed (invalid scenario, ...)
  std::string errorField;
  double elapsedMs = 0;  ///< wall time of the study
  double analysisMs = 0;
  bool cancelled = false;
};
using StudyPtr = std::shared_ptr<const StudyResult>;

/// The index of `mode` in result.runs, or -1.
int runIndex(const StudyResult& r, const std::string& mode);

}  // namespace fivebar::ui

Q_DECLARE_METATYPE(fivebar::ui::StudyPtr)
