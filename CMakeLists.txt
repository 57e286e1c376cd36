cmake_minimum_required(VERSION 3.25)
project(sortie VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SORTIE_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SORTIE_TSAN "Build with ThreadSanitizer" OFF)
option(SORTIE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SORTIE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SORTIE_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)

find_program(SORTIE_CCACHE ccache)
if(SORTIE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${SORTIE_CCACHE}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SortieDependencies)
include(SortieTargets)

add_subdirectory(base)
add_subdirectory(dsl)
add_subdirectory(controllers)
add_subdirectory(world)
add_subdirectory(hw)
add_subdirectory(app)

if(SORTIE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Installation (issue 17): the binary, its man page generated from its own help, the bash
# completion (which asks the binary for its options) and the shipped missions, which the binary
# finds under PREFIX/share/sortie (app/cli/run_support.cc, ShippedPath).
include(GNUInstallDirs)
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/sortie.1"
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/scripts/make_man.sh" "$<TARGET_FILE:sortie>"
          "${CMAKE_CURRENT_BINARY_DIR}/sortie.1"
  DEPENDS sortie "${CMAKE_CURRENT_SOURCE_DIR}/scripts/make_man.sh"
  COMMENT "Generating the man page sortie.1 from sortie's help"
  VERBATIM)
add_custom_target(sortie_man ALL DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/sortie.1")
install(TARGETS sortie RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/sortie.1" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1")
install(FILES scripts/sortie-completion.bash
        DESTINATION "${CMAKE_INSTALL_DATADIR}/bash-completion/completions" RENAME sortie)
install(DIRECTORY missions/ DESTINATION "${CMAKE_INSTALL_DATADIR}/sortie/missions")
