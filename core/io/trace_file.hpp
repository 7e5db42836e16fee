#pragma once
// A trace as a CSV file (one header line, one row per controller sample, full precision).

#include <string>

#include "core/sim/trace.hpp"

namespace fivebar {

/// Writes tr.csv() atomically.
void writeTraceCsv(const std::string& path, const Trace& tr);

}  // namespace fivebar
