#include "core/io/trace_file.hpp"

#include "core/io/atomic_file.hpp"

namespace fivebar {

void writeTraceCsv(const std::string& path, const Trace& tr,
                   const std::vector<std::string>& inputsToProtect) {
  writeFileAtomic(path, tr.csv(), inputsToProtect);
}

}  // namespace fivebar
