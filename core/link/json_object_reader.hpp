#pragma once
// Typed, bounded reading of the fields of a JSON object, for the message decoders. The first
// problem is kept as a BAD_PAYLOAD LinkError that says which field, what was expected and what
// came; later reads do nothing once a problem is recorded. Nothing here throws.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/link/error_code.hpp"

namespace fivebar::link {

class JsonObjectReader {
 public:
  /// `what` prefixes every message ("WELCOME payload"). Precondition: object.is_object().
  JsonObjectReader(const nlohmann::json& object, std::string what);

  /// A UTF-8 string of minBytes..maxBytes bytes. Absent: an error, unless `optional`.
  bool text(const char* key, std::string& out, std::size_t minBytes, std::size_t maxBytes,
            bool optional = false);
  /// An integer in [min, max]. Absent: an error, unless `optional` (then `out` is kept).
  bool integer(const char* key, std::uint64_t& out, std::uint64_t min, std::uint64_t max,
               bool optional = false);
  /// A number, finite and strictly positive.
  bool positiveNumber(const char* key, double& out);
  /// An array of at most maxItems strings of minBytes..maxBytes bytes each.
  bool textArray(const char* key, std::vector<std::string>& out, std::size_t maxItems,
                 std::size_t minBytes, std::size_t maxBytes);
  /// An object of at most maxItems string members of at most maxBytes bytes (keys and values).
  bool textMap(const char* key, std::map<std::string, std::string>& out, std::size_t maxItems,
               std::size_t maxBytes);
  /// A member that must be an object; nullptr (and an error) otherwise.
  const nlohmann::json* object(const char* key);
  /// A member of any type; nullptr (and an error) if absent.
  const nlohmann::json* any(const char* key);
  /// Records a problem found by the caller: "<what>: field '<key>' <problem>".
  void fail(const char* key, const std::string& problem);

  bool ok() const { return !error_.has_value(); }
  const std::optional<LinkError>& error() const { return error_; }

 private:
  const nlohmann::json* member(const char* key, bool optional);
  static std::string describe(const nlohmann::json& value);

  const nlohmann::json& object_;
  std::string what_;
  std::optional<LinkError> error_;
};

}  // namespace fivebar::link
