#pragma once
/// @file yolo_classes.hpp
/// A detector's class names (darknet's coco.names format) and the matching of the texts a
/// detector is asked for (open vocabulary) to the classes it knows. Shared by the YOLO detectors.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::models {

/// Reads class names, one per line (darknet's coco.names); surrounding spaces and a trailing
/// '\r' are trimmed, empty lines are refused. kIo if unreadable, kParse for an empty line.
Expected<std::vector<std::string>> readClassNames(const std::string& path);

/// The classes a detector knows, matched against the texts it is asked for (open vocabulary):
/// a text matches the class of the same name, ignoring case and surrounding spaces.
class YoloClassMatcher {
 public:
  explicit YoloClassMatcher(std::vector<std::string> names);

  const std::vector<std::string>& names() const noexcept { return names_; }
  /// Updates the mask and the asked text of each known class for `classes` (only when the list
  /// changed since the last call). Asked texts the model does not know are counted and logged
  /// (each distinct text once, at most 32 texts per detector).
  void update(const std::vector<std::string>& classes);
  /// num_classes flags: the classes asked for.
  std::span<const std::uint8_t> mask() const noexcept { return mask_; }
  /// The asked text reported for class `k` (the first asked text that matched it).
  const std::string& label(int k) const { return labels_[static_cast<std::size_t>(k)]; }
  /// How many asked texts of the current list the model does not know.
  int unknownInCurrent() const noexcept { return unknown_current_; }
  /// Asked texts the model did not know, summed over every list given to update().
  std::uint64_t unknownRequests() const noexcept { return unknown_total_; }

 private:
  std::vector<std::string> names_;
  std::vector<std::string> folded_names_;
  std::vector<std::string> asked_;
  std::vector<std::uint8_t> mask_;
  std::vector<std::string> labels_;
  std::vector<std::string> logged_;
  int unknown_current_ = 0;
  std::uint64_t unknown_total_ = 0;
  bool has_list_ = false;
};

}  // namespace divnav::models
