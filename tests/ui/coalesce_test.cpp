// Studies requested faster than they run: a coalesced request lets the running study end and be
// shown, and runs after it (only the newest waiting one); without coalescing the newest
// request outdates the running one, which is never delivered.
#include <gtest/gtest.h>

#include <vector>

#include "tests/ui/ui_test_support.h"

namespace fivebar::ui::test {
namespace {

std::vector<StudyPtr> requestThree(bool coalesce) {
  SimulationWorker w;
  std::vector<StudyPtr> got;
  QObject::connect(&w, &SimulationWorker::finished, [&](StudyPtr s) { got.push_back(s); });
  SimulationWorker::Options o;
  o.analyze = false;
  o.coalesce = coalesce;
  ParamSet p;
  for (const double D : {0.70, 0.80, 0.90}) {
    p.controller.D = D;
    w.submit(p, {"awca", "saturated"}, o);  // back to back: the first still runs
  }
  waitFor([&] { return !got.empty() && got.back()->params.controller.D == 0.90 && !w.busy(); });
  waitFor([] { return false; }, 100);  // nothing more arrives
  return got;
}

TEST(SimulationWorker, ACoalescedRequestLetsTheRunningStudyEndAndRunsAfterIt) {
  const std::vector<StudyPtr> got = requestThree(true);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0]->params.controller.D, 0.70);  // shown, not outdated
  EXPECT_EQ(got[1]->params.controller.D, 0.90);  // 0.80 was replaced while it waited
  EXPECT_GT(got[1]->generation, got[0]->generation);
  for (const StudyPtr& s : got) {
    ASSERT_EQ(s->runs.size(), 2u);
    EXPECT_TRUE(s->runs[0].error.empty());
    EXPECT_GT(s->runs[0].samples, 1000);
  }
}

TEST(SimulationWorker, WithoutCoalescingTheNewestRequestOutdatesTheRunningOne) {
  const std::vector<StudyPtr> got = requestThree(false);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0]->params.controller.D, 0.90);
}

}  // namespace
}  // namespace fivebar::ui::test
