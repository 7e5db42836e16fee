#pragma once
// Helpers of the export tests: scratch directories, files, external commands.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace fivebar::test {

/// A fresh directory under the build tree, named after the running test.
inline std::filesystem::path scratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path d = std::filesystem::path(FIVEBAR_BINARY_DIR) / "test_scratch" /
                                  "export" /
                                  (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << "cannot write " << p;
}

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Runs a shell command; returns its exit status (-1 if it did not exit normally).
inline int shell(const std::string& cmd) {
  const int r = std::system(cmd.c_str());
  if (r == -1 || !WIFEXITED(r)) return -1;
  return WEXITSTATUS(r);
}

inline bool haveCommand(const std::string& name) {
  return shell("command -v " + name + " >/dev/null 2>&1") == 0;
}

/// Single-quoted for the shell (built by appends: GCC 12's -Wrestrict misfires on "'" + s, PR
/// 105329).
inline std::string quote(const std::filesystem::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

}  // namespace fivebar::test
