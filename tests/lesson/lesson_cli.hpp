#pragma once
// `fivebar` run from a lesson test (FIVEBAR_CLI: the binary's path), in a scratch directory.

#include <string>

#include "tests/robustness/robustness_support.hpp"

namespace fivebar::lesson_test {

struct Result {
  int code = -1;  ///< -1: killed by a signal or timed out
  std::string out, err;
};

inline Result cli(const fivebar::robustness::Scratch& s, const std::string& args) {
  const fivebar::robustness::RunResult r = s.run("'" FIVEBAR_CLI "' " + args);
  return {r.timedOut || r.signal ? -1 : r.code, r.out, r.err};
}

}  // namespace fivebar::lesson_test
