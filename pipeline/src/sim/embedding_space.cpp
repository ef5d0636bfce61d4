// SIMULATION ONLY: the simulated vision-language embedding space.
#include "divnav/sim/embedding_space.hpp"

#include <cmath>

#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {
namespace {

void normalise(std::span<float> v) {
  double n2 = 0.0;
  for (const float x : v) n2 += static_cast<double>(x) * x;
  const double inv = n2 > 0.0 ? 1.0 / std::sqrt(n2) : 0.0;
  for (float& x : v) x = static_cast<float>(x * inv);
}

void axpy(double a, std::span<const float> x, std::span<float> y) {
  for (std::size_t i = 0; i < y.size(); ++i) y[i] += static_cast<float>(a * x[i]);
}

const char* const kStopWords[] = {
    "a",     "an",      "the",      "find",   "go",   "to",      "look", "for",   "please",
    "me",    "my",      "i",        "need",   "want", "of",      "on",   "in",    "inside",
    "under", "near",    "next",     "by",     "with", "and",     "is",   "it",    "this",
    "that",  "some",    "navigate", "locate", "get",  "at",      "top",  "from",  "not",
    "far",   "there",   "which",    "where",  "one",  "search",  "show", "bring", "beside",
    "below", "beneath", "close",    "into",   "onto", "photo of"};

}  // namespace

