#pragma once
/// @file vocabulary.hpp
/// SIMULATION ONLY. The simulated world's closed vocabulary: room types, object and furniture
/// categories with their synonyms, similarity groups, typical rooms, attributes and fine-grained
/// names, and demand phrases. The simulated encoders, detector, validator and episode generator all
/// read these tables, so they agree on what a word means.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace divnav::sim {

enum class RoomType { kHallway, kLivingRoom, kKitchen, kBathroom, kBedroom, kOffice };

/// All room types, in enum order.
const std::vector<RoomType>& allRoomTypes();
/// "living room", "bathroom", ...
const char* roomTypeName(RoomType type) noexcept;
/// Room type from its name or a synonym ("restroom" -> bathroom, "lounge" -> living room).
std::optional<RoomType> roomTypeFromText(std::string_view text);
/// Room synonyms as (word, room) pairs, names included.
const std::vector<std::pair<std::string, RoomType>>& roomWords();

/// What an instance is: structure (wall, floor, ceiling), furniture (boxes the agent collides
/// with, supports for objects) or a small object.
enum class InstanceKind { kStructure, kFurniture, kObject };
const char* instanceKindName(InstanceKind kind) noexcept;
std::optional<InstanceKind> instanceKindFromName(std::string_view name);

struct CategoryInfo {
  std::string name;  ///< Canonical name, e.g. "sofa".
  InstanceKind kind = InstanceKind::kObject;
  std::string group;                  ///< Similarity group ("seating"); "" if none. Confusable.
  std::vector<std::string> synonyms;  ///< Other names of the same thing ("couch").
  std::vector<RoomType> rooms;        ///< Rooms it is typical of (room-correlated embedding).
  std::vector<std::string> colours;   ///< Plausible colours ("" entries allowed = none).
  std::vector<std::string> materials;
  std::vector<std::string> fine_names;  ///< Fine-grained names ("mantel clock"), partly known.
  double width_m = 0.2;                 ///< Typical size of an object (furniture sizes are in the
  double depth_m = 0.2;                 ///< generator's templates).
  double height_m = 0.2;
};

/// Every category, structure first.
const std::vector<CategoryInfo>& allCategories();
/// The category with this canonical name, or nullptr.
const CategoryInfo* findCategory(std::string_view name);
/// Canonical category of a phrase that is exactly a category name, synonym or fine-grained name
/// (case-insensitive, surrounding spaces and a leading article ignored); "" if none.
std::string canonicalCategory(std::string_view phrase);
/// The category an open-vocabulary detector looks for in `phrase`: canonicalCategory(phrase), or,
/// if the phrase is not a name itself, that of the phrase without its leading colour, material and
/// size words ("brown chair" -> chair). Real detectors are weak on attributes; telling the brown
/// chair from the others is left to the map and the validator. Empty if nothing is known.
std::string detectorCategory(std::string_view phrase);
/// A phrase split like detectorCategory(): its category and the attribute words that had to be
/// stripped to find it ("small blue bottle" -> bottle, {small, blue}; "mantel clock" -> clock, {}).
struct AttributedCategory {
  std::string category;                 ///< "" if nothing is known.
  std::vector<std::string> attributes;  ///< Colour, material and size words, in phrase order.
};
AttributedCategory splitAttributes(std::string_view phrase);
/// The fine-grained name a phrase names, with or without leading attribute words ("mantel clock",
/// "white mantel clock" -> "mantel clock"); "" for a category name, a synonym or an unknown phrase.
std::string fineNameOf(std::string_view phrase);
/// True if every attribute word names the instance's colour, material or size.
bool attributesMatch(const std::vector<std::string>& words, const std::string& colour,
                     const std::string& material, const std::string& size);
/// True if both categories are in the same non-empty similarity group (and differ).
bool similarCategories(std::string_view a, std::string_view b);

/// Attribute words.
const std::vector<std::string>& colourWords();
const std::vector<std::string>& materialWords();
const std::vector<std::string>& sizeWords();  ///< "small", "medium", "large"

/// A need and the category that meets it ("I need to dry my hands" -> towel), in several
/// phrasings (texts[0] is the canonical one).
struct Demand {
  std::vector<std::string> texts;
  std::string category;
};
const std::vector<Demand>& demands();

/// Lower-cases ASCII and turns every non-alphanumeric character into a separator; returns the
/// words.
std::vector<std::string> tokenizeWords(std::string_view text);

}  // namespace divnav::sim
