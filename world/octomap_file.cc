#include "world/octomap_file.h"

#include <octomap/OcTree.h>

#include <charconv>
#include <cmath>
#include <sstream>

namespace sortie::world {
namespace {

constexpr std::string_view kFirstLine = "# Octomap OcTree binary file";
constexpr int kTreeDepth = 16;  // OctoMap's fixed depth: leaves are 16 levels below the root
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;

struct Header {
  std::string id;
  std::size_t size = 0;
  double resolution = 0.0;
  std::size_t data_offset = 0;  // first byte of the node data
};

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

bool ParseHeader(std::string_view bytes, Header* header, std::string* error) {
  if (bytes.substr(0, kFirstLine.size()) != kFirstLine) {
    *error =
        "not a binary OctoMap file: it does not start with \"" + std::string(kFirstLine) + "\"";
    return false;
  }
  bool has_id = false, has_size = false, has_res = false;
  std::size_t offset = 0;
  int line_number = 0;
  while (true) {
    const std::size_t end = bytes.find('\n', offset);
    if (end == std::string_view::npos || end > kMaxHeaderBytes) {
      *error = "the header ends without a `data` line";
      return false;
    }
    const std::string_view line = Trim(bytes.substr(offset, end - offset));
    ++line_number;
    offset = end + 1;
    const std::string where = "header line " + std::to_string(line_number) + ": ";
    if (line_number == 1 || line.empty() || line.front() == '#') continue;
    const std::size_t space = line.find_first_of(" \t");
    const std::string_view keyword = line.substr(0, space);
    const std::string_view value =
        space == std::string_view::npos ? std::string_view() : Trim(line.substr(space));
    if (keyword == "data") break;
    if (keyword == "id") {
      header->id = std::string(value);
      has_id = true;
    } else if (keyword == "size") {
      const auto [end_ptr, status] =
          std::from_chars(value.data(), value.data() + value.size(), header->size);
      if (status != std::errc() || end_ptr != value.data() + value.size() || value.empty()) {
        *error = where + "expected `size` and a node count, found \"" + std::string(line) + "\"";
        return false;
      }
      has_size = true;
    } else if (keyword == "res") {
      // std::from_chars for double: libstdc++ 12 has it.
      const auto [end_ptr, status] =
          std::from_chars(value.data(), value.data() + value.size(), header->resolution);
      if (status != std::errc() || end_ptr != value.data() + value.size() || value.empty()) {
        *error =
            where + "expected `res` and a resolution in m, found \"" + std::string(line) + "\"";
        return false;
      }
      has_res = true;
    } else {
      *error =
          where + "expected `id`, `size`, `res` or `data`, found \"" + std::string(line) + "\"";
      return false;
    }
  }
  if (!has_id || !has_size || !has_res) {
    *error = std::string("the header lacks its `") +
             (!has_id     ? "id"
              : !has_size ? "size"
                          : "res") +
             "` line";
    return false;
  }
  if (header->id != "OcTree") {
    *error = "expected an OcTree (`id OcTree`), found `id " + header->id + "`";
    return false;
  }
  if (!std::isfinite(header->resolution) || header->resolution < kMinOctomapResolution ||
      header->resolution > kMaxOctomapResolution) {
    std::ostringstream out;
    out << "expected a resolution in [" << kMinOctomapResolution << ", " << kMaxOctomapResolution
        << "] m, found " << header->resolution;
    *error = out.str();
    return false;
  }
  if (header->size > kMaxOctomapNodes) {
    *error = "the header announces " + std::to_string(header->size) + " nodes; the limit is " +
             std::to_string(kMaxOctomapNodes);
    return false;
  }
  header->data_offset = offset;
  return true;
}

// Walks the node stream from `*offset` as OctoMap's readBinaryNode would, without building
// anything: counts the nodes and checks depth and length. Recursion is at most kTreeDepth deep.
bool WalkNode(std::string_view data, std::size_t* offset, int depth, std::size_t* nodes,
              std::string* error) {
  if (*offset + 2 > data.size()) {
    *error = "the node data ends early, at byte " + std::to_string(*offset) +
             " of the data (a truncated file?)";
    return false;
  }
  const auto low = static_cast<unsigned char>(data[*offset]);
  const auto high = static_cast<unsigned char>(data[*offset + 1]);
  *offset += 2;
  int inner_count = 0;  // children that are inner nodes: their data follows, in child order
  for (int child = 0; child < 8; ++child) {
    const unsigned bits = child < 4 ? low >> (2 * child) : high >> (2 * (child - 4));
    const bool first = (bits & 1u) != 0;
    const bool second = (bits & 2u) != 0;
    if (!first && !second) continue;  // absent
    ++*nodes;
    if (*nodes > kMaxOctomapNodes) {
      *error = "the tree has more than " + std::to_string(kMaxOctomapNodes) + " nodes (the limit)";
      return false;
    }
    if (first && second) ++inner_count;
  }
  if (inner_count > 0 && depth + 1 >= kTreeDepth) {
    *error = "a node at depth " + std::to_string(depth + 1) +
             " has children; OctoMap trees are at most 16 levels deep";
    return false;
  }
  for (int i = 0; i < inner_count; ++i) {
    if (!WalkNode(data, offset, depth + 1, nodes, error)) return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<octomap::OcTree> ParseOctomapBinary(std::string_view bytes, std::string* error) {
  Header header;
  if (!ParseHeader(bytes, &header, error)) return nullptr;
  const std::string_view data = bytes.substr(header.data_offset);
  std::size_t nodes = 0;
  std::size_t offset = 0;
  if (!data.empty()) {
    nodes = 1;  // the root
    if (!WalkNode(data, &offset, 0, &nodes, error)) return nullptr;
  }
  if (offset != data.size()) {
    *error = std::to_string(data.size() - offset) + " byte(s) follow the tree data";
    return nullptr;
  }
  if (nodes != header.size) {
    *error = "the header announces " + std::to_string(header.size) + " nodes, the data holds " +
             std::to_string(nodes);
    return nullptr;
  }
  auto tree = std::make_unique<octomap::OcTree>(header.resolution);
  std::istringstream in{std::string(bytes)};
  if (!tree->readBinary(in) || tree->size() != nodes) {
    *error = "OctoMap could not read the checked tree data";  // not expected after the checks
    return nullptr;
  }
  return tree;
}

}  // namespace sortie::world
