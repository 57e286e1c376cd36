// The Boost.MSM machine of any mission, compiled on demand (issue 15, item 6). When no machine
// compiled into sortie matches a model's fingerprint, `--engine msm` generates the machine's C++
// (dsl::GenerateMsmHeader), compiles it with the system compiler into a shared library cached under
// the user's cache directory, loads it with dlopen and takes the dsl::CompiledMachine its one
// extern "C" factory returns. docs/engine.md, "Machines compiled on demand", is the user's page.
//
// Cache (XDG base directories): $XDG_CACHE_HOME/sortie/msm/<fingerprint>/<key>/, or
// $HOME/.cache/sortie/msm/... when XDG_CACHE_HOME is unset, empty or relative. <fingerprint> is
// dsl::ModelFingerprint; <key> (16 hex digits) is the SHA-256 of everything else the library
// depends on: sortie's version and source hash (app/trials/source_hash.h), the mission name, the
// compiler's identity (its resolved path and `--version` text), the compile flags and the text of
// dsl/interpreter_hooks.h. A library built by another sortie or another compiler has another key:
// a stale library is never loaded. The directory holds machine.h/machine.cc (the generated code),
// include/dsl/interpreter_hooks.h, compile.log, lock and libmachine.so.
//
// ABI: the generated code sees only dsl/interpreter_hooks.h (C++17, std only). Its text is embedded
// in the sortie binary at build time and written into the cache directory, so the library is
// compiled against exactly the header the running binary was compiled with — never a source tree
// or an installed header that may have moved on. The flags are those of the compiled-in machines
// (-std=c++17, -O2, -DNDEBUG, the build's sanitizers) plus -fPIC -shared -fvisibility=hidden;
// Boost comes from the system (its include directory found at build time is passed when it is not
// /usr/include). The compiler must use the running binary's C++ library (libstdc++): g++ or clang++
// with libstdc++.
//
// Compiler: $SORTIE_CXX, else $CXX, else `c++` (in a sanitizer build, the compiler that built
// sortie, whose sanitizer runtime the library must share); split at white space (so `ccache g++`
// works), found on PATH when it has no '/'.
//
// Concurrency: a process compiles a library at most once (a process-wide mutex; campaign workers
// of --jobs N wait for it). Processes sharing a cache take an exclusive flock on the key's `lock`
// file; the compiler writes a temporary file in the same directory, renamed onto libmachine.so
// when complete, so nobody can load a half-written library.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/interpreter_hooks.h"
#include "dsl/mission_model.h"

namespace sortie::app {

// What the on-demand compiler reads from the process environment; tests pass their own.
struct MsmEnvironment {
  std::optional<std::string> sortie_cxx;      // $SORTIE_CXX
  std::optional<std::string> cxx;             // $CXX
  std::optional<std::string> xdg_cache_home;  // $XDG_CACHE_HOME
  std::optional<std::string> home;            // $HOME
  std::optional<std::string> path;            // $PATH

  static MsmEnvironment FromProcess();
};

// <cache>/sortie/msm by the XDG rules above; nullopt with `error` when neither an absolute
// XDG_CACHE_HOME nor an absolute HOME is set.
std::optional<std::filesystem::path> MsmCacheRoot(const MsmEnvironment& environment,
                                                  std::string* error);

// The compiler command (argv prefix) and where it came from ("SORTIE_CXX", "CXX" or "default").
struct MsmCompiler {
  std::vector<std::string> command;
  std::string origin;
};
MsmCompiler MsmCompilerFromEnvironment(const MsmEnvironment& environment);

// The flags every on-demand library is compiled with (fixed at build time, see above).
const std::vector<std::string>& MsmCompileFlags();

// The compiler used when neither SORTIE_CXX nor CXX names one (fixed at build time, see above).
std::string_view MsmDefaultCompiler();

// The text of dsl/interpreter_hooks.h as this binary was compiled with it.
std::string_view MsmHooksHeaderText();

// The 16-hex-digit key of a library of `mission` compiled by a compiler of `compiler_identity`
// (see above for what else goes into it).
std::string MsmLibraryKey(std::string_view mission, std::string_view fingerprint,
                          std::string_view compiler_identity);

// The machine of a model, loaded from the cache (compiled first when absent).
struct OnDemandMachine {
  const dsl::CompiledMachine* machine = nullptr;  // lives until the process exits
  std::filesystem::path library;                  // .../libmachine.so
  bool compiled = false;                          // compiled by this call (false: cache hit)
  double compile_seconds = 0.0;                   // wall time of the compile (for the message)
};

// Finds, or compiles and loads, the machine of `model` (a checked model). When it compiles, one
// line before and one after go to `progress` (if given). nullopt with `error` — what failed, the
// compiler's first errors and the log's path — when the cache directory, the compiler or the
// compile fails, or when a library does not hold the machine of this model. Thread-safe; a
// library loaded once is reused by later calls in the process without any file access beyond
// identifying the compiler.
std::optional<OnDemandMachine> LoadOnDemandMachine(const dsl::MissionModel& model,
                                                   const MsmEnvironment& environment,
                                                   std::ostream* progress, std::string* error);

// A machine this process has already loaded on demand for (mission name, fingerprint), or nullptr.
const dsl::CompiledMachine* LoadedOnDemandMachine(std::string_view mission,
                                                  std::string_view fingerprint);

}  // namespace sortie::app
