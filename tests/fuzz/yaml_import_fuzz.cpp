// libFuzzer target: the ROS 2 parameter file reader (importParams(text, "yaml"): yaml-cpp's
// events through the bounded tree builder, the flattened arrays rebuilt, the strict reader and
// validate) on arbitrary text. Invariants (a break aborts):
//  - a valid ParamSet, or ParamError with a non-empty field and bound and a bounded message;
//    nothing else escapes;
//  - a valid set round-trips through the yaml export: exported, it imports to the same
//    canonical text.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "core/common/error.hpp"
#include "core/io/export.hpp"
#include "tests/fuzz/reader_fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fivebar;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ParamSet p;
  if (!fuzz::acceptedOrRefused("yaml_import_fuzz", [&] { p = importParams(text, "yaml"); }))
    return 0;
  try {
    const ParamSet back = importParams(exportParams(p, "yaml"), "yaml");
    if (canonicalText(back) != canonicalText(p))
      fuzz::fail("yaml_import_fuzz", "round trip differs: " + canonicalText(p));
  } catch (const std::exception& e) {
    fuzz::fail("yaml_import_fuzz", std::string("a valid set does not round-trip: ") + e.what());
  }
  return 0;
}
