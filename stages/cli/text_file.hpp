#pragma once
// A whole text file as a string, for the `divnav` subcommands (Cyclone XML, /proc files, child
// logs). A file that cannot be read gives "" (the callers' next step reports what is missing).
#include <fstream>
#include <sstream>
#include <string>

namespace divnav::cli {

inline std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace divnav::cli
