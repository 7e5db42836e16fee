#include "core/sim/trace.hpp"

#include <cstdio>

namespace fivebar {

const std::array<const char*, kNumCols>& traceColumnNames() {
  static const std::array<const char*, kNumCols> n{
      "t",       "x_ref",   "y_ref",    "vx_ref",  "vy_ref", "ax_ref", "ay_ref", "x",
      "y",       "vx",      "vy",       "u_x",     "u_y",    "v_x",    "v_y",    "d",
      "q1",      "q2",      "tau1",     "tau2",    "k",      "umax_x", "umax_y", "d_lat",
      "gamma_x", "gamma_y", "loop_gap", "segment", "part"};
  return n;
}

std::vector<double> Trace::column(int c) const {
  std::vector<double> out;
  out.reserve(rows.size());
  for (const Row& r : rows) out.push_back(r[c]);
  return out;
}

std::string Trace::csv() const {
  std::string s;
  s.reserve(rows.size() * kNumCols * 14 + 256);
  const auto& names = traceColumnNames();
  for (int c = 0; c < kNumCols; ++c) {
    s += names[c];
    s += c + 1 < kNumCols ? ',' : '\n';
  }
  char buf[32];
  for (const Row& r : rows) {
    for (int c = 0; c < kNumCols; ++c) {
      const int n = (c == kK || c == kSegment || c == kPart)
                        ? std::snprintf(buf, sizeof buf, "%d", static_cast<int>(r[c]))
                        : std::snprintf(buf, sizeof buf, "%.17g", r[c]);
      s.append(buf, static_cast<size_t>(n));
      s += c + 1 < kNumCols ? ',' : '\n';
    }
  }
  return s;
}

}  // namespace fivebar
