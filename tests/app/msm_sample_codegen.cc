// Build-time tool: writes the Boost.MSM machines of the hand-built sample missions
// (tests/dsl/sample_missions.h) and their table into DIR.
#include <fstream>
#include <iostream>
#include <string>

#include "dsl/msm_generator.h"
#include "tests/dsl/sample_missions.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: sortie_msm_sample_codegen DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const sortie::dsl::MissionModel models[] = {sortie::dsl::testing::UavBasicModel(),
                                              sortie::dsl::testing::PickPlaceModel()};
  std::string table =
      "#include \"tests/app/msm_sample_machines.h\"\n\nnamespace sortie::app::testing {\n";
  std::string entries;
  for (const auto& model : models) {
    const std::string id = sortie::dsl::MsmIdentifier(model.name);
    std::ofstream(dir + "/" + model.name + "_sample.h") << sortie::dsl::GenerateMsmHeader(
        model, {"tests/dsl/sample_missions.h", "sortie::generated_samples::" + id});
    std::ofstream(dir + "/" + model.name + "_sample.cc")
        << "#include \"" << model.name << "_sample.h\"\n\nnamespace sortie::app::testing {\n"
        << "const ::sortie::dsl::CompiledMachine* Sample_" << id << "() {\n"
        << "  return &::sortie::generated_samples::" << id << "::kMachine;\n}\n}  // namespace\n";
    table += "const ::sortie::dsl::CompiledMachine* Sample_" + id + "();\n";
    entries += "Sample_" + id + "(), ";
  }
  table +=
      "\nconst std::vector<const dsl::CompiledMachine*>& SampleMachineTable() {\n"
      "  static const std::vector<const dsl::CompiledMachine*> table = {" +
      entries + "};\n  return table;\n}\n\n}  // namespace sortie::app::testing\n";
  std::ofstream(dir + "/sample_machine_table.cc") << table;
  return 0;
}
