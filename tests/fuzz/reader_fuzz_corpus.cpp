// Writes the seed corpus of one reader fuzz target into the directory given as argument
// (built four times, FIVEBAR_FUZZ_SEEDS = 1 params JSON, 2 YAML export, 3 scenario files, 4
// lesson files): the defaults, every preset and a custom scenario in the target's format, plus
// the repository's resources/params/*.json and resources/scenarios/*.json; for lessons the
// built-in ones, resources/lessons/*.json.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#if FIVEBAR_FUZZ_SEEDS == 2
#include "core/io/export.hpp"
#endif
#include "tests/fuzz/reader_fuzz_support.hpp"

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  using namespace fivebar;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  std::vector<std::string> seeds;
  for (const ParamSet& p : fuzz::seedSets()) {
#if FIVEBAR_FUZZ_SEEDS == 1
    seeds.push_back(toJson(p).dump(2));
    seeds.push_back(toJson(p).dump());
#elif FIVEBAR_FUZZ_SEEDS == 2
    seeds.push_back(exportParams(p, "yaml"));
#elif FIVEBAR_FUZZ_SEEDS == 3
    if (p.scenario.builtin == ScenarioKind::Custom)
      seeds.push_back(scenarioToJson(p.scenario).dump(2));
#endif
  }
  const fs::path src(FIVEBAR_SOURCE_DIR);
#if FIVEBAR_FUZZ_SEEDS == 1 || FIVEBAR_FUZZ_SEEDS == 2
  for (const auto& e : fs::directory_iterator(src / "resources/params")) {
    const std::string text = slurp(e.path());
#if FIVEBAR_FUZZ_SEEDS == 1
    seeds.push_back(text);
#else
    seeds.push_back(exportParams(paramsFromText(text, e.path().string()), "yaml"));
#endif
  }
#elif FIVEBAR_FUZZ_SEEDS == 3
  for (const auto& e : fs::directory_iterator(src / "resources/scenarios"))
    seeds.push_back(slurp(e.path()));
#else
  for (const auto& e : fs::directory_iterator(src / "resources/lessons"))
    seeds.push_back(slurp(e.path()));
#endif
  for (size_t i = 0; i < seeds.size(); ++i) {
    std::ofstream f(fs::path(argv[1]) / ("seed-" + std::to_string(i)), std::ios::binary);
    f << seeds[i];
    if (!f) return 1;
  }
  return 0;
}
