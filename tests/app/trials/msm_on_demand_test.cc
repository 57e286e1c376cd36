// The on-demand compiler of `--engine msm` (app/trials/msm_on_demand.h) without a real compile:
// where the cache is, which compiler is used, what the key depends on, and how a missing or
// broken compiler, a failed compile and a library that is not a machine are reported. The real
// compile, load and run is tests/app/cli/msm_on_demand_test.sh (one compile for the suite).
#include "app/trials/msm_on_demand.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "app/trials/engine_registry.h"
#include "tests/app/database_test_support.h"
#include "tests/dsl/sample_missions.h"

namespace sortie::app {
namespace {

namespace fs = std::filesystem;
using testing_support::FileBytes;
using testing_support::TempDirectory;
using testing_support::WriteBytes;

MsmEnvironment EnvironmentWithCache(const fs::path& cache) {
  MsmEnvironment environment;
  environment.xdg_cache_home = cache.string();
  environment.home = "/nonexistent-home";
  environment.path = "/usr/bin:/bin";
  return environment;
}

dsl::MissionModel NotCompiledIn() {
  dsl::testing::ModelBuilder b("on_demand_unit");
  b.Event("Go").State("A").State("B").Row("A", "Go", "B");
  return b.Build();
}

// An executable shell script standing in for the compiler.
fs::path FakeCompiler(const TempDirectory& dir, const std::string& body) {
  const fs::path path = dir / "fake-c++";
  WriteBytes(path,
             "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'fake c++ 1.0'; exit 0; fi\n" + body);
  ::chmod(path.c_str(), 0755);
  return path;
}

bool HasLibrary(const fs::path& cache) {
  if (!fs::exists(cache)) return false;
  for (const auto& entry : fs::recursive_directory_iterator(cache)) {
    if (entry.path().filename().string().rfind("libmachine.so", 0) == 0) return true;
  }
  return false;
}

TEST(MsmOnDemand, TheCacheFollowsTheXdgRules) {
  MsmEnvironment environment;
  environment.xdg_cache_home = "/var/cache-of-user";
  environment.home = "/home/u";
  std::string error;
  EXPECT_EQ(MsmCacheRoot(environment, &error), fs::path("/var/cache-of-user/sortie/msm"));
  environment.xdg_cache_home = "relative/cache";  // invalid by the specification: ignored
  EXPECT_EQ(MsmCacheRoot(environment, &error), fs::path("/home/u/.cache/sortie/msm"));
  environment.xdg_cache_home = "";
  EXPECT_EQ(MsmCacheRoot(environment, &error), fs::path("/home/u/.cache/sortie/msm"));
  environment.xdg_cache_home.reset();
  EXPECT_EQ(MsmCacheRoot(environment, &error), fs::path("/home/u/.cache/sortie/msm"));
  environment.home.reset();
  EXPECT_FALSE(MsmCacheRoot(environment, &error).has_value());
  EXPECT_NE(error.find("XDG_CACHE_HOME"), std::string::npos) << error;
}

TEST(MsmOnDemand, SortieCxxThenCxxThenCPlusPlus) {
  MsmEnvironment environment;
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).command,
            std::vector<std::string>{std::string(MsmDefaultCompiler())});
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).origin, "default");
  environment.cxx = "  ";  // blank: as if unset
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).origin, "default");
  environment.cxx = "ccache g++-12";
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).command,
            (std::vector<std::string>{"ccache", "g++-12"}));
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).origin, "CXX");
  environment.sortie_cxx = "clang++";
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).command, std::vector<std::string>{"clang++"});
  EXPECT_EQ(MsmCompilerFromEnvironment(environment).origin, "SORTIE_CXX");
}

TEST(MsmOnDemand, TheKeyChangesWithTheMissionTheFingerprintAndTheCompiler) {
  const std::string key = MsmLibraryKey("hop", "0123456789abcdef", "/usr/bin/g++-12\ng++ 12.2");
  EXPECT_EQ(key.size(), 16u);
  EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos) << key;
  EXPECT_EQ(key, MsmLibraryKey("hop", "0123456789abcdef", "/usr/bin/g++-12\ng++ 12.2"));
  EXPECT_NE(key, MsmLibraryKey("hop2", "0123456789abcdef", "/usr/bin/g++-12\ng++ 12.2"));
  EXPECT_NE(key, MsmLibraryKey("hop", "0123456789abcdee", "/usr/bin/g++-12\ng++ 12.2"));
  EXPECT_NE(key, MsmLibraryKey("hop", "0123456789abcdef", "/usr/bin/g++-12\ng++ 12.3"));
}

TEST(MsmOnDemand, TheLibraryIsCompiledAgainstTheHooksHeaderOfThisBuildWithItsAbiFlags) {
  EXPECT_EQ(MsmHooksHeaderText(),
            FileBytes(fs::path(SORTIE_SOURCE_DIR) / "dsl/interpreter_hooks.h"));
  const std::vector<std::string>& flags = MsmCompileFlags();
  for (const char* flag : {"-std=c++17", "-fPIC", "-shared", "-DNDEBUG"}) {
    EXPECT_NE(std::find(flags.begin(), flags.end(), flag), flags.end()) << flag;
  }
}

