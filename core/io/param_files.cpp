#include "core/io/param_files.hpp"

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

void writeParamsFile(const std::string& path, const ParamSet& p,
                     const std::vector<std::string>& inputsToProtect) {
  validate(p);
  AtomicFile out(path, inputsToProtect);
  writeParamsFile(out, p);
}

void writeParamsFile(AtomicFile& out, const ParamSet& p) {
  validate(p);
  out.write(toJson(p).dump(2) + "\n");
  out.commit();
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
