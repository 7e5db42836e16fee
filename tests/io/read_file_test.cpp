// readBoundedTextFile (core/io/read_file.hpp): regular files of at most the bound are read
// whole; anything else is refused naming the path and what it is, without blocking or reading
// without end.
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/io/read_file.hpp"

namespace {

namespace fs = std::filesystem;
using fivebar::kMaxInputFileBytes;
using fivebar::ParamError;
using fivebar::readBoundedTextFile;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "fivebar-read-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name, std::ios::binary) << text;
    return (path / name).string();
  }
};

/// The ParamError of reading `path`, or a failure if it reads.
ParamError refusal(const std::string& path, std::size_t max = kMaxInputFileBytes) {
  try {
    readBoundedTextFile(path, "parameter file", max);
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << path << " was read";
  return ParamError("", "", "");
}

TEST(ReadBoundedTextFile, ReadsARegularFileWhole) {
  TempDir d;
  const std::string text = std::string("{\"a\": 1}\n") + std::string(100000, ' ') + "\0x";
  EXPECT_EQ(readBoundedTextFile(d.write("a.json", text), "parameter file"), text);
  EXPECT_EQ(readBoundedTextFile(d.write("empty.json", ""), "parameter file"), "");
  // Exactly the bound is read; one byte more is refused, naming the size and the bound.
  EXPECT_EQ(readBoundedTextFile(d.write("ten", "0123456789"), "x", 10), "0123456789");
  const ParamError e = refusal(d.write("eleven", "0123456789A"), 10);
  EXPECT_EQ(e.field(), (d.path / "eleven").string());
  EXPECT_EQ(e.value(), "11 bytes");
  EXPECT_NE(e.bound().find("at most 10 bytes"), std::string::npos) << e.what();
}

TEST(ReadBoundedTextFile, TheDefaultBoundIsSixteenMiB) {
  EXPECT_EQ(kMaxInputFileBytes, 16u << 20);
  EXPECT_EQ(fivebar::byteBoundText(kMaxInputFileBytes), "16 MiB (16777216 bytes)");
  TempDir d;
  const std::string path = d.write("big", "");
  fs::resize_file(path, (16u << 20) + 1);  // sparse: refused by fstat, nothing read
  const ParamError e = refusal(path);
  EXPECT_EQ(e.value(), "16777217 bytes");
  EXPECT_NE(std::string(e.what()).find("16 MiB (16777216 bytes)"), std::string::npos);
}

TEST(ReadBoundedTextFile, StopsAtTheBoundWhenTheSizeIsNotKnown) {
  // /proc files are regular files of size 0 whose content comes as they are read.
  const ParamError e = refusal("/proc/self/maps", 16);
  EXPECT_EQ(e.value(), "more than 16 bytes");
}

TEST(ReadBoundedTextFile, RefusesWhatIsNotARegularFileByKind) {
  TempDir d;
  ParamError e = refusal(d.path.string());
  EXPECT_EQ(e.value(), "a directory");
  EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  e = refusal("/dev/zero");
  EXPECT_EQ(e.value(), "a character device");
  EXPECT_NE(std::string(e.what()).find("/dev/zero"), std::string::npos);
  const fs::path fifo = d.path / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  e = refusal(fifo.string());  // no writer: a blocking open would never return
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(e.value(), "a FIFO");
  EXPECT_NE(std::string(e.what()).find("is a FIFO"), std::string::npos) << e.what();
}

TEST(ReadBoundedTextFile, NamesTheSystemsReasonWhenItCannotOpen) {
  const ParamError e = refusal("/nonexistent/p.json");
  EXPECT_EQ(e.field(), "/nonexistent/p.json");
  EXPECT_EQ(e.value(), "No such file or directory");
  EXPECT_THROW(readBoundedTextFile("", "parameter file"), ParamError);
}

TEST(ReadBoundedTextFile, EveryProjectReaderGoesThroughIt) {
  TempDir d;
  for (const auto& read : {+[](const std::string& p) { fivebar::readParamsFile(p); },
                           +[](const std::string& p) { fivebar::readScenarioFile(p); },
                           +[](const std::string& p) { fivebar::readTextFile(p); }}) {
    try {
      read(d.path.string());
      ADD_FAILURE() << "a directory was read";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.value(), "a directory") << e.what();
    }
  }
}

}  // namespace
