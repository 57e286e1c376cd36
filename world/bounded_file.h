// Reading an input file with a size cap, so that a world file or OctoMap named as /dev/zero, a
// FIFO that never ends or a multi-gigabyte file is refused after at most `max_bytes` + 1 bytes
// instead of being read into memory without bound.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace sortie::world {

// The whole content of `file` when it has at most `max_bytes` bytes. Otherwise nullopt and
// `*error` says why, without the file name: "cannot open it", "cannot read it: it is a directory",
// "cannot read it" or "it is larger than the limit of 1 MiB" (the limit given in KiB/MiB/bytes).
// Reads regular files, pipes and devices alike, never more than `max_bytes` + 1 bytes.
std::optional<std::string> ReadBoundedFile(const std::filesystem::path& file, std::size_t max_bytes,
                                           std::string* error);

// "1 MiB", "64 KiB", "100 bytes": how ReadBoundedFile and the world readers state their limits.
std::string FormatByteCount(std::size_t bytes);

}  // namespace sortie::world
