# libFuzzer harnesses (configure with -DSORTIE_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++; Debian's
# clang and libclang-rt-14-dev). scripts/sanitize.sh builds and runs them for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SORTIE_FUZZ needs clang++ (libFuzzer); configure with CMAKE_CXX_COMPILER=clang++")
endif()
set(SORTIE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined,float-cast-overflow
                      -fno-sanitize-recover=all -fno-omit-frame-pointer)

# sortie_fuzzer(NAME HARNESS DIR SOURCES... LIBS ...): the library sources under test are
# compiled into the harness, so that they carry libFuzzer's coverage instrumentation.
function(sortie_fuzzer name harness dir)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(_sources)
  foreach(_name IN LISTS ARG_SOURCES)
    list(APPEND _sources "${PROJECT_SOURCE_DIR}/${dir}/${_name}.cc")
  endforeach()
  add_executable(${name} ${harness} ${_sources})
  sortie_target_flags(${name})
  target_compile_options(${name} PRIVATE ${SORTIE_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${SORTIE_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE Threads::Threads ${ARG_LIBS})
endfunction()

# The mission language: lexer, parser, checker, DOT export.
sortie_fuzzer(mission_fuzz mission_fuzz.cc dsl
              SOURCES lexer parser checker diagnostics dot_export mission_model vocabulary
                      event_script interpreter clock)  # the checker checks `events` scripts too
# World files (TOML) and the whole-world checks, with generated OctoMaps.
set(_world_sources world_file world_limits collision_world octree_builder octomap_file bounded_file
                   geometry robot_model toml_support)
sortie_fuzzer(world_fuzz world_fuzz.cc world SOURCES ${_world_sources}
              LIBS Eigen3::Eigen fcl sortie::octomap tomlplusplus::tomlplusplus)
# Binary OctoMap (.bt) files.
sortie_fuzzer(octomap_fuzz octomap_fuzz.cc world SOURCES octomap_file octree_builder geometry
              LIBS Eigen3::Eigen sortie::octomap)
# The MAVLink decoder (issue 18): `mavlink_fuzz tests/fuzz/mavlink_corpus -max_total_time=60`.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
sortie_fuzzer(mavlink_fuzz mavlink_fuzz.cc hw/mavlink SOURCES codec LIBS OpenSSL::Crypto)
# The DYNAMIXEL Protocol 2.0 receiver (issue 19).
sortie_fuzzer(dynamixel_packet_fuzz dynamixel_packet_fuzz.cc hw/dynamixel SOURCES protocol)
