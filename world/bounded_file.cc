#include "world/bounded_file.h"

#include <algorithm>
#include <array>
#include <fstream>

namespace sortie::world {

std::string FormatByteCount(std::size_t bytes) {
  constexpr std::size_t kKiB = 1024;
  constexpr std::size_t kMiB = 1024 * kKiB;
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kKiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " KiB";
  return std::to_string(bytes) + " bytes";
}

std::optional<std::string> ReadBoundedFile(const std::filesystem::path& file, std::size_t max_bytes,
                                           std::string* error) {
  std::error_code ignored;
  if (std::filesystem::is_directory(file, ignored)) {
    *error = "cannot read it: it is a directory";
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    *error = "cannot open it";
    return std::nullopt;
  }
  std::string text;
  std::array<char, 64 * 1024> chunk;
  // One byte past the limit is enough to know that the file is too large.
  while (text.size() <= max_bytes) {
    const std::size_t wanted = std::min(chunk.size(), max_bytes + 1 - text.size());
    in.read(chunk.data(), static_cast<std::streamsize>(wanted));
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (in.bad()) {
      *error = "cannot read it";
      return std::nullopt;
    }
    if (in.eof()) break;
  }
  if (text.size() > max_bytes) {
    *error = "it is larger than the limit of " + FormatByteCount(max_bytes);
    return std::nullopt;
  }
  return text;
}

}  // namespace sortie::world
