// The entry point of the mission language: text (and its imports) -> checked MissionModel plus
// diagnostics. Lexing, parsing, name resolution, argument/unit checking against a Vocabulary,
// and every lint of DESIGN.md run here; the semantics are in docs/language.md.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dsl/diagnostics.h"
#include "dsl/mission_model.h"
#include "dsl/vocabulary.h"

namespace sortie::dsl {

struct CheckResult {
  // Set when there are no errors (warnings allowed). Filled as mission_model.h documents.
  std::optional<MissionModel> model;
  // Errors and warnings per file (imports first) in line and column order; a "too many errors"
  // E099 stays last.
  std::vector<Diagnostic> diagnostics;
  // The top-level input could not be read at all (missing file, directory, permissions): the
  // caller should exit with "unreadable input" (2) rather than "mission has errors" (1).
  bool input_unreadable = false;

  int ErrorCount() const;
  int WarningCount() const;
  bool ok() const { return model.has_value(); }
};

// A file found for an `import "PATH"`: `path` is what diagnostics and MissionModel::source_files
// show (and what cycle detection compares, so make it canonical), `text` its contents.
struct ImportedFile {
  std::string path;
  std::string text;
};

// Resolves `import_path` as written inside `importing_file`; nullopt when it cannot be read.
using ImportResolver = std::function<std::optional<ImportedFile>(const std::string& importing_file,
                                                                 const std::string& import_path)>;

// Reads imports from disk, relative to the directory of the importing file.
ImportResolver FileSystemImportResolver();

// An import resolver over in-memory files (name -> text), for tests; paths are used verbatim.
ImportResolver InMemoryImportResolver(std::vector<ImportedFile> files);

// Per-run settings of a check: `overrides` are `name=value` texts (`sortie run --set
// approach_height=1.9m`) replacing `param` values; an unknown name is E051, a value of another
// shape, type or unit dimension E052, unreadable text E053 (located at file "--set").
struct CheckOptions {
  std::vector<std::string> overrides;
};

// Checks mission text. `file_name` appears in diagnostics and source locations and is the base
// for relative imports. Never throws on any input bytes.
CheckResult CheckMissionText(std::string_view text, const std::string& file_name,
                             const Vocabulary& vocabulary,
                             const ImportResolver& resolver = FileSystemImportResolver(),
                             const CheckOptions& options = {});

// Reads `path` and checks it (imports from disk). An unreadable file gives one E000 diagnostic
// and input_unreadable = true.
CheckResult CheckMissionFile(const std::string& path, const Vocabulary& vocabulary,
                             const CheckOptions& options = {});

// The `robot NAME` the text declares (without resolving imports), so that a caller can pick the
// vocabulary before checking; nullopt if it declares none or cannot be parsed that far.
std::optional<std::string> DeclaredRobot(std::string_view text);

// Maximum accepted size of one mission file, in bytes (larger input: E005).
inline constexpr std::size_t kMaxMissionFileBytes = 4u << 20;

}  // namespace sortie::dsl
