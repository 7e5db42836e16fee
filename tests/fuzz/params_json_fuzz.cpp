// libFuzzer target: the parameter file reader (paramsFromText: parseJsonText's bounded SAX
// parse, the strict schema reader, validate) on arbitrary text. Invariants (a break aborts):
//  - the text is a valid ParamSet, or ParamError is thrown with a non-empty field and bound and
//    a bounded message; nothing else escapes (no crash, no other exception);
//  - a valid set round-trips: its JSON text reads back to the same canonical text and hash.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "core/common/error.hpp"
#include "tests/fuzz/reader_fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fivebar;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ParamSet p;
  if (!fuzz::acceptedOrRefused("params_json_fuzz", [&] { p = paramsFromText(text, "fuzz.json"); }))
    return 0;
  try {
    const std::string canon = canonicalText(p);
    const ParamSet back = paramsFromText(toJson(p).dump(2), "round trip");
    if (canonicalText(back) != canon)
      fuzz::fail("params_json_fuzz", "round trip differs: " + canon);
    if (paramsHash(back) != paramsHash(p)) fuzz::fail("params_json_fuzz", "hash differs");
  } catch (const std::exception& e) {
    fuzz::fail("params_json_fuzz", std::string("a valid set does not read back: ") + e.what());
  }
  return 0;
}
