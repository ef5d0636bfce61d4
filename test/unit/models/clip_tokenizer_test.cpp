#include "divnav/models/clip_tokenizer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace divnav::models {
namespace {

// Token ids worked out by hand from CLIP's published vocabulary layout:
// - bytes_to_unicode order: bytes '!'..'~' (33..126) are positions 0..93, 161..172 are 94..105,
//   174..255 are 106..187, then the other bytes in byte order: 0..32 -> 188..220,
//   127..160 -> 221..254, 173 -> 255. So a letter c in 33..126 has id c - 33.
// - The same symbols with </w> are 256 + position; merge k (0-based) is 512 + k; then
//   <|startoftext|>, <|endoftext|>.
constexpr int id(char c) { return c - 33; }
constexpr int idW(char c) { return 256 + c - 33; }

// Merges: 512 "ch", 513 "ir</w>", 514 "cha", 515 "chair</w>", 516 "ai", 517 "é</w>" (the
// bytes C3 A9, spelled by bytes_to_unicode as U+00C3 "Ã" and U+00A9 "©"); sot 518, eot 519.
const char* const kMerges =
    "#version: 0.2\n"
    "c h\n"
    "i r</w>\n"
    "ch a\n"
    "cha ir</w>\n"
    "a i\n"
    "\xC3\x83 \xC2\xA9</w>\n";
constexpr int kCh = 512, kCha = 514, kChairW = 515, kEacuteW = 517, kSot = 518, kEot = 519;

ClipTokenizer make(const std::string& text = kMerges, int max_merges = ClipTokenizer::kClipMerges) {
  auto t = ClipTokenizer::fromMergesText(text, max_merges, "test merges");
  EXPECT_TRUE(t.hasValue()) << t.status().toString();
  return std::move(t).value();
}

std::vector<int> enc(const ClipTokenizer& t, const std::string& text) {
  auto ids = t.encode(text);
  EXPECT_TRUE(ids.hasValue()) << ids.status().toString();
  return ids.hasValue() ? *ids : std::vector<int>{-1};
}

using Ids = std::vector<int>;

TEST(ClipTokenizer, VocabularyLayout) {
  const ClipTokenizer t = make();
  EXPECT_EQ(t.mergeCount(), 6);
  EXPECT_EQ(t.vocabularySize(), 512 + 6 + 2);
  EXPECT_EQ(t.startOfText(), kSot);
  EXPECT_EQ(t.endOfText(), kEot);
  EXPECT_EQ(t.symbol(0), "!");
  EXPECT_EQ(t.symbol(id('a')), "a");
  EXPECT_EQ(t.symbol(idW('a')), "a</w>");
  EXPECT_EQ(t.symbol(188), "\xC4\x80");       // byte 0 -> U+0100
  EXPECT_EQ(t.symbol(188 + 32), "\xC4\xA0");  // byte 32 (space) -> U+0120
  EXPECT_EQ(t.symbol(255), "\xC5\x83");       // byte 173 -> U+0143, the last
  EXPECT_EQ(t.symbol(kChairW), "chair</w>");
  EXPECT_EQ(t.idOf("<|endoftext|>"), kEot);
  EXPECT_EQ(t.idOf("nope"), -1);
}

TEST(ClipTokenizer, MergesApplyInRankOrder) {
  const ClipTokenizer t = make();
  // c h a i r</w>: "c h" (rank 0) -> "i r</w>" (1) -> "ch a" (2) -> "cha ir</w>" (3); "a i"
  // (rank 4) never wins.
  EXPECT_EQ(enc(t, "chair"), (Ids{kChairW}));
  // c h a i r s</w>: "c h", "ch a"; "i r" is no merge (only "i r</w>" is).
  EXPECT_EQ(enc(t, "chairs"), (Ids{kCha, id('i'), id('r'), idW('s')}));
  // With "a i" ranked first the same word splits differently: a i -> ai (512), c h -> ch (513).
  const ClipTokenizer other = make("#version: 0.2\na i\nc h\ni r</w>\nch a\ncha ir</w>\n");
  EXPECT_EQ(enc(other, "chair"), (Ids{513, 512, idW('r')}));
  // Only the first max_merges are used: with 1, only "c h".
  const ClipTokenizer one = make(kMerges, 1);
  EXPECT_EQ(one.vocabularySize(), 512 + 1 + 2);
  EXPECT_EQ(one.startOfText(), 513);
  EXPECT_EQ(enc(one, "chair"), (Ids{kCh, id('a'), id('i'), idW('r')}));
}

TEST(ClipTokenizer, PreTokenisation) {
  const ClipTokenizer t = make();
  EXPECT_EQ(enc(t, "Chair!"), (Ids{kChairW, idW('!')}));  // lowercased; '!' its own piece
  EXPECT_EQ(enc(t, "  chair \t\n chair "), (Ids{kChairW, kChairW}));
  // Contractions: "it's" -> it | 's ; "'sound" -> 's | ound (the pattern takes 's first).
  EXPECT_EQ(enc(t, "it's"), (Ids{id('i'), idW('t'), id('\''), idW('s')}));
  EXPECT_EQ(enc(t, "'sound"), (Ids{id('\''), idW('s'), id('o'), id('u'), id('n'), idW('d')}));
  EXPECT_EQ(enc(t, "we're"), (Ids{id('w'), idW('e'), id('\''), id('r'), idW('e')}));
  EXPECT_EQ(enc(t, "'x"), (Ids{idW('\''), idW('x')}));  // no contraction: ' is punctuation
  // Numbers are one digit per piece; punctuation runs are one piece.
  EXPECT_EQ(enc(t, "12"), (Ids{idW('1'), idW('2')}));
  EXPECT_EQ(enc(t, "a...b"), (Ids{idW('a'), id('.'), id('.'), idW('.'), idW('b')}));
  EXPECT_EQ(enc(t, "a2b"), (Ids{idW('a'), idW('2'), idW('b')}));
  // The special tokens written in the text are the special ids.
  EXPECT_EQ(enc(t, "a<|endoftext|>b"), (Ids{idW('a'), kEot, idW('b')}));
  EXPECT_EQ(enc(t, ""), Ids{});
  EXPECT_EQ(enc(t, " \t "), Ids{});
}

TEST(ClipTokenizer, MultiByteUtf8AndUnicodeClasses) {
  const ClipTokenizer t = make();
  EXPECT_EQ(enc(t, "\xC3\xA9"), (Ids{kEacuteW}));  // é = C3 A9, merged
  // É (C3 89) lowercases to é; é followed by a: C3 -> 106 + (195 - 174) = 127, A9 -> 94 + 8 = 102.
  EXPECT_EQ(enc(t,
                "\xC3\x89"
                "a"),
            (Ids{127, 102, idW('a')}));
  // Bytes outside bytes_to_unicode's printable set: 0x01 -> 189, DEL -> 221 (+256 with </w>).
  EXPECT_EQ(enc(t, "\x01"), (Ids{256 + 189}));
  EXPECT_EQ(enc(t, "\x7F"), (Ids{256 + 221}));
  // Soft hyphen U+00AD (C2 AD, a format character): C2 -> 126, AD (173) -> 255.
  EXPECT_EQ(enc(t, "\xC2\xAD"), (Ids{126, 256 + 255}));
  // Arabic-Indic digit three U+0663 (D9 A3) is \p{N}: one piece per digit. D9 -> 149, A3 -> 96.
  EXPECT_EQ(enc(t, "\xD9\xA3\xD9\xA3"), (Ids{149, 256 + 96, 149, 256 + 96}));
  // x² : U+00B2 (C2 B2) is \p{N} (No), split from the letter. B2 (178) -> 110.
  EXPECT_EQ(enc(t, "x\xC2\xB2"), (Ids{idW('x'), 126, 256 + 110}));
  // A no-break space U+00A0 separates like a space.
  EXPECT_EQ(enc(t,
                "chair\xC2\xA0"
                "chair"),
            (Ids{kChairW, kChairW}));
  // Invalid UTF-8 is refused.
  for (const std::string bad : {"\xFF", "a\xC3", "\xC0\xAF", "\xED\xA0\x80"}) {
    EXPECT_EQ(t.encode(bad).status().code(), ErrorCode::kInvalidArgument) << bad;
  }
}

TEST(ClipTokenizer, HtmlReferencesAreUnescapedTwice) {
  const ClipTokenizer t = make();
  EXPECT_EQ(enc(t, "&amp;"), (Ids{idW('&')}));
  EXPECT_EQ(enc(t, "&amp;amp;"), (Ids{idW('&')}));
  EXPECT_EQ(enc(t, "&#233;"), (Ids{kEacuteW}));
  EXPECT_EQ(enc(t, "&#xE9;"), (Ids{kEacuteW}));
  EXPECT_EQ(enc(t, "&zz;"), (Ids{idW('&'), id('z'), idW('z'), idW(';')}));  // unknown: kept
}

TEST(ClipTokenizer, TokenizeAddsStartEndPadsAndTruncates) {
  const ClipTokenizer t = make();
  std::vector<std::int64_t> out(8, -1);
  auto n = t.tokenize("chair", out);
  ASSERT_TRUE(n.hasValue());
  EXPECT_EQ(*n, 3);
  EXPECT_EQ(out, (std::vector<std::int64_t>{kSot, kChairW, kEot, 0, 0, 0, 0, 0}));
  n = t.tokenize("", out);
  EXPECT_EQ(*n, 2);
  EXPECT_EQ(out, (std::vector<std::int64_t>{kSot, kEot, 0, 0, 0, 0, 0, 0}));
  // 6 words + sot + eot = 8 fit exactly; 7 are truncated and end with eot.
  n = t.tokenize("chair chair chair chair chair chair", out);
  EXPECT_EQ(*n, 8);
  EXPECT_EQ(out, (std::vector<std::int64_t>{kSot, kChairW, kChairW, kChairW, kChairW, kChairW,
                                            kChairW, kEot}));
  n = t.tokenize("chair chair chair chair chair chair chairs", out);
  EXPECT_EQ(*n, 8);
  EXPECT_EQ(out, (std::vector<std::int64_t>{kSot, kChairW, kChairW, kChairW, kChairW, kChairW,
                                            kChairW, kEot}));
  std::vector<std::int64_t> tiny(1, -1);
  EXPECT_EQ(t.tokenize("chair", tiny).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(tiny[0], -1);
  EXPECT_EQ(t.tokenize("\xFF", out).status().code(), ErrorCode::kInvalidArgument);
}

TEST(ClipTokenizer, MalformedMergesAreRefusedNamingTheLine) {
  struct Case {
    std::string text;
    std::string expect;
  };
  const Case cases[] = {
      {"c h\ni r</w>\n", "line 1"},                   // no header
      {"#version: 0.2\nc h\nc h x\n", "line 3"},      // three fields
      {"#version: 0.2\nc h\n\ni r</w>\n", "line 3"},  // empty line inside
      {"#version: 0.2\nc h\nq zz\n", "line 3"},       // 'zz' is no symbol
  };
  for (const Case& c : cases) {
    auto t = ClipTokenizer::fromMergesText(c.text, 100, "bad.txt");
    ASSERT_FALSE(t.hasValue()) << c.text;
    EXPECT_EQ(t.status().code(), ErrorCode::kParse);
    EXPECT_NE(t.status().message().find("bad.txt " + c.expect), std::string::npos)
        << t.status().message();
  }
  // Trailing empty lines and CRLF are fine.
  auto crlf = ClipTokenizer::fromMergesText("#version: 0.2\r\nc h\r\n\r\n\n", 100, "crlf.txt");
  ASSERT_TRUE(crlf.hasValue()) << crlf.status().toString();
  EXPECT_EQ(crlf->mergeCount(), 1);
}

class ClipTokenizerFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("divnav_clip_tok_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ClipTokenizerFile, PlainAndGzipFilesAndClipSizes) {
  const std::string plain = (dir_ / "merges.txt").string();
  std::ofstream(plain) << kMerges;
  auto a = ClipTokenizer::loadMergesFile(plain);
  ASSERT_TRUE(a.hasValue()) << a.status().toString();
  EXPECT_EQ(*a->encode("chair"), (Ids{kChairW}));

  // A CLIP-sized file: 50000 merges of two byte symbols (all distinct); CLIP reads the first
  // 48894, giving its published vocabulary of 49408 with sot 49406 and eot 49407.
  std::string big = "#version: 0.2\n";
  const ClipTokenizer bytes = make("#version: 0.2\n");
  int written = 0;
  for (int x = 0; x < 256 && written < 50000; ++x) {
    for (int y = 0; y < 256 && written < 50000; ++y, ++written) {
      big += bytes.symbol(x) + " " + bytes.symbol(y) + "\n";
    }
  }
  const std::string gz = (dir_ / "merges.txt.gz").string();
  gzFile f = gzopen(gz.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(gzwrite(f, big.data(), static_cast<unsigned>(big.size())),
            static_cast<int>(big.size()));
  gzclose(f);
  auto b = ClipTokenizer::loadMergesFile(gz);
  ASSERT_TRUE(b.hasValue()) << b.status().toString();
  EXPECT_EQ(b->mergeCount(), 48894);
  EXPECT_EQ(b->vocabularySize(), 49408);
  EXPECT_EQ(b->startOfText(), 49406);
  EXPECT_EQ(b->endOfText(), 49407);
  // Merge 0 is "! !" (512): "!!!" -> "!!" then "!</w>".
  EXPECT_EQ(*b->encode("!!!"), (Ids{512, idW('!')}));

  EXPECT_EQ(ClipTokenizer::loadMergesFile((dir_ / "none.txt").string()).status().code(),
            ErrorCode::kIo);
}

}  // namespace
}  // namespace divnav::models
