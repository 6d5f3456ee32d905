// Reading the <params> an `.argos` file gives the controller and the loop functions (written by
// baldwin/argos/experiment.py): one attribute, or a whitespace-separated list of them.
#pragma once

#include <argos3/core/utility/configuration/argos_configuration.h>

#include <sstream>
#include <string>
#include <vector>

namespace baldwin {

template <class T>
T attribute(argos::TConfigurationNode& node, const char* name) {
  T value{};
  argos::GetNodeAttribute(node, name, value);
  return value;
}

template <class T>
std::vector<T> list(argos::TConfigurationNode& node, const char* name) {
  std::istringstream in(attribute<std::string>(node, name));
  std::vector<T> values;
  for (T v; in >> v;) values.push_back(v);
  return values;
}

}  // namespace baldwin
