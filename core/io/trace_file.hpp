#pragma once
// A trace as a CSV file (one header line, one row per controller sample, full precision).

#include <string>
#include <vector>

#include "core/sim/trace.hpp"

namespace fivebar {

/// Writes tr.csv() atomically (writeFileAtomic; a target that is one of inputsToProtect is
/// refused).
void writeTraceCsv(const std::string& path, const Trace& tr,
                   const std::vector<std::string>& inputsToProtect = {});

}  // namespace fivebar
