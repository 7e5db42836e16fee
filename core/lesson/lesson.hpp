#pragma once
// Lessons (issue #16): a lesson is a file of steps; each step sets part of the parameter set by
// dotted path, says which modes are compared and which plots are shown with what view, may draw
// annotations on a plot, may ask an exercise (predict, then see), and carries checks: claims about
// the engine's results at that step, evaluated by the engine, so that a lesson whose story no
// longer matches the engine fails `fivebar lesson check`.
//
// Layer: core/lesson sits above tune (checks may ask for max_overload, the sweep's bisection).
// Format: docs/lessons.md. Built-in lessons: resources/lessons/*.json, embedded at build time.
//
// CONTRACT (issue #16, shared by the core/CLI and the studio): members may be added, none renamed
// or removed.

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/param_set.hpp"

namespace fivebar::lesson {

/// The plots a step may show (the studio's PlotPanel ids): "workspace", "actuation",
/// "distortion", "positions" (with the governor's path speed sdot(t) under the positions),
/// "velocity_locus", "nyquist", "comparison".
const std::vector<std::string>& plotIds();

/// A plot's view in a step: optional axis ranges (absent: fit to the data) and the lane in focus
/// (a mode name, or empty: the set's mode).
struct PlotView {
  std::string plot;
  std::optional<std::pair<double, double>> x_range, y_range;
  std::string focus;
};

/// Something drawn on a plot in plot coordinates: kind "arrow" (from (x0,y0) to (x1,y1), text at
/// its tail), "label" (text at (x0,y0)), "band" (a horizontal band y0..y1 over the whole x range,
/// or, with "vertical", a band x0..x1; text inside it).
struct Annotation {
  std::string plot;
  std::string kind;  ///< "arrow" | "label" | "band"
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool vertical = false;
  std::string text;
};

/// Predict, then see: a question answered before the step's result is revealed.
struct Exercise {
  std::string question;              ///< rich text
  std::string kind;                  ///< "choice" | "number"
  std::vector<std::string> choices;  ///< kind choice
  int answer_index = -1;             ///< kind choice: index into choices
  double answer = 0, tolerance = 0;  ///< kind number: |given - answer| <= tolerance is right
  std::string unit;                  ///< kind number: the unit the answer is given in
  std::string explanation;           ///< rich text shown with the answer
  /// True when `given` is right (a choice index as text, or a number in `unit`; the locale's
  /// decimal separator is not accepted here: the studio converts). Throws nothing.
  bool isRight(const std::string& given) const;
};

/// One check: a claim (the expression, as written) evaluated by the engine at the step's set.
/// Grammar (docs/lessons.md): `MODE diverges`, `MODE settles`, `MODE.METRIC OP EXPR` with OP one
/// of < <= > >= and EXPR a number, `K * MODE.METRIC` or `MODE.METRIC`; `hb.MODE.VIEW.limit_cycle`
/// and `not hb....` (`hb.linear.full.limit_cycle`: mode, then view); `max_overload(MODE) in
/// [LO, HI]`. MODE: linear, saturated, awcs, awca, ...
/// METRIC: every name of metricNames() plus u_peak, in SI units; a number may carry a unit
/// suffix of the metric's dimension (`awca.overshoot <= 1 mm`). Also (core/lesson/check_expr.hpp):
/// `hb.MODE.VIEW.VALUE OP NUMBER` (uhat_rel, w, re, margin, min_re), `margins.LOOP.MARGIN OP
/// NUMBER` (the nominal loops' margins), `norms.NORM OP NUMBER` (Hdelta_L1 of eq. 17, ...).
struct Check {
  std::string expr;
};

struct Step {
  std::string title;
  std::string text;                ///< rich text (HTML subset Qt renders; Unicode equations)
  nlohmann::json params;           ///< a partial parameter set: {"dotted.path": value, ...}
  std::vector<std::string> modes;  ///< the modes compared (empty: the studio's default four)
  std::vector<std::string> plots;  ///< the plots shown, first = largest (ids of plotIds())
  std::vector<PlotView> views;
  std::vector<Annotation> annotations;
  std::vector<Check> checks;
  std::optional<Exercise> exercise;
};

struct Lesson {
  std::string id;  ///< the file's base name for built-ins ("01-windup")
  std::string title;
  std::string summary;    ///< one paragraph, rich text
  nlohmann::json params;  ///< a partial set applied to the base before every step's own params
  std::vector<Step> steps;
};

/// The largest lesson file read (checked before parsing): 1 MiB.
inline constexpr std::size_t kMaxLessonBytes = std::size_t{1} << 20;
/// The most steps of a lesson, and checks of a step (a lesson's checks are engine time).
inline constexpr std::size_t kMaxLessonSteps = 64, kMaxStepChecks = 32;

/// The engine budget of a lesson's checks (`fivebar lesson check`, the studio's marks), so that
/// one file cannot hold the engine for hours: the estimated work of every step's runs, summed
/// over the lesson, in units of one model-plant integration sub-step (about 1 us on a 2020s
/// core; measured: docs/lessons.md). A run costs, per controller sample, kControllerSampleWork
/// plus plant.substeps times 1 (ideal, model) or kBulletSubstepWork (bullet); a run's samples
/// are its length (simulation.t_end, else the scenario's duration) / controller.Ts; a
/// max_overload check costs the bisection's runs, each at the slowest speed factor it tries
/// (0.25: the longest run); the frequency domain (hb., margins., norms.) kAnalysisWork.
/// parseLesson refuses a lesson beyond kMaxLessonWork (about 10 minutes), naming the step.
inline constexpr double kMaxLessonWork = 6e8;
inline constexpr double kControllerSampleWork = 2, kBulletSubstepWork = 25, kAnalysisWork = 2e5;

/// Parses and validates a lesson file's text (JSON; bounded before parsing). Throws ParamError
/// naming the step and field ("steps[2].params.anti_windup.T2"), the bound and the value, for an
/// unknown field, a bad parameter path, a value out of its schema bounds, an unknown plot, mode
/// or check that does not parse, a NUL byte, a run beyond the sample-count limit, checks beyond
/// the engine budget (kMaxLessonWork). `origin` names the file in messages.
Lesson parseLesson(const std::string& text, const std::string& origin);
/// Reads a lesson file (through the bounded reader) and parses it.
Lesson readLessonFile(const std::string& path);
/// The lesson as JSON, in the file's format (`fivebar lesson show ID --json`).
nlohmann::json toJson(const Lesson& l);

/// The built-in lessons, in order (ids "01-..." .. "07-...").
const std::vector<Lesson>& builtinLessons();
/// nullptr when no built-in lesson has this id.
const Lesson* findBuiltinLesson(const std::string& id);

/// The set of a step: `base` with the step's params applied, validated (cross-field bounds
/// included). Throws ParamError naming the step's field. Steps are independent: each applies
/// its params to the same base (the lesson's start set with the lesson's params), not to the
/// previous step's result.
ParamSet applyStep(const ParamSet& base, const Lesson& lesson, int step_index);

/// The estimated engine work of step step_index's checks at applyStep(base, lesson, step_index)
/// (units and cost model: kMaxLessonWork). Throws ParamError as applyStep, and naming the check
/// for a max_overload run beyond the sample-count limit (kMaxRunSamples).
double stepCheckWork(const ParamSet& base, const Lesson& lesson, int step_index);

struct CheckResult {
  std::string expr;
  bool passed = false;
  std::string reason;  ///< what the engine found ("awca.d_lat_max = 3.1e-06 m, bound 1.2e-05 m")
  bool cancelled = false;  ///< the runs were cancelled before the check could be decided
};

/// Evaluates every check of step step_index at applyStep(base, lesson, step_index) (runs the needed
/// modes once each; thread-safe; `cancel` polled inside the runs). Throws ParamError for a set the
/// engine refuses.
std::vector<CheckResult> evaluateChecks(const ParamSet& base, const Lesson& lesson, int step_index,
                                        const std::function<bool()>& cancel = {});

/// The start set of every lesson: the defaults (ParamSet{}).
ParamSet lessonBaseSet();

}  // namespace fivebar::lesson
