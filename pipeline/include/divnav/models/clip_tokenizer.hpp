#pragma once
/// @file clip_tokenizer.hpp
/// CLIP's byte-pair-encoding tokenizer, implemented from its published algorithm (OpenAI CLIP,
/// simple_tokenizer.py), with the merges file the user supplies (bpe_simple_vocab_16e6.txt or
/// .txt.gz; docs/perception.md, "Tokenizer").
///
/// Text -> HTML character references unescaped twice -> whitespace runs collapsed, trimmed ->
/// lowercased -> split by CLIP's pattern
///   <|startoftext|>|<|endoftext|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+
/// -> each piece's UTF-8 bytes as byte symbols, `</w>` on the last -> merges applied by rank (file
/// order) -> ids. Vocabulary: the 256 byte symbols (in bytes_to_unicode order), the same with
/// `</w>`, one symbol per merge, then <|startoftext|> and <|endoftext|>.
///
/// Differences from the Python reference: ftfy.fix_text is not reimplemented (mojibake is not
/// repaired); html.unescape knows only numeric references and amp, lt, gt, quot, apos, nbsp;
/// \p{L} / \p{N} come from a table of Unicode 14.0 (Python 3.11's unicodedata), the `regex`
/// module may use a newer Unicode; lowercasing is glibc's C.UTF-8 towlower (equal to Python's
/// str.lower for every single code point except U+0130, special-cased here to "i" U+0307) and
/// does not apply Greek final-sigma; \s is Unicode White_Space.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::models {

class ClipTokenizer {
 public:
  /// Merges CLIP uses: the first 49152 - 256 - 2 after the header (vocabulary of 49408).
  static constexpr int kClipMerges = 49152 - 256 - 2;
  /// CLIP's context length.
  static constexpr int kClipContextLength = 77;

  /// Reads a merges file (gzip or plain text, told apart by its content): a first header line
  /// ("#version: 0.2"), then one merge "a b" per line; the first `max_merges` are used. kIo if
  /// unreadable, kParse naming the line if malformed (a line without exactly two symbols, a
  /// symbol that is not in the vocabulary, no header).
  static Expected<ClipTokenizer> loadMergesFile(const std::string& path,
                                                int max_merges = kClipMerges);
  /// The same from the file's text; `where` names it in errors.
  static Expected<ClipTokenizer> fromMergesText(std::string_view text, int max_merges,
                                                const std::string& where);

  /// BPE token ids of `text`, without start / end of text. kInvalidArgument if `text` is not
  /// valid UTF-8.
  Expected<std::vector<int>> encode(std::string_view text) const;

  /// CLIP's tokenize(): <|startoftext|>, the tokens, <|endoftext|>, zero padding to
  /// out.size() (the context length, >= 2). Too long: truncated to out.size() with the last
  /// token replaced by <|endoftext|> (clip.tokenize(truncate=True)). Returns the number of
  /// tokens before the padding. kInvalidArgument for bad UTF-8 or out.size() < 2 (out unchanged).
  Expected<int> tokenize(std::string_view text, std::span<std::int64_t> out) const;

  /// The symbol of token `id` as the vocabulary spells it (byte-to-unicode characters, `</w>`),
  /// empty if out of range. For tests and logs.
  std::string symbol(int id) const;
  /// The id of a vocabulary symbol (as the merges file spells it), -1 if none.
  int idOf(const std::string& symbol) const;

  int startOfText() const noexcept { return sot_; }
  int endOfText() const noexcept { return eot_; }
  int vocabularySize() const noexcept { return static_cast<int>(vocab_.size()); }
  int mergeCount() const noexcept { return merge_count_; }

 private:
  ClipTokenizer() = default;
  /// Appends the BPE ids of one pre-token (UTF-8 bytes) to `out`.
  void bpe(std::string_view piece, std::vector<int>& out) const;

  struct Merge {
    int rank = 0;
    int merged = 0;
  };
  std::vector<std::string> vocab_;                   ///< id -> symbol
  std::unordered_map<std::string, int> encoder_;     ///< symbol -> id (last wins, as in Python)
  std::unordered_map<std::uint64_t, Merge> merges_;  ///< (first id, second id) -> merge
  int sot_ = 0;
  int eot_ = 0;
  int merge_count_ = 0;
};

}  // namespace divnav::models
