// fivebar lesson list | show | check (issue #16): the built-in lessons and lesson files, and
// their checks evaluated by the engine (docs/lessons.md).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli/command.hpp"
#include "core/common/error.hpp"
#include "core/common/utf8.hpp"
#include "core/lesson/lesson.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"

namespace fivebar::cli {
namespace {

/// A lesson's text as printed: a file's title or check cannot drive the terminal.
std::string out(const std::string& s) {
  return toPrintableText(s);
}

struct ShowOpts {
  std::string lesson;
  bool json = false;
};
struct CheckOpts {
  std::vector<std::string> lessons;
};

/// A built-in lesson by id, else a lesson file by path (ParamError naming the file).
lesson::Lesson loadLesson(const std::string& idOrFile) {
  if (const lesson::Lesson* l = lesson::findBuiltinLesson(idOrFile)) return *l;
  return lesson::readLessonFile(idOrFile);
}

int doList() {
  for (const lesson::Lesson& l : lesson::builtinLessons())
    std::cout << out(l.id) << "  " << out(l.title) << "\n";
  return kExitOk;
}

int doShow(const ShowOpts& o) {
  const lesson::Lesson l = loadLesson(o.lesson);
  if (o.json) {
    std::cout << lesson::toJson(l).dump(2) << "\n";
    return kExitOk;
  }
  std::cout << out(l.id) << ": " << out(l.title) << "\n";
  for (std::size_t i = 0; i < l.steps.size(); ++i) {
    const lesson::Step& s = l.steps[i];
    std::cout << "  steps[" << i << "] " << out(s.title) << " (" << s.checks.size() << " checks"
              << (s.exercise ? ", an exercise" : "") << ")\n";
    for (const lesson::Check& c : s.checks) std::cout << "    " << out(c.expr) << "\n";
  }
  return kExitOk;
}

int doCheck(const CheckOpts& o) {
  std::vector<lesson::Lesson> lessons;
  if (o.lessons.empty()) {
    lessons = lesson::builtinLessons();
  } else {
    // Every file validated before any check runs: a bad file is exit 2, named.
    for (const std::string& a : o.lessons) lessons.push_back(loadLesson(a));
  }
  const ParamSet base = lesson::lessonBaseSet();
  std::vector<std::string> failures;
  std::size_t passed = 0, total = 0;
  for (const lesson::Lesson& l : lessons) {
    std::cout << out(l.id) << ": " << out(l.title) << "\n";
    const auto start = std::chrono::steady_clock::now();
    double work = 0;
    for (std::size_t i = 0; i < l.steps.size(); ++i) {
      const lesson::Step& s = l.steps[i];
      std::cout << "  steps[" << i << "] " << out(s.title) << "\n";
      work += lesson::stepCheckWork(base, l, static_cast<int>(i));
      const std::vector<lesson::CheckResult> rs =
          lesson::evaluateChecks(base, l, static_cast<int>(i));
      for (const lesson::CheckResult& r : rs) {
        ++total;
        passed += r.passed ? 1 : 0;
        std::cout << "    " << (r.passed ? "✓ " : "✗ ") << out(r.expr) << "  (" << out(r.reason)
                  << ")\n";
        if (!r.passed)
          failures.push_back(l.id + " steps[" + std::to_string(i) + "] \"" + s.title +
                             "\": check \"" + r.expr + "\" failed: " + r.reason);
      }
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char t[32];
    std::snprintf(t, sizeof t, "%.2f", secs);
    std::cout << "  " << t << " s (estimated engine work " << numberText(work) << " of at most "
              << numberText(lesson::kMaxLessonWork) << " units)\n";
  }
  std::cout << passed << " of " << total << " checks passed in " << lessons.size()
            << (lessons.size() == 1 ? " lesson\n" : " lessons\n");
  for (const std::string& f : failures) std::cerr << "fivebar: " << out(f) << "\n";
  return failures.empty() ? kExitOk : kExitFailure;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static ShowOpts so;
  static CheckOpts co;
  static Action list = [] { return doList(); };
  static Action show = [] { return doShow(so); };
  static Action check = [] { return doCheck(co); };
  CLI::App* l = app.add_subcommand(
      "lesson",
      "the lessons: list the built-in ones, show one, check that their claims still hold "
      "(docs/lessons.md)");
  l->require_subcommand(1);
  CLI::App* li = l->add_subcommand("list", "one line per built-in lesson: its id, then its title");
  CLI::App* sh = l->add_subcommand(
      "show", "a lesson (a built-in id or a lesson file): its steps and checks, or the file");
  sh->add_option("LESSON", so.lesson, "a built-in lesson's id (fivebar lesson list) or a FILE")
      ->required();
  sh->add_flag("--json", so.json, "the lesson as JSON, in the file format the studio reads");
  CLI::App* ch = l->add_subcommand(
      "check",
      "validate lessons (unknown fields, bad paths, values out of bounds: exit 2) and evaluate "
      "every step's checks with the engine of fivebar run --metrics (a failing check: exit 1)");
  ch->add_option("LESSONS", co.lessons,
                 "built-in ids or lesson files (default: every built-in lesson)");
  actions.emplace_back(li, &list);
  actions.emplace_back(sh, &show);
  actions.emplace_back(ch, &check);
});

}  // namespace
}  // namespace fivebar::cli
