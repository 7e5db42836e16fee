// fivebar export | import: parameter sets for real controllers (core/io/export, docs/export.md).
#include <iostream>

#include "app/cli/command.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/export.hpp"
#include "core/io/param_files.hpp"
#include "core/io/read_file.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::cli {
namespace {

struct ExportOpts {
  std::string params, format, out;
};
struct ImportOpts {
  std::string format = "yaml", in, out;
};

int doExport(const ExportOpts& o) {
  const ParamSet p = loadParams(o.params);
  const std::string text = exportParams(p, o.format);
  if (o.out.empty() || isStdoutName(o.out)) {
    std::cout << text;
  } else {
    writeFileAtomic(o.out, text, inputsOf(o.params, p));
    std::cout << "exported " << o.format << " to " << o.out << " (parameter set hash "
              << paramsHash(p) << ")\n";
  }
  return kExitOk;
}

int doImport(const ImportOpts& o) {
  if (o.format != "json" && o.format != "yaml")  // before reading: the option is the error
    throw ParamError("--format", "one of json, yaml", "\"" + shortText(o.format) + "\"");
  // The output is checked first: --out naming the --in file is refused before it is read.
  const bool toStdout = o.out.empty() || isStdoutName(o.out);
  AtomicFile out;
  if (!toStdout) out.open(o.out, {o.in});
  const std::string text = o.format == "yaml"
                               ? readBoundedTextFile(o.in, "import file", kMaxYamlBytes)
                               : readBoundedTextFile(o.in, "import file");
  ParamSet p;
  try {
    p = importParams(text, o.format);
  } catch (const ParamError& e) {
    rethrowInSource(e, o.in);  // every read error names the file
  }
  if (toStdout) {
    std::cout << toJson(p).dump(2) << "\n";
  } else {
    writeParamsFile(out, p);
    std::cout << "imported " << o.in << " to " << o.out << " (parameter set hash " << paramsHash(p)
              << ")\n";
  }
  return kExitOk;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static ExportOpts eo;
  static Action exp = [] { return doExport(eo); };
  CLI::App* e = app.add_subcommand(
      "export", "export a parameter set for a real controller (json|c|octave|yaml)");
  e->add_option("--params", eo.params, "parameter set (JSON); defaults if omitted");
  e->add_option("--format", eo.format,
                "json | c (C99 header) | octave (.m script) | yaml (ROS 2 parameters)")
      ->required();
  e->add_option("--out", eo.out, "output file, written atomically (stdout if omitted or -)");
  actions.emplace_back(e, &exp);

  static ImportOpts io;
  static Action imp = [] { return doImport(io); };
  CLI::App* i =
      app.add_subcommand("import", "read an exported json or yaml back into a parameter file");
  i->add_option("--format", io.format, "yaml (default) | json");
  i->add_option("--in", io.in, "the exported file")->required();
  i->add_option("--out", io.out, "parameter file to write, atomically (stdout if omitted or -)");
  actions.emplace_back(i, &imp);
});

}  // namespace
}  // namespace fivebar::cli
