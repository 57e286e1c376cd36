// `sortie check FILE...`: parse and check mission files, print diagnostics (text on stderr, or
// one JSON document on stdout with --format json). Exit 0 when clean or warnings only, 1 when a
// mission has errors, 2 for usage errors, unreadable input or a bad `--set NAME=VALUE`.
#include <string>
#include <vector>

#include "app/behaviours/behaviour_registry.h"
#include "app/behaviours/robot_vocabulary.h"
#include "app/cli/command_options.h"
#include "app/hardware/hardware_check.h"
#include "app/trials/trial_database.h"  // JsonString
#include "dsl/diagnostics.h"
#include "dsl/dot_export.h"

namespace sortie::app {

namespace po = boost::program_options;

namespace {

const char* KindLabel(dsl::BehaviourKind kind) {
  switch (kind) {
    case dsl::BehaviourKind::kAction:
      return "action";
    case dsl::BehaviourKind::kGuard:
      return "guard";
    case dsl::BehaviourKind::kInternalAction:
      return "internal";
  }
  return "";
}

// `--list-behaviours --format json` (issue 17): the same facts as the text listing.
void ListBehavioursJson(const CommandContext& context, const dsl::Vocabulary& vocabulary,
                        const std::string& robot) {
  context.out << "{\"robot\": " << JsonString(robot) << ", \"behaviours\": [";
  bool first = true;
  for (const dsl::BehaviourSignature& signature : vocabulary.All()) {
    context.out << (first ? "\n" : ",\n") << "  {\"name\": " << JsonString(signature.name)
                << ", \"kind\": " << JsonString(KindLabel(signature.kind))
                << ", \"summary\": " << JsonString(signature.summary) << ", \"parameters\": [";
    first = false;
    const BehaviourDefinition* definition = RobotBehaviours().Find(signature.name);
    for (std::size_t i = 0; i < signature.parameters.size(); ++i) {
      const dsl::Parameter& parameter = signature.parameters[i];
      context.out << (i > 0 ? ", " : "") << "{\"name\": " << JsonString(parameter.name);
      if (definition != nullptr) {
        for (const ParameterSpec& spec : definition->parameters) {
          if (spec.name != parameter.name) continue;
          context.out << ", \"type\": "
                      << JsonString(spec.type == dsl::ValueType::kNumber
                                        ? dsl::DimensionPhrase(spec.dimension)
                                        : dsl::TypePhrase(spec.type))
                      << ", \"description\": " << JsonString(spec.description);
        }
      }
      if (!parameter.choices.empty()) {
        context.out << ", \"choices\": [";
        for (std::size_t c = 0; c < parameter.choices.size(); ++c) {
          context.out << (c > 0 ? ", " : "") << JsonString(parameter.choices[c]);
        }
        context.out << "]";
      }
      if (parameter.default_value) {
        context.out << ", \"default\": " << JsonString(dsl::FormatValue(*parameter.default_value));
      }
      context.out << "}";
    }
    context.out << "]}";
  }
  context.out << "\n]}\n";
}

int ListBehaviours(const CommandContext& context, const std::string& robot, bool json) {
  const auto vocabulary = RobotVocabulary(robot.empty() ? kDefaultRobot : robot);
  if (!vocabulary) {
    context.err << "sortie check: unknown robot '" << robot << "'\n";
    return kExitUsage;
  }
  if (json) {
    ListBehavioursJson(context, *vocabulary, robot.empty() ? kDefaultRobot : robot);
    return kExitOk;
  }
  for (const dsl::BehaviourSignature& signature : vocabulary->All()) {
    context.out << KindLabel(signature.kind) << "\t" << signature.name << "(";
    for (std::size_t i = 0; i < signature.parameters.size(); ++i) {
      const dsl::Parameter& parameter = signature.parameters[i];
      context.out << (i > 0 ? ", " : "") << parameter.name;
      for (std::size_t c = 0; c < parameter.choices.size(); ++c) {
        context.out << (c == 0 ? ": " : " | ") << '"' << parameter.choices[c] << '"';
      }
      if (parameter.default_value)
        context.out << " = " << dsl::FormatValue(*parameter.default_value);
    }
    context.out << ")\t" << signature.summary << "\n";
    // Each parameter's unit and description, from the behaviour's one definition.
    if (const BehaviourDefinition* definition = RobotBehaviours().Find(signature.name)) {
      for (const ParameterSpec& parameter : definition->parameters) {
        const auto phrase = [](const ParameterSpec& p) -> std::string {
          return p.type == dsl::ValueType::kNumber ? dsl::DimensionPhrase(p.dimension)
                                                   : dsl::TypePhrase(p.type);
        };
        std::string type = phrase(parameter);
        if (parameter.list) {
          type = "a list of (";
          for (std::size_t f = 0; f < parameter.fields.size(); ++f) {
            type +=
                (f > 0 ? ", " : "") + parameter.fields[f].name + ": " + phrase(parameter.fields[f]);
          }
          type += ")";
        }
        context.out << "\t  " << parameter.name << ": " << type << ", " << parameter.description
                    << "\n";
      }
    }
  }
  return kExitOk;
}

}  // namespace

int CheckCommand(const CommandContext& context) {
  po::options_description options("options");
  options.add_options()("format", po::value<std::string>()->default_value("text"),
                        "output: text (diagnostics on stderr) or json (one document on stdout)")(
      "robot", po::value<std::string>()->default_value(""),
      "check against this robot's vocabulary instead of the file's `robot`")(
      "list-behaviours", "list the robot's behaviours with their parameters and exit")(
      "hardware", po::value<std::string>(),
      "check a hardware file (robot.toml) too: every problem with its line, opening nothing")(
      "file", po::value<std::vector<std::string>>(), "mission files");
  AddSetOption(options);
  po::positional_options_description positional;
  positional.add("file", -1);
  const auto parsed =
      ParseCommandOptions(context, "check", "[OPTIONS] FILE...", options, positional);
  if (!parsed) return kExitUsage;
  if (parsed->help) return kExitOk;
  const std::string format = parsed->values["format"].as<std::string>();
  const std::string robot = parsed->values["robot"].as<std::string>();
  if (format != "text" && format != "json") {
    context.err << "sortie check: --format must be text or json, not '" << format << "'\n";
    return kExitUsage;
  }
  if (parsed->values.count("list-behaviours") > 0) {
    return ListBehaviours(context, robot, format == "json");
  }
  // Issue 19: the hardware file alone, or before the missions; any problem is exit 2.
  bool hardware_bad = false;
  if (parsed->values.count("hardware") > 0) {
    const std::string path = parsed->values["hardware"].as<std::string>();
    const std::vector<std::string> problems = CheckHardwareFile(path);
    for (const std::string& problem : problems) context.err << problem << "\n";
    hardware_bad = !problems.empty();
    if (!hardware_bad) context.err << path << ": ok (hardware)\n";
    if (parsed->values.count("file") == 0) return hardware_bad ? kExitUsage : kExitOk;
  }
  if (parsed->values.count("file") == 0) {
    context.err << "sortie check: no mission file given\nusage: sortie check [OPTIONS] FILE...\n";
    return kExitUsage;
  }
  const auto files = parsed->values["file"].as<std::vector<std::string>>();
  const dsl::CheckOptions check_options = CheckOptionsFromSet(parsed->values);
  bool unreadable = false;
  int total_errors = 0, total_warnings = 0;
  std::string json = "{\"files\":[";
  for (std::size_t i = 0; i < files.size(); ++i) {
    const RobotMissionCheck check = CheckMissionForRobot(files[i], robot, check_options);
    const dsl::CheckResult& result = check.result;
    unreadable = unreadable || result.input_unreadable || HasOverrideErrors(result);
    const int errors = result.ErrorCount();
    const int warnings = result.WarningCount();
    total_errors += errors;
    total_warnings += warnings;
    if (format == "json") {
      if (i > 0) json += ",";
      json += "{\"file\":" + dsl::JsonQuote(files[i]) +
              ",\"ok\":" + (errors == 0 ? "true" : "false") +
              ",\"errors\":" + std::to_string(errors) +
              ",\"warnings\":" + std::to_string(warnings) + ",\"diagnostics\":[";
      for (std::size_t d = 0; d < result.diagnostics.size(); ++d) {
        if (d > 0) json += ",";
        json += dsl::DiagnosticToJson(result.diagnostics[d]);
      }
      json += "]}";
    } else {
      for (const dsl::Diagnostic& diagnostic : result.diagnostics) {
        context.err << dsl::FormatDiagnostic(diagnostic);
      }
      if (result.ok()) {
        context.out << files[i] << ": ok";
        if (warnings > 0)
          context.out << " (" << warnings << " warning" << (warnings == 1 ? "" : "s") << ")";
        context.out << ", " << result.model->states.size() << " states, "
                    << result.model->transitions.size() << " rows\n";
      }
    }
  }
  if (format == "json") {
    json += "],\"errors\":" + std::to_string(total_errors) +
            ",\"warnings\":" + std::to_string(total_warnings) + "}";
    context.out << json << "\n";
  } else if (total_errors > 0) {
    context.err << total_errors << " error" << (total_errors == 1 ? "" : "s") << ", "
                << total_warnings << " warning" << (total_warnings == 1 ? "" : "s") << "\n";
  }
  if (unreadable || hardware_bad) return kExitUsage;
  return total_errors > 0 ? kExitFailure : kExitOk;
}

}  // namespace sortie::app
