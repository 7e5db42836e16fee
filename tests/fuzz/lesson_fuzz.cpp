// libFuzzer target: the lesson reader (parseLesson: the NUL and size bounds, parseJsonText's
// bounded SAX parse, the strict lesson format, every step's parameters, the check grammar, the
// runs' sample-count limit and the engine budget) on arbitrary text. No engine run: the checks
// are parsed and costed, not evaluated. Invariants (a break aborts):
//  - the text is a valid lesson, or ParamError is thrown with a non-empty field and bound and a
//    bounded message; nothing else escapes (no crash, no other exception);
//  - a valid lesson is within the engine budget and round-trips: toJson's text reads back to
//    the same JSON.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "core/lesson/lesson.hpp"
#include "tests/fuzz/reader_fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fivebar;
  const std::string text(reinterpret_cast<const char*>(data), size);
  lesson::Lesson l;
  if (!fuzz::acceptedOrRefused("lesson_fuzz", [&] { l = lesson::parseLesson(text, "fuzz.json"); }))
    return 0;
  try {
    double work = 0;
    for (std::size_t i = 0; i < l.steps.size(); ++i)
      work += lesson::stepCheckWork(lesson::lessonBaseSet(), l, static_cast<int>(i));
    if (!(work <= lesson::kMaxLessonWork))
      fuzz::fail("lesson_fuzz", "accepted beyond the engine budget: " + std::to_string(work));
    const nlohmann::json j = lesson::toJson(l);
    const lesson::Lesson back = lesson::parseLesson(j.dump(2), "round trip");
    if (lesson::toJson(back) != j) fuzz::fail("lesson_fuzz", "round trip differs: " + j.dump());
  } catch (const std::exception& e) {
    fuzz::fail("lesson_fuzz", std::string("a valid lesson does not read back: ") + e.what());
  }
  return 0;
}