TEST(MsmOnDemand, AMissingCompilerIsAClearErrorAndNothingIsCached) {
  TempDirectory dir("msm_missing_compiler");
  MsmEnvironment environment = EnvironmentWithCache(dir / "cache");
  environment.cxx = "/nonexistent/bin/c++";
  std::string error;
  EXPECT_FALSE(LoadOnDemandMachine(NotCompiledIn(), environment, nullptr, &error).has_value());
  EXPECT_NE(error.find("the C++ compiler '/nonexistent/bin/c++' ($CXX) cannot be run"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("SORTIE_CXX"), std::string::npos) << error;
  EXPECT_FALSE(HasLibrary(dir / "cache"));

  environment.cxx.reset();
  environment.sortie_cxx = "no-such-compiler-anywhere";
  error.clear();
  EXPECT_FALSE(LoadOnDemandMachine(NotCompiledIn(), environment, nullptr, &error).has_value());
  EXPECT_NE(
      error.find("'no-such-compiler-anywhere' ($SORTIE_CXX) cannot be run: not found on PATH"),
      std::string::npos)
      << error;
}

TEST(MsmOnDemand, ACompilerThatDoesNotRunIsAClearError) {
  TempDirectory dir("msm_false_compiler");
  MsmEnvironment environment = EnvironmentWithCache(dir / "cache");
  environment.cxx = "false";
  std::string error;
  EXPECT_FALSE(LoadOnDemandMachine(NotCompiledIn(), environment, nullptr, &error).has_value());
  EXPECT_NE(error.find("the C++ compiler does not work: `false --version` ($CXX) exited with "
                       "status 1"),
            std::string::npos)
      << error;
  EXPECT_FALSE(HasLibrary(dir / "cache"));
}

TEST(MsmOnDemand, AFailedCompileShowsTheCompilersFirstErrorsAndTheLogAndLeavesNoLibrary) {
  TempDirectory dir("msm_failed_compile");
  MsmEnvironment environment = EnvironmentWithCache(dir / "cache");
  environment.sortie_cxx =
      FakeCompiler(dir,
                   "echo 'machine.cc:3:1: note: starting' >&2\n"
                   "echo 'machine.cc:4:2: error: boost/msm/back/state_machine.hpp: No such "
                   "file or directory' >&2\nexit 1\n")
          .string();
  std::ostringstream progress;
  std::string error;
  EXPECT_FALSE(LoadOnDemandMachine(NotCompiledIn(), environment, &progress, &error).has_value());
  EXPECT_NE(error.find("compiling the Boost.MSM machine of mission 'on_demand_unit' failed"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("exited with status 1"), std::string::npos) << error;
  EXPECT_NE(error.find("\n  machine.cc:4:2: error: boost/msm/back/state_machine.hpp: No such file"),
            std::string::npos)
      << error;
  EXPECT_EQ(error.find("note: starting"), std::string::npos) << "only error lines: " << error;
  const std::size_t log_at = error.find("full log: ");
  ASSERT_NE(log_at, std::string::npos) << error;
  const fs::path log = error.substr(log_at + 10);
  EXPECT_EQ(log.filename(), "compile.log");
  EXPECT_NE(FileBytes(log).find("error: boost/msm"), std::string::npos);
  EXPECT_TRUE(fs::exists(log.parent_path() / "machine.cc"));  // kept, to look at
  EXPECT_FALSE(HasLibrary(dir / "cache"));
  EXPECT_NE(progress.str().find("compiling the Boost.MSM machine of mission 'on_demand_unit'"),
            std::string::npos);
}

TEST(MsmOnDemand, ALibraryThatIsNotAMachineIsRefusedNotLoaded) {
  TempDirectory dir("msm_not_a_library");
  MsmEnvironment environment = EnvironmentWithCache(dir / "cache");
  // "Compiles" by writing text where the library should be.
  environment.sortie_cxx = FakeCompiler(dir,
                                        "while [ $# -gt 0 ]; do\n"
                                        "  if [ \"$1\" = -o ]; then echo 'not ELF' > \"$2\"; fi\n"
                                        "  shift\ndone\nexit 0\n")
                               .string();
  std::string error;
  EXPECT_FALSE(LoadOnDemandMachine(NotCompiledIn(), environment, nullptr, &error).has_value());
  EXPECT_NE(error.find("cannot load "), std::string::npos) << error;
  EXPECT_NE(error.find("libmachine.so"), std::string::npos) << error;
  EXPECT_NE(error.find("to compile it again"), std::string::npos) << error;
  EXPECT_EQ(FindCompiledMachine(NotCompiledIn(), nullptr), nullptr);  // nothing registered
}

}  // namespace
}  // namespace sortie::app
