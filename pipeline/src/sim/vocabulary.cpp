// SIMULATION ONLY: the simulated world's vocabulary tables.
#include "divnav/sim/vocabulary.hpp"

#include <algorithm>
#include <cctype>
#include <unordered_map>

namespace divnav::sim {
namespace {

using R = RoomType;
using K = InstanceKind;

std::vector<CategoryInfo> makeCategories() {
  // clang-format off
  std::vector<CategoryInfo> c = {
    // Structure.
    {"wall", K::kStructure, "", {}, {}, {"white"}, {}, {}},
    {"floor", K::kStructure, "", {"flooring"}, {}, {}, {"wood"}, {}},
    {"ceiling", K::kStructure, "", {}, {}, {"white"}, {}, {}},
    // Furniture (sizes come from the generator's templates).
    {"counter", K::kFurniture, "worktop", {"countertop", "kitchen counter"}, {R::kKitchen}, {"white", "grey", "black", "brown"}, {"wood", "stone"}, {}},
    {"sink", K::kFurniture, "", {"washbasin", "basin"}, {R::kBathroom, R::kKitchen}, {"white", "grey"}, {"ceramic", "metal"}, {}},
    {"fridge", K::kFurniture, "", {"refrigerator"}, {R::kKitchen}, {"white", "grey", "black"}, {"metal"}, {}},
    {"table", K::kFurniture, "table", {"dining table", "kitchen table"}, {R::kKitchen, R::kLivingRoom}, {"brown", "white", "black"}, {"wood", "glass", "metal"}, {}},
    {"chair", K::kFurniture, "seating", {"dining chair", "office chair"}, {R::kKitchen, R::kOffice}, {"brown", "black", "white", "red", "blue"}, {"wood", "plastic", "metal"}, {}},
    {"sofa", K::kFurniture, "seating", {"couch", "settee"}, {R::kLivingRoom}, {"grey", "blue", "brown", "red", "green", "black"}, {"fabric", "leather"}, {}},
    {"armchair", K::kFurniture, "seating", {"easy chair"}, {R::kLivingRoom}, {"grey", "blue", "brown", "red", "green"}, {"fabric", "leather"}, {}},
    {"coffee table", K::kFurniture, "table", {"low table"}, {R::kLivingRoom}, {"brown", "white", "black"}, {"wood", "glass"}, {}},
    {"tv stand", K::kFurniture, "storage", {"tv cabinet", "media console"}, {R::kLivingRoom}, {"black", "brown", "white"}, {"wood"}, {}},
    {"shelf", K::kFurniture, "storage", {"bookshelf", "bookcase", "shelves", "shelving unit"}, {R::kLivingRoom, R::kOffice}, {"brown", "white", "black"}, {"wood", "metal"}, {}},
    {"rug", K::kFurniture, "", {"carpet", "mat"}, {R::kLivingRoom, R::kBedroom}, {"red", "blue", "green", "grey", "beige", "orange"}, {"fabric"}, {}},
    {"bed", K::kFurniture, "", {}, {R::kBedroom}, {"white", "blue", "grey", "green"}, {"fabric", "wood"}, {}},
    {"nightstand", K::kFurniture, "storage", {"bedside table", "night table"}, {R::kBedroom}, {"brown", "white"}, {"wood"}, {}},
    {"wardrobe", K::kFurniture, "storage", {"closet", "armoire"}, {R::kBedroom}, {"brown", "white"}, {"wood"}, {}},
    {"dresser", K::kFurniture, "storage", {"chest of drawers"}, {R::kBedroom}, {"brown", "white"}, {"wood"}, {}},
    {"desk", K::kFurniture, "table", {"writing desk", "work desk"}, {R::kOffice}, {"brown", "white", "black"}, {"wood", "metal"}, {}},
    {"cabinet", K::kFurniture, "storage", {"cupboard"}, {R::kOffice, R::kHallway, R::kKitchen}, {"brown", "white", "grey"}, {"wood", "metal"}, {}},
    {"toilet", K::kFurniture, "", {"wc", "toilet bowl"}, {R::kBathroom}, {"white"}, {"ceramic"}, {}},
    {"bathtub", K::kFurniture, "", {"tub", "bath"}, {R::kBathroom}, {"white"}, {"ceramic"}, {}},
    {"bench", K::kFurniture, "seating", {}, {R::kHallway}, {"brown", "black", "white"}, {"wood", "metal"}, {}},
    // Small objects (typical size in metres: width, depth, height).
    {"towel", K::kObject, "linens", {}, {R::kBathroom}, {"white", "blue", "red", "green", "yellow", "pink", "grey"}, {"fabric"}, {"bath towel", "hand towel", "striped beach towel"}, 0.32, 0.22, 0.08},
    {"remote", K::kObject, "electronics", {"remote control", "tv remote"}, {R::kLivingRoom}, {"black", "grey", "white"}, {"plastic"}, {}, 0.06, 0.18, 0.03},
    {"cup", K::kObject, "drinkware", {"mug", "coffee mug"}, {R::kKitchen}, {"white", "red", "blue", "black", "green"}, {"ceramic", "glass", "plastic"}, {"espresso cup", "travel mug"}, 0.09, 0.09, 0.11},
    {"bottle", K::kObject, "drinkware", {"flask"}, {R::kKitchen, R::kBathroom}, {"green", "blue", "white"}, {"glass", "plastic"}, {"wine bottle", "shampoo bottle"}, 0.08, 0.08, 0.28},
    {"bowl", K::kObject, "dishes", {"dish"}, {R::kKitchen}, {"white", "blue", "red", "brown"}, {"ceramic", "glass", "wood"}, {"fruit bowl", "cereal bowl"}, 0.2, 0.2, 0.08},
    {"kettle", K::kObject, "", {"teapot"}, {R::kKitchen}, {"white", "black", "red", "grey"}, {"metal", "plastic"}, {}, 0.22, 0.16, 0.24},
    {"apple", K::kObject, "food", {}, {R::kKitchen}, {"red", "green"}, {}, {}, 0.08, 0.08, 0.08},
    {"book", K::kObject, "reading", {"novel", "notebook"}, {R::kOffice, R::kLivingRoom, R::kBedroom}, {"red", "blue", "green", "yellow", "black", "white"}, {"paper"}, {"cookbook", "hardcover atlas"}, 0.17, 0.24, 0.05},
    {"laptop", K::kObject, "electronics", {"notebook computer", "computer"}, {R::kOffice, R::kBedroom}, {"grey", "black", "white"}, {"metal", "plastic"}, {}, 0.34, 0.24, 0.03},
    {"phone", K::kObject, "electronics", {"cellphone", "smartphone", "mobile phone"}, {R::kLivingRoom, R::kBedroom}, {"black", "white", "blue"}, {"plastic", "glass"}, {}, 0.08, 0.15, 0.02},
    {"plant", K::kObject, "decor", {"houseplant", "potted plant"}, {R::kLivingRoom, R::kOffice}, {"green"}, {"ceramic", "plastic"}, {"snake plant", "bonsai tree"}, 0.32, 0.32, 0.6},
    {"vase", K::kObject, "decor", {}, {R::kLivingRoom}, {"white", "blue", "red", "green"}, {"ceramic", "glass"}, {"flower vase", "bud vase"}, 0.14, 0.14, 0.28},
    {"lamp", K::kObject, "lighting", {"table lamp", "light"}, {R::kBedroom, R::kOffice, R::kLivingRoom}, {"white", "black", "yellow"}, {"metal", "ceramic"}, {"reading lamp", "banker lamp"}, 0.24, 0.24, 0.45},
    {"clock", K::kObject, "decor", {}, {R::kLivingRoom, R::kBedroom}, {"white", "black", "brown"}, {"wood", "metal", "plastic"}, {"mantel clock", "alarm clock"}, 0.18, 0.09, 0.18},
    {"candle", K::kObject, "decor", {}, {R::kLivingRoom, R::kBathroom}, {"white", "red", "yellow"}, {"wax"}, {"pillar candle", "mini spa candle"}, 0.08, 0.08, 0.14},
    {"pillow", K::kObject, "linens", {"cushion"}, {R::kBedroom, R::kLivingRoom}, {"white", "blue", "red", "grey", "yellow"}, {"fabric"}, {"throw pillow"}, 0.45, 0.35, 0.14},
    {"teddy bear", K::kObject, "toy", {"stuffed animal", "plush toy"}, {R::kBedroom}, {"brown", "white", "pink"}, {"fabric"}, {}, 0.25, 0.2, 0.35},
    {"soap", K::kObject, "", {"bar of soap", "soap bar"}, {R::kBathroom}, {"white", "pink", "green"}, {}, {}, 0.09, 0.06, 0.04},
    {"toothbrush", K::kObject, "", {}, {R::kBathroom}, {"blue", "white", "green", "red"}, {"plastic"}, {}, 0.04, 0.04, 0.19},
    {"trash can", K::kObject, "container", {"bin", "garbage can", "wastebasket", "trash bin"}, {R::kOffice, R::kKitchen, R::kBathroom}, {"black", "grey", "white"}, {"metal", "plastic"}, {}, 0.3, 0.3, 0.4},
    {"basket", K::kObject, "container", {"hamper"}, {R::kBedroom, R::kBathroom}, {"brown", "white"}, {"wicker", "plastic"}, {"laundry basket", "wicker basket"}, 0.4, 0.3, 0.35},
    {"backpack", K::kObject, "bag", {"rucksack", "bag"}, {R::kOffice, R::kHallway}, {"black", "blue", "red", "green"}, {"fabric"}, {}, 0.3, 0.2, 0.45},
    {"shoes", K::kObject, "footwear", {"sneakers", "pair of shoes"}, {R::kHallway, R::kBedroom}, {"black", "white", "brown", "red"}, {"leather", "fabric"}, {"running shoes", "slippers"}, 0.3, 0.28, 0.12},
    {"umbrella", K::kObject, "", {}, {R::kHallway}, {"black", "red", "blue"}, {"fabric"}, {}, 0.1, 0.1, 0.9},
    {"keys", K::kObject, "", {"key", "keychain"}, {R::kHallway}, {"grey"}, {"metal"}, {}, 0.08, 0.05, 0.02},
    {"fire extinguisher", K::kObject, "", {"extinguisher"}, {R::kKitchen, R::kHallway}, {"red"}, {"metal"}, {}, 0.18, 0.18, 0.55},
    {"picture frame", K::kObject, "decor", {"photo frame", "photo"}, {R::kLivingRoom, R::kBedroom}, {"black", "white", "brown"}, {"wood", "metal"}, {}, 0.2, 0.04, 0.25},
  };
  // clang-format on
  return c;
}

std::string normalisePhrase(std::string_view phrase) {
  std::vector<std::string> words = tokenizeWords(phrase);
  std::size_t first = 0;
  while (first < words.size() &&
         (words[first] == "a" || words[first] == "an" || words[first] == "the")) {
    ++first;
  }
  std::string out;
  for (std::size_t i = first; i < words.size(); ++i) {
    if (!out.empty()) out += ' ';
    out += words[i];
  }
  return out;
}

const std::unordered_map<std::string, std::string>& categoryLookup() {
  static const std::unordered_map<std::string, std::string> lookup = [] {
    std::unordered_map<std::string, std::string> m;
    for (const auto& c : allCategories()) {
      m.emplace(c.name, c.name);
      for (const auto& s : c.synonyms) m.emplace(s, c.name);
      for (const auto& f : c.fine_names) m.emplace(f, c.name);
    }
    return m;
  }();
  return lookup;
}

}  // namespace

const std::vector<RoomType>& allRoomTypes() {
  static const std::vector<RoomType> types = {R::kHallway,  R::kLivingRoom, R::kKitchen,
                                              R::kBathroom, R::kBedroom,    R::kOffice};
  return types;
}

const char* roomTypeName(RoomType type) noexcept {
  switch (type) {
    case R::kHallway:
      return "hallway";
    case R::kLivingRoom:
      return "living room";
    case R::kKitchen:
      return "kitchen";
    case R::kBathroom:
      return "bathroom";
    case R::kBedroom:
      return "bedroom";
    case R::kOffice:
      return "office";
  }
  return "unknown";
}

const std::vector<std::pair<std::string, RoomType>>& roomWords() {
  static const std::vector<std::pair<std::string, RoomType>> words = {
      {"hallway", R::kHallway},        {"corridor", R::kHallway},
      {"hall", R::kHallway},           {"entrance", R::kHallway},
      {"living room", R::kLivingRoom}, {"lounge", R::kLivingRoom},
      {"family room", R::kLivingRoom}, {"sitting room", R::kLivingRoom},
      {"kitchen", R::kKitchen},        {"kitchenette", R::kKitchen},
      {"bathroom", R::kBathroom},      {"restroom", R::kBathroom},
      {"washroom", R::kBathroom},      {"bedroom", R::kBedroom},
      {"guest room", R::kBedroom},     {"office", R::kOffice},
      {"study", R::kOffice},           {"home office", R::kOffice},
  };
  return words;
}

std::optional<RoomType> roomTypeFromText(std::string_view text) {
  const std::string norm = normalisePhrase(text);
  for (const auto& [word, type] : roomWords()) {
    if (word == norm) return type;
  }
  return std::nullopt;
}

const char* instanceKindName(InstanceKind kind) noexcept {
  switch (kind) {
    case K::kStructure:
      return "structure";
    case K::kFurniture:
      return "furniture";
    case K::kObject:
      return "object";
  }
  return "unknown";
}

std::optional<InstanceKind> instanceKindFromName(std::string_view name) {
  if (name == "structure") return K::kStructure;
  if (name == "furniture") return K::kFurniture;
  if (name == "object") return K::kObject;
  return std::nullopt;
}

const std::vector<CategoryInfo>& allCategories() {
  static const std::vector<CategoryInfo> categories = makeCategories();
  return categories;
}

const CategoryInfo* findCategory(std::string_view name) {
  for (const auto& c : allCategories()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::string canonicalCategory(std::string_view phrase) {
  const auto& lookup = categoryLookup();
  const auto it = lookup.find(normalisePhrase(phrase));
  return it == lookup.end() ? std::string() : it->second;
}

AttributedCategory splitAttributes(std::string_view phrase) {
  AttributedCategory out;
  out.category = canonicalCategory(phrase);
  if (!out.category.empty()) return out;
  const std::vector<std::string> words = tokenizeWords(normalisePhrase(phrase));
  auto isAttribute = [](const std::string& w) {
    for (const auto* list : {&colourWords(), &materialWords(), &sizeWords()}) {
      if (std::find(list->begin(), list->end(), w) != list->end()) return true;
    }
    return false;
  };
  std::size_t first = 0;
  while (first < words.size() && isAttribute(words[first])) ++first;
  if (first == 0 || first == words.size()) return out;
  std::string rest;
  for (std::size_t i = first; i < words.size(); ++i) rest += (rest.empty() ? "" : " ") + words[i];
  out.category = canonicalCategory(rest);
  if (!out.category.empty()) out.attributes.assign(words.begin(), words.begin() + first);
  return out;
}

std::string detectorCategory(std::string_view phrase) { return splitAttributes(phrase).category; }

std::string fineNameOf(std::string_view phrase) {
  const AttributedCategory parts = splitAttributes(phrase);
  if (parts.category.empty()) return "";
  std::vector<std::string> words = tokenizeWords(normalisePhrase(phrase));
  std::string rest;
  for (std::size_t i = parts.attributes.size(); i < words.size(); ++i) {
    rest += (rest.empty() ? "" : " ") + words[i];
  }
  const CategoryInfo* info = findCategory(parts.category);
  if (info == nullptr) return "";
  for (const std::string& fine : info->fine_names) {
    if (fine == rest) return fine;
  }
  return "";
}

bool attributesMatch(const std::vector<std::string>& words, const std::string& colour,
                     const std::string& material, const std::string& size) {
  for (const std::string& w : words) {
    if (w != colour && w != material && w != size) return false;
  }
  return true;
}

bool similarCategories(std::string_view a, std::string_view b) {
  if (a == b) return false;
  const CategoryInfo* ca = findCategory(a);
  const CategoryInfo* cb = findCategory(b);
  return ca != nullptr && cb != nullptr && !ca->group.empty() && ca->group == cb->group;
}

const std::vector<std::string>& colourWords() {
  static const std::vector<std::string> words = {"red",    "blue",  "green", "yellow",
                                                 "white",  "black", "grey",  "brown",
                                                 "orange", "pink",  "beige", "purple"};
  return words;
}

const std::vector<std::string>& materialWords() {
  static const std::vector<std::string> words = {"wood",  "metal",  "plastic", "ceramic",
                                                 "glass", "fabric", "leather", "paper",
                                                 "stone", "wicker", "wax"};
  return words;
}

const std::vector<std::string>& sizeWords() {
  static const std::vector<std::string> words = {"small", "medium", "large"};
  return words;
}

const std::vector<Demand>& demands() {
  static const std::vector<Demand> list = {
      {{"I need to dry my hands", "my hands are wet, I need something to dry them",
        "I just got out of the shower and need to dry myself"},
       "towel"},
      {{"I want to watch something on TV", "I want to change the TV channel",
        "the TV is too loud, I need to turn it down"},
       "remote"},
      {{"I am thirsty and want a hot drink", "I would like a cup of tea",
        "I want to drink some coffee"},
       "cup"},
      {{"I need to brush my teeth", "my teeth need brushing", "I want to clean my teeth"},
       "toothbrush"},
      {{"the kitchen is on fire!", "help, there is a fire!", "something is burning, help!"},
       "fire extinguisher"},
      {{"I want to read a story before sleeping", "I would like something to read",
        "I feel like reading a novel"},
       "book"},
      {{"I have to answer an email", "I need to check my emails",
        "I have to write a report for work"},
       "laptop"},
      {{"it is raining and I have to go out", "it's pouring and I have to leave",
        "I need to stay dry in the rain"},
       "umbrella"},
      {{"I want to take a nap", "I am tired and want to lie down", "I need some sleep"}, "bed"},
      {{"my hands are greasy and need a good scrub", "I need something to lather my hands with",
        "these hands are filthy, I have to scrub them"},
       "soap"},
      {{"my child wants something to cuddle", "the baby needs a soft toy",
        "my kid can't sleep without a cuddly toy"},
       "teddy bear"},
      {{"I have to throw away this wrapper", "where can I put this rubbish?",
        "I need to get rid of some garbage"},
       "trash can"},
      {{"I am hungry for a piece of fruit", "I would like a healthy snack",
        "I want to eat some fruit"},
       "apple"},
      {{"I need to call my mother", "I want to text a friend", "I have to make a call"}, "phone"},
      {{"it is too dark to read here", "I need more light to read", "this room is too dark"},
       "lamp"},
  };
  return list;
}

std::vector<std::string> tokenizeWords(std::string_view text) {
  std::vector<std::string> words;
  std::string current;
  for (const char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) != 0) {
      current += static_cast<char>(std::tolower(u));
    } else if (!current.empty()) {
      words.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) words.push_back(current);
  return words;
}

}  // namespace divnav::sim
