#include "core/io/trace_file.hpp"

#include "core/io/param_files.hpp"

namespace fivebar {

void writeTraceCsv(const std::string& path, const Trace& tr) {
  writeFileAtomic(path, tr.csv());
}

}  // namespace fivebar
