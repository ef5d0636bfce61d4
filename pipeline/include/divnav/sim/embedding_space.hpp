#pragma once
/// @file embedding_space.hpp
/// SIMULATION ONLY. A simulated vision-language embedding space (stand-in for CLIP): unit vectors
/// in `dim` dimensions for categories, rooms and attributes, built deterministically from a seed
/// with structure:
/// - a category vector = its own random direction + a share of its typical rooms' directions +
///   a share of its similarity group's direction (cup ~ bottle, sofa ~ armchair);
/// - a synonym ("couch") = its category's vector plus a little noise (cosine ~0.97);
/// - a room vector = its own direction + a share of its typical objects' directions
///   (bathroom ~ towel, toilet, sink);
/// - a fine-grained name ("mantel clock") = a mix of its base category and its own direction, with
///   a per-name "known" share in [fine_known_min, fine_known_max]: only partly known;
/// - an unknown word = a hash-seeded pseudo-random direction.
/// Phrases compose by a weighted sum of their words' vectors (objects 1, rooms and attributes less
/// when an object is named), normalised.

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/vocabulary.hpp"

namespace divnav::sim {

struct EmbeddingSpaceConfig {
  int dim = 768;
  std::uint64_t seed = 7;
  double room_weight = 0.5;         ///< Typical-room share of a category vector.
  double group_weight = 0.6;        ///< Similarity-group share of a category vector.
  double room_object_weight = 0.5;  ///< Typical-object share of a room vector.
  double synonym_noise = 0.25;
  double fine_known_min = 0.3;
  double fine_known_max = 0.8;
  double phrase_attribute_weight = 0.45;      ///< An attribute word next to an object word.
  double phrase_room_weight = 0.5;            ///< A room word next to an object word.
  double phrase_unknown_weight = 0.35;        ///< An unknown word next to known words.
  double visual_attribute_weight = 0.35;      ///< Colour/material share of an instance's look.
  double visual_room_weight = 0.3;            ///< Room context in an object's or furniture's look.
  double visual_structure_room_weight = 0.9;  ///< Room context in a wall/floor/ceiling's look.
  double visual_fine_weight = 0.3;            ///< Fine-grained identity in an instance's look.
  double visual_instance_noise = 0.2;         ///< Per-instance random look.

  Status validate() const;
};

/// Immutable after create(): every const method is thread safe.
class EmbeddingSpace {
 public:
  static Expected<EmbeddingSpace> create(const EmbeddingSpaceConfig& config);

  int dim() const noexcept { return config_.dim; }
  const EmbeddingSpaceConfig& config() const noexcept { return config_; }

  /// Unit vector of a canonical category (vocabulary.hpp); empty if unknown.
  std::span<const float> categoryVector(std::string_view category) const;
  std::span<const float> roomVector(RoomType type) const;
  /// Colour, material or size word; empty if unknown.
  std::span<const float> attributeVector(std::string_view word) const;

  /// Unit embedding of a phrase into out (size dim()). kInvalidArgument if out has the wrong
  /// size or the phrase has no content word (empty, only stop words).
  Status embedPhrase(std::string_view text, std::span<float> out) const;

  /// The noise-free look of an instance (what a perfect image encoder would see), unit norm,
  /// into out (size dim()).
  void visualEmbedding(const Scene& scene, const Instance& instance, std::span<float> out) const;
  /// The look of "nothing" (pixels that hit no instance).
  void voidEmbedding(std::span<float> out) const;

  /// A pseudo-random unit direction named by tag (deterministic in seed and tag).
  void direction(std::string_view tag, std::span<float> out) const;

 private:
  explicit EmbeddingSpace(const EmbeddingSpaceConfig& config) : config_(config) {}
  void build();

  struct LexEntry {
    enum class Type { kCategory, kSynonym, kFine, kRoom, kAttribute, kStop } type;
    std::string key;  ///< Canonical category / fine name / attribute word.
    RoomType room = RoomType::kHallway;
  };

  EmbeddingSpaceConfig config_;
  std::map<std::string, std::vector<float>, std::less<>> categories_;
  std::map<std::string, std::vector<float>, std::less<>> attributes_;
  std::vector<std::vector<float>> rooms_;                 ///< Indexed by RoomType.
  std::map<std::string, LexEntry, std::less<>> lexicon_;  ///< Phrase (space-joined) -> entry.
  std::size_t max_phrase_words_ = 1;
};

/// Dot product of two equally sized vectors.
float dot(std::span<const float> a, std::span<const float> b) noexcept;

}  // namespace divnav::sim
