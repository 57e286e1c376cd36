// The one wording of a TOML value's type in error messages ("expected a number, found a
// string"), shared by the world reader (world/toml_support.h), the hardware file's readers
// (app/hardware, hw/dynamixel) and the camera's. A template over the node type, so that base
// includes no TOML library: instantiated with toml::node where toml++ is included.
#pragma once

#include <string>

namespace sortie {

template <class TomlNode>
std::string TomlTypeName(const TomlNode& node) {
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  if (node.is_string()) return "a string";
  if (node.is_integer()) return "an integer";
  if (node.is_floating_point()) return "a float";
  if (node.is_boolean()) return "a boolean";
  if (node.is_date()) return "a date";
  if (node.is_time()) return "a time";
  if (node.is_date_time()) return "a date-time";
  return "nothing";
}

}  // namespace sortie
