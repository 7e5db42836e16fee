#include "core/io/trace_file.hpp"

#include "core/common/error.hpp"

namespace fivebar {
namespace {

constexpr std::size_t kChunkBytes = std::size_t{64} << 10;  // rows go to the writer in 64 KiB

}  // namespace

void writeTraceCsv(const std::string& path, const Trace& tr,
                   const std::vector<std::string>& inputsToProtect) {
  writeFileAtomic(path, tr.csv(), inputsToProtect);
}

TraceCsvWriter::TraceCsvWriter(const std::string& path,
                               const std::vector<std::string>& inputsToProtect)
    : path_(path), file_(path, inputsToProtect) {
  buf_.reserve(kChunkBytes + 4096);
  buf_ = traceCsvHeader();
}

void TraceCsvWriter::row(const Trace::Row& r) {
  if (!file_.isOpen()) throw Error("trace file " + path_ + " is closed");
  appendTraceCsvRow(buf_, r);
  ++rows_;
  if (buf_.size() >= kChunkBytes) {
    file_.write(buf_);
    buf_.clear();
  }
}

void TraceCsvWriter::commit() {
  if (!file_.isOpen()) throw Error("trace file " + path_ + " is closed");
  file_.write(buf_);
  buf_.clear();
  file_.commit();
}

}  // namespace fivebar
