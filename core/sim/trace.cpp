#include "core/sim/trace.hpp"

#include <charconv>

namespace fivebar {

const std::array<const char*, kNumCols>& traceColumnNames() {
  static const std::array<const char*, kNumCols> n{
      "t",       "x_ref",   "y_ref",    "vx_ref",  "vy_ref", "ax_ref", "ay_ref", "x",
      "y",       "vx",      "vy",       "u_x",     "u_y",    "v_x",    "v_y",    "d",
      "q1",      "q2",      "tau1",     "tau2",    "k",      "umax_x", "umax_y", "d_lat",
      "gamma_x", "gamma_y", "loop_gap", "segment", "part",   "sdot"};
  return n;
}

std::vector<double> Trace::column(int c) const {
  std::vector<double> out;
  out.reserve(rows.size());
  for (const Row& r : rows) out.push_back(r[c]);
  return out;
}

std::string traceCsvHeader() {
  std::string s;
  const auto& names = traceColumnNames();
  for (int c = 0; c < kNumCols; ++c) {
    s += names[c];
    s += c + 1 < kNumCols ? ',' : '\n';
  }
  return s;
}

void appendTraceCsvRow(std::string& s, const Trace::Row& r) {
  // std::to_chars with a precision prints as printf("%.17g") does (and "%d" for the integer
  // columns), byte for byte, about four times faster: a long streamed trace is mostly this.
  char buf[64];
  for (int c = 0; c < kNumCols; ++c) {
    const std::to_chars_result res =
        (c == kK || c == kSegment || c == kPart)
            ? std::to_chars(buf, buf + sizeof buf, static_cast<int>(r[c]))
            : std::to_chars(buf, buf + sizeof buf, r[c], std::chars_format::general, 17);
    s.append(buf, res.ptr);
    s += c + 1 < kNumCols ? ',' : '\n';
  }
}

std::string Trace::csv() const {
  std::string s;
  s.reserve(rows.size() * kNumCols * 14 + 256);
  s += traceCsvHeader();
  for (const Row& r : rows) appendTraceCsvRow(s, r);
  return s;
}

}  // namespace fivebar
