#pragma once
// Validation that reports every violation, not only the first: what the controller answers an
// upload with (PARAMS_REJECTED lists all of them, docs/link-protocol.md 8.1/8.3). validate()
// (param_set.hpp) is the same check, throwing the first violation.

#include <cstddef>
#include <vector>

#include "core/common/error.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

/// Every violation of the schema's bounds (static and cross-field), in the order validate()
/// meets them, at most `limit`; empty when the set is valid. The first element is what
/// validate() throws.
std::vector<ParamError> validateAll(const ParamSet& p, std::size_t limit = 256);

}  // namespace fivebar
