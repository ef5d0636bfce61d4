// SIMULATION ONLY. The rule-based decomposer on the generated episodes' instructions (issue 10:
// several templates per kind and synonyms, so the decomposer is not only tested on its own
// templates): the primary target it extracts must name the target's category, and the constraints
// it states must be as many as the instruction's relations. The failure rate is printed per kind;
// the test requires 95 % overall.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "divnav/language/rule_decomposer.hpp"
#include "divnav/sim/episode.hpp"
#include "divnav/sim/scene_generator.hpp"
#include "divnav/sim/vocabulary.hpp"

namespace divnav {
namespace {

const std::string kLexiconPath = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language/lexicon.yaml";

TEST(GeneratedInstructions, TheRuleDecomposerReadsThem) {
  auto lexicon = Lexicon::loadFile(kLexiconPath);
  ASSERT_TRUE(lexicon.hasValue()) << lexicon.status().toString();
  RuleDecomposer rules(std::move(*lexicon));
  std::map<std::string, std::pair<int, int>> per_kind;  // kind -> (targets, wrong)
  int total = 0, wrong = 0, printed = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    auto scene = sim::generateScene(seed);
    ASSERT_TRUE(scene.hasValue());
    sim::EpisodeConfig ec;
    ec.count = 5;
    auto episodes = sim::generateEpisodes(*scene, ec);
    ASSERT_TRUE(episodes.hasValue()) << episodes.status().toString();
    for (const sim::Episode& ep : *episodes) {
      for (const sim::EpisodeTarget& t : ep.targets) {
        auto d = rules.decompose(t.instruction);
        const bool primary_ok = d && sim::detectorCategory(d->primary) == t.category;
        const bool constraints_ok =
            d && static_cast<int>(statedConstraints(*d).size()) == t.relationCount();
        const bool ok = primary_ok && constraints_ok;
        auto& row = per_kind[sim::instructionKindName(t.kind)];
        ++row.first;
        ++total;
        if (!ok) {
          ++row.second;
          ++wrong;
          if (printed++ < 25) {
            std::printf("  %-14s \"%s\" -> primary \"%s\", %d constraint(s) (want %s, %d)\n",
                        sim::instructionKindName(t.kind), t.instruction.c_str(),
                        d ? d->primary.c_str() : "(error)",
                        d ? static_cast<int>(statedConstraints(*d).size()) : -1, t.category.c_str(),
                        t.relationCount());
          }
        }
      }
    }
  }
  for (const auto& [kind, row] : per_kind) {
    std::printf("%-14s %4d instructions, %3d misread\n", kind.c_str(), row.first, row.second);
  }
  std::printf("total %d instructions, %d misread (%.1f %%)\n", total, wrong, 100.0 * wrong / total);
  EXPECT_EQ(per_kind.size(), sim::allInstructionKinds().size());
  EXPECT_LE(wrong, total / 20);
}

}  // namespace
}  // namespace divnav
