#include "core/io/param_files.hpp"

#include <cstdio>

#include <fcntl.h>
#include <unistd.h>

#include "core/common/error.hpp"
#include "core/io/read_file.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"

namespace fivebar {

std::string readTextFile(const std::string& path) {
  return readBoundedTextFile(path, "file");
}

ParamSet readParamsFile(const std::string& path) {
  return paramsFromText(readBoundedTextFile(path, "parameter file"), path);
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw Error("cannot write " + tmp);
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n <= 0) {
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error("write failed: " + tmp);
    }
    off += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw Error("cannot flush " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw Error("cannot rename " + tmp + " to " + path);
  }
}

void writeParamsFile(const std::string& path, const ParamSet& p) {
  validate(p);
  writeFileAtomic(path, toJson(p).dump(2) + "\n");
}

ScenarioParams readScenarioFile(const std::string& path) {
  return scenarioFromJson(parseJsonText(readBoundedTextFile(path, "scenario file"), path), path);
}

void resolveScenarioFile(ParamSet& p) {
  if (p.scenario.file.empty()) return;
  const ScenarioParams fs = readScenarioFile(p.scenario.file);
  p.scenario.builtin = ScenarioKind::Custom;
  p.scenario.start = fs.start;
  p.scenario.segments = fs.segments;
  // The set's factor multiplies the file's; each is bounded on its own, and so is the product
  // that the run uses (said in terms of both, since the user wrote neither the product).
  const double product = p.scenario.speed_factor * fs.speed_factor;
  const FieldSpec& sf = *findFieldSpec("scenario.speed_factor");
  if (!sf.inBounds(product))
    throw ParamError("scenario.speed_factor", sf.boundText() + " times the file's own speed_factor",
                     numberText(p.scenario.speed_factor) + " x " + numberText(fs.speed_factor) +
                         " = " + numberText(product),
                     p.scenario.file);
  p.scenario.speed_factor = product;
  p.scenario.file.clear();
}

ParamSet withScenarioInlined(ParamSet p) {
  resolveScenarioFile(p);
  return p;
}

}  // namespace fivebar
