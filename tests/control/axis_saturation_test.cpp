// axisSaturationTime on a hand-made trace: each axis counts its own rows with |u_i| > u_max,i
// (strictly: |u| = u_max is not saturated), whatever the other axis does, one sample period
// per row.

#include <gtest/gtest.h>

#include "core/sim/metrics.hpp"

namespace fivebar {
namespace {

Trace::Row row(double ux, double uy, double umaxX, double umaxY) {
  Trace::Row r{};
  r[kUx] = ux;
  r[kUy] = uy;
  r[kUmaxX] = umaxX;
  r[kUmaxY] = umaxY;
  return r;
}

TEST(AxisSaturationTime, CountsEachAxisOwnRows) {
  Trace tr;
  tr.rows = {
      row(10, 0, 25, 25),    // neither
      row(30, 0, 25, 25),    // x
      row(-30, 26, 25, 25),  // x (negative), y
      row(25, -25, 25, 25),  // neither: at the limit
      row(0, -40, 25, 30),   // y (negative)
      row(5, 5, 4, 6),       // x, against a lowered limit
  };
  const auto t = axisSaturationTime(tr, 0.5e-3);
  // x: rows 1, 2, 5 -> 3 x 0.5 ms; y: rows 2, 4 -> 2 x 0.5 ms.
  EXPECT_DOUBLE_EQ(t[0], 1.5e-3);
  EXPECT_DOUBLE_EQ(t[1], 1.0e-3);
}

TEST(AxisSaturationTime, EmptyAndUnsaturatedTracesAreZero) {
  EXPECT_EQ(axisSaturationTime(Trace{}, 1e-3), (std::array<double, 2>{0.0, 0.0}));
  Trace tr;
  tr.rows.assign(100, row(1, -1, 25, 25));
  EXPECT_EQ(axisSaturationTime(tr, 1e-3), (std::array<double, 2>{0.0, 0.0}));
}

}  // namespace
}  // namespace fivebar
