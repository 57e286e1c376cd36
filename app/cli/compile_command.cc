// `sortie compile FILE -o OUT.h`: check a mission and write its Boost.MSM state machine
// (dsl/msm_generator.h) with the `--set` parameter values baked in. Exit 0 written, 1 the mission
// has errors, 2 usage, unreadable input or a bad `--set`.
#include <fstream>
#include <iostream>

#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/command_options.h"
#include "dsl/diagnostics.h"
#include "dsl/msm_generator.h"

namespace sortie::app {

namespace po = boost::program_options;

int CompileCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("output,o", po::value<std::string>(),
                        "the header to write ('-' or absent: standard output)")(
      "robot", po::value<std::string>()->default_value(""),
      "check against this robot's vocabulary instead of the file's `robot`")(
      "force", "overwrite OUT.h even if sortie did not write it")("file", po::value<std::string>(),
                                                                  "the mission file");
  AddSetOption(options);
  po::positional_options_description positional;
  positional.add("file", 1);
  const auto parsed =
      ParseCommandOptions(context, "compile", "FILE [-o OUT.h] [OPTIONS]", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) {
    context.out << "\nThe header holds a Boost.MSM functor front-end machine with the same\n"
                   "semantics and trace as the interpreter. Missions in missions/ are compiled\n"
                   "into sortie at build time (sortie run --engine msm).\n";
    return kExitOk;
  }
  if (parsed->values.count("file") == 0) {
    context.err << "sortie compile: missing mission FILE\n";
    return kExitUsage;
  }
  const std::string file = parsed->values["file"].as<std::string>();
  const auto check = CheckMissionForRobot(file, parsed->values["robot"].as<std::string>(),
                                          CheckOptionsFromSet(parsed->values));
  for (const auto& diagnostic : check.result.diagnostics) {
    context.err << dsl::FormatDiagnostic(diagnostic) << "\n";
  }
  if (check.result.input_unreadable || HasOverrideErrors(check.result)) return kExitUsage;
  if (!check.result.model) {
    context.err << "sortie compile: " << file << " has errors; nothing written\n";
    return kExitFailure;
  }
  dsl::MsmGeneratorOptions generator_options;
  generator_options.source_path = file;
  const std::string header = dsl::GenerateMsmHeader(*check.result.model, generator_options);
  const std::string output =
      parsed->values.count("output") ? parsed->values["output"].as<std::string>() : "-";
  if (output == "-") {
    context.out << header;
    return kExitOk;
  }
  if (!WriteOutputFile(output, header, parsed->values.count("force") > 0, "compile", context.err)) {
    return kExitUsage;
  }
  context.err << "sortie compile: wrote " << output << " (" << dsl::MsmRowCount(*check.result.model)
              << " MSM rows, fingerprint " << dsl::ModelFingerprint(*check.result.model) << ")\n";
  return kExitOk;
}

}  // namespace sortie::app
