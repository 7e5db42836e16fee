// libFuzzer target: the scenario file reader (scenarioFromJson(parseJsonText(...))) on
// arbitrary text, and the trajectory of what it accepts. Invariants (a break aborts):
//  - a valid scenario, or ParamError with a non-empty field and bound and a bounded message;
//    nothing else escapes;
//  - a valid scenario round-trips through scenarioToJson;
//  - its trajectory is built or refused with ParamError / KinematicsError (never a crash), and
//    when built, its duration and its points are finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "core/common/error.hpp"
#include "core/control/trajectory.hpp"
#include "tests/fuzz/reader_fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fivebar;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ScenarioParams s;
  if (!fuzz::acceptedOrRefused("scenario_fuzz", [&] {
        s = scenarioFromJson(parseJsonText(text, "fuzz.json"), "fuzz.json");
      }))
    return 0;
  try {
    const nlohmann::json j = scenarioToJson(s);
    if (scenarioToJson(scenarioFromJson(j, "round trip")) != j)
      fuzz::fail("scenario_fuzz", "round trip differs: " + j.dump().substr(0, 2000));
  } catch (const std::exception& e) {
    fuzz::fail("scenario_fuzz", std::string("a valid scenario does not read back: ") + e.what());
  }
  if (s.segments.size() > 200) return 0;  // the trajectory's own cost is h13work's benchmark
  try {
    const Trajectory t = Trajectory::fromScenario(s);
    const double d = t.duration();
    if (!std::isfinite(d) || d < 0) fuzz::fail("scenario_fuzz", "non-finite duration");
    for (int k = 0; k <= 8; ++k) {
      const auto r = t.eval(d * k / 8.0);
      if (!r.x.allFinite() || !r.xd.allFinite() || !r.xdd.allFinite())
        fuzz::fail("scenario_fuzz", "non-finite reference at t = " + std::to_string(d * k / 8.0));
    }
  } catch (const ParamError&) {
  } catch (const KinematicsError&) {
  } catch (const std::exception& e) {
    fuzz::fail("scenario_fuzz", std::string("trajectory escaped: ") + e.what());
  }
  return 0;
}
