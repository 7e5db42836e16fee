#include "ui/model/study.h"

namespace fivebar::ui {

int runIndex(const StudyResult& r, const std::string& mode) {
  for (size_t i = 0; i < r.runs.size(); ++i)
    if (r.runs[i].mode == mode) return static_cast<int>(i);
  return -1;
}

}  // namespace fivebar::ui
