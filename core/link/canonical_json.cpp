#include "core/link/canonical_json.hpp"

#include "core/common/sha256.hpp"
#include "core/link/json_text.hpp"

namespace fivebar::link {

Decoded<std::string> canonicalJson(std::string_view text) {
  Decoded<nlohmann::json> parsed = parseJsonStrict(text, "parameter set");
  if (!parsed) {
    return parsed.error();
  }
  return dumpJson(parsed.value());
}

Decoded<std::string> parameterSetHash(std::string_view text) {
  Decoded<std::string> canonical = canonicalJson(text);
  if (!canonical) {
    return canonical.error();
  }
  return sha256Hex(canonical.value());
}

}  // namespace fivebar::link