float dot(std::span<const float> a, std::span<const float> b) noexcept {
  float s = 0.0f;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

Status EmbeddingSpaceConfig::validate() const {
  if (dim < 8 || dim > 8192) {
    return {ErrorCode::kInvalidArgument, "embedding dim must be in [8, 8192]"};
  }
  for (const double w :
       {room_weight, group_weight, room_object_weight, synonym_noise, phrase_attribute_weight,
        phrase_room_weight, phrase_unknown_weight, visual_attribute_weight, visual_room_weight,
        visual_structure_room_weight, visual_fine_weight, visual_instance_noise}) {
    if (!std::isfinite(w) || w < 0.0 || w > 10.0) {
      return {ErrorCode::kInvalidArgument, "embedding space weights must be in [0, 10]"};
    }
  }
  if (!(fine_known_min >= 0.0 && fine_known_min <= fine_known_max && fine_known_max <= 1.0)) {
    return {ErrorCode::kInvalidArgument, "need 0 <= fine_known_min <= fine_known_max <= 1"};
  }
  return Status::ok();
}

Expected<EmbeddingSpace> EmbeddingSpace::create(const EmbeddingSpaceConfig& config) {
  if (Status s = config.validate(); !s) return s;
  EmbeddingSpace space(config);
  space.build();
  return space;
}

void EmbeddingSpace::direction(std::string_view tag, std::span<float> out) const {
  SimRandom rng(deriveSeed(config_.seed, tag));
  for (float& x : out) x = static_cast<float>(rng.gaussian());
  normalise(out);
}

void EmbeddingSpace::build() {
  const auto d = static_cast<std::size_t>(config_.dim);
  const auto dir = [&](const std::string& tag) {
    std::vector<float> v(d);
    direction(tag, v);
    return v;
  };
  // Room and category base directions.
  std::vector<std::vector<float>> room_base;
  for (const RoomType t : allRoomTypes())
    room_base.push_back(dir(std::string("room:") + roomTypeName(t)));
  std::map<std::string, std::vector<float>> cat_base;
  for (const auto& c : allCategories()) cat_base[c.name] = dir("category:" + c.name);

  for (const auto& c : allCategories()) {
    std::vector<float> v = cat_base[c.name];
    if (!c.rooms.empty()) {
      for (const RoomType r : c.rooms) {
        axpy(config_.room_weight / static_cast<double>(c.rooms.size()),
             room_base[static_cast<std::size_t>(r)], v);
      }
    }
    if (!c.group.empty()) axpy(config_.group_weight, dir("group:" + c.group), v);
    normalise(v);
    categories_[c.name] = std::move(v);
  }
  for (const RoomType t : allRoomTypes()) {
    std::vector<float> v = room_base[static_cast<std::size_t>(t)];
    std::vector<const CategoryInfo*> typical;
    for (const auto& c : allCategories()) {
      for (const RoomType r : c.rooms) {
        if (r == t) typical.push_back(&c);
      }
    }
    for (const CategoryInfo* c : typical) {
      axpy(config_.room_object_weight / std::sqrt(static_cast<double>(typical.size())),
           cat_base[c->name], v);
    }
    normalise(v);
    rooms_.push_back(std::move(v));
  }
  for (const auto* list : {&colourWords(), &materialWords(), &sizeWords()}) {
    for (const auto& w : *list) attributes_[w] = dir("attribute:" + w);
  }

  // Lexicon for phrase parsing (longest match first).
  const auto add = [&](const std::string& phrase, LexEntry entry) {
    lexicon_.emplace(phrase, std::move(entry));
    std::size_t words = 1;
    for (const char ch : phrase) words += ch == ' ' ? 1 : 0;
    max_phrase_words_ = std::max(max_phrase_words_, words);
  };
  for (const char* w : kStopWords) add(w, {LexEntry::Type::kStop, "", RoomType::kHallway});
  for (const auto& [w, _] : attributes_)
    add(w, {LexEntry::Type::kAttribute, w, RoomType::kHallway});
  for (const auto& [w, t] : roomWords()) add(w, {LexEntry::Type::kRoom, "", t});
  for (const auto& c : allCategories()) {
    add(c.name, {LexEntry::Type::kCategory, c.name, RoomType::kHallway});
    for (const auto& s : c.synonyms) add(s, {LexEntry::Type::kSynonym, c.name, RoomType::kHallway});
    for (const auto& f : c.fine_names) add(f, {LexEntry::Type::kFine, f, RoomType::kHallway});
  }
}

std::span<const float> EmbeddingSpace::categoryVector(std::string_view category) const {
  const auto it = categories_.find(category);
  return it == categories_.end() ? std::span<const float>() : std::span<const float>(it->second);
}

std::span<const float> EmbeddingSpace::roomVector(RoomType type) const {
  return rooms_[static_cast<std::size_t>(type)];
}

std::span<const float> EmbeddingSpace::attributeVector(std::string_view word) const {
  const auto it = attributes_.find(word);
  return it == attributes_.end() ? std::span<const float>() : std::span<const float>(it->second);
}

Status EmbeddingSpace::embedPhrase(std::string_view text, std::span<float> out) const {
  if (out.size() != static_cast<std::size_t>(config_.dim)) {
    return {ErrorCode::kSizeMismatch, "text embedding output has " + std::to_string(out.size()) +
                                          " floats, the space has dim " +
                                          std::to_string(config_.dim)};
  }
  const std::vector<std::string> words = tokenizeWords(text);
  struct Piece {
    LexEntry::Type type;
    std::string key;
    RoomType room;
  };
  std::vector<Piece> pieces;
  for (std::size_t i = 0; i < words.size();) {
    bool matched = false;
    for (std::size_t n = std::min(max_phrase_words_, words.size() - i); n >= 1 && !matched; --n) {
      std::string phrase = words[i];
      for (std::size_t k = 1; k < n; ++k) phrase += ' ' + words[i + k];
      const auto it = lexicon_.find(phrase);
      if (it == lexicon_.end()) continue;
      if (it->second.type != LexEntry::Type::kStop) {
        // Synonyms and fine names keep their own word as the key for their direction.
        const bool own_word = it->second.type == LexEntry::Type::kSynonym;
        pieces.push_back({it->second.type, own_word ? phrase : it->second.key, it->second.room});
        if (own_word) pieces.back().key = it->second.key + "|" + phrase;
      }
      i += n;
      matched = true;
    }
    if (!matched) {
      pieces.push_back({LexEntry::Type::kStop, words[i], RoomType::kHallway});  // unknown word
      pieces.back().key = "unknown:" + words[i];
      ++i;
    }
  }
  // Unknown words were stored with type kStop and a "unknown:" key.
  bool has_object = false, has_known = false;
  for (const Piece& p : pieces) {
    const bool unknown = p.type == LexEntry::Type::kStop;
    has_known = has_known || !unknown;
    has_object = has_object || p.type == LexEntry::Type::kCategory ||
                 p.type == LexEntry::Type::kSynonym || p.type == LexEntry::Type::kFine;
  }
  if (pieces.empty()) {
    return {ErrorCode::kInvalidArgument,
            "phrase \"" + std::string(text) + "\" has no content word to embed"};
  }
  std::fill(out.begin(), out.end(), 0.0f);
  std::vector<float> tmp(out.size());
  for (const Piece& p : pieces) {
    switch (p.type) {
      case LexEntry::Type::kCategory:
        axpy(1.0, categoryVector(p.key), out);
        break;
      case LexEntry::Type::kSynonym: {
        const std::string category = p.key.substr(0, p.key.find('|'));
        direction("synonym:" + p.key.substr(p.key.find('|') + 1), tmp);
        std::vector<float> v(categoryVector(category).begin(), categoryVector(category).end());
        axpy(config_.synonym_noise, tmp, v);
        normalise(v);
        axpy(1.0, v, out);
        break;
      }
      case LexEntry::Type::kFine: {
        const std::string category = canonicalCategory(p.key);
        const double known = config_.fine_known_min +
                             (config_.fine_known_max - config_.fine_known_min) *
                                 static_cast<double>(splitMix64(fnv1a64("known:" + p.key)) >> 11) *
                                 0x1.0p-53;
        direction("fine:" + p.key, tmp);
        std::vector<float> v(out.size(), 0.0f);
        axpy(known, categoryVector(category), v);
        axpy(1.0 - known, tmp, v);
        normalise(v);
        axpy(1.0, v, out);
        break;
      }
      case LexEntry::Type::kRoom:
        axpy(has_object ? config_.phrase_room_weight : 1.0, roomVector(p.room), out);
        break;
      case LexEntry::Type::kAttribute:
        axpy(has_object ? config_.phrase_attribute_weight : 1.0, attributeVector(p.key), out);
        break;
      case LexEntry::Type::kStop:
        direction(p.key, tmp);
        axpy(has_known ? config_.phrase_unknown_weight : 1.0, tmp, out);
        break;
    }
  }
  normalise(out);
  return Status::ok();
}

void EmbeddingSpace::visualEmbedding(const Scene& scene, const Instance& inst,
                                     std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.0f);
  std::vector<float> tmp(out.size());
  const auto cat = categoryVector(inst.category);
  if (!cat.empty()) {
    axpy(1.0, cat, out);
  } else {
    direction("category:" + inst.category, tmp);
    axpy(1.0, tmp, out);
  }
  const bool structure = inst.kind == InstanceKind::kStructure;
  if (inst.room_id >= 0 && static_cast<std::size_t>(inst.room_id) < scene.rooms.size()) {
    axpy(structure ? config_.visual_structure_room_weight : config_.visual_room_weight,
         roomVector(scene.rooms[static_cast<std::size_t>(inst.room_id)].type), out);
  }
  for (const std::string* a : {&inst.attributes.colour, &inst.attributes.material}) {
    const auto v = attributeVector(*a);
    if (!v.empty()) axpy(config_.visual_attribute_weight, v, out);
  }
  if (!inst.attributes.fine_name.empty()) {
    direction("fine:" + inst.attributes.fine_name, tmp);
    axpy(config_.visual_fine_weight, tmp, out);
  }
  if (!structure && config_.visual_instance_noise > 0.0) {
    direction("instance:" + std::to_string(scene.seed) + ":" + std::to_string(inst.id), tmp);
    axpy(config_.visual_instance_noise, tmp, out);
  }
  normalise(out);
}

void EmbeddingSpace::voidEmbedding(std::span<float> out) const { direction("void", out); }

}  // namespace divnav::sim
