// The Boost.MSM machines generated at build time from tests/dsl/sample_missions.h (see the end of
// app/CMakeLists.txt). C++17 clean: the generated table that defines it is compiled as C++17.
#pragma once

#include <vector>

#include "dsl/interpreter_hooks.h"

namespace sortie::app::testing {

const std::vector<const dsl::CompiledMachine*>& SampleMachineTable();

}  // namespace sortie::app::testing
