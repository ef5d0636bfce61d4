// The MCAP writer and reader (pipeline/mcap): what is written is read back exactly, with every
// compression and across chunks; the summary's statistics match; a cut, corrupted or foreign
// file is refused with an error, never a crash. (Interop with Foxglove's implementation:
// test/integration/mcap.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/mcap/mcap_writer.hpp"

namespace divnav::mcap {
namespace {

namespace fs = std::filesystem;

fs::path tempFile(const std::string& name) {
  return fs::temp_directory_path() / ("divnav_mcap_" + std::to_string(getpid()) + "_" + name);
}

std::vector<std::uint8_t> payload(int i, std::size_t size) {
  std::vector<std::uint8_t> v(size);
  std::mt19937 rng(static_cast<unsigned>(i));
  for (auto& b : v) b = static_cast<std::uint8_t>(rng() & 0xff);
  return v;
}

struct Written {
  std::uint16_t channel;
  std::uint32_t seq;
  std::uint64_t log, pub;
  std::vector<std::uint8_t> data;
};

/// Writes `n` messages alternating on two channels, sizes 0 .. 70 kB.
std::vector<Written> writeFile(const fs::path& path, Compression c, std::size_t chunk_size, int n) {
  WriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  o.profile = "x-test";
  auto w = Writer::open(path.string(), o);
  EXPECT_TRUE(w) << w.status().toString();
  auto s1 = (*w)->addSchema("divnav::msg::A", "omgidl", {'s', 't', 'r', 'u', 'c', 't'});
  auto s1again = (*w)->addSchema("divnav::msg::A", "omgidl", {'s', 't', 'r', 'u', 'c', 't'});
  EXPECT_EQ(*s1, *s1again);  // the same schema twice: one id
  auto c0 = (*w)->addChannel(*s1, "divnav/a", "cdr", {{"k", "v"}});
  auto c1 = (*w)->addChannel(*s1, "divnav/b", "cdr");
  EXPECT_TRUE(c0 && c1);
  std::vector<Written> out;
  for (int i = 0; i < n; ++i) {
    Written m{static_cast<std::uint16_t>(i % 2 ? *c1 : *c0), static_cast<std::uint32_t>(i),
              1'000'000'000ull + static_cast<std::uint64_t>(i) * 1000,
              999'000'000ull + static_cast<std::uint64_t>(i), payload(i, (i * 7919) % 70000)};
    EXPECT_TRUE((*w)->write(m.channel, m.seq, m.log, m.pub, m.data.data(), m.data.size()));
    out.push_back(std::move(m));
  }
  EXPECT_TRUE((*w)->close());
  return out;
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, ReadsBackEveryMessageExactlyAcrossChunks) {
  const fs::path path = tempFile(std::string("rt_") + compressionName(GetParam()) + ".mcap");
  const auto written = writeFile(path, GetParam(), 64 * 1024, 60);
  auto r = Reader::open(path.string());
  ASSERT_TRUE(r) << r.status().toString();
  EXPECT_EQ((*r)->profile(), "x-test");
  MessageView m;
  std::size_t i = 0;
  for (;;) {
    auto got = (*r)->next(m);
    ASSERT_TRUE(got) << got.status().toString();
    if (!*got) break;
    ASSERT_LT(i, written.size());
    EXPECT_EQ(m.channel_id, written[i].channel);
    EXPECT_EQ(m.sequence, written[i].seq);
    EXPECT_EQ(m.log_time, written[i].log);
    EXPECT_EQ(m.publish_time, written[i].pub);
    ASSERT_EQ(m.size, written[i].data.size()) << i;
    EXPECT_TRUE(m.size == 0 || std::equal(m.data, m.data + m.size, written[i].data.begin())) << i;
    ++i;
  }
  EXPECT_EQ(i, written.size());
  ASSERT_EQ((*r)->channels().size(), 2u);
  EXPECT_EQ((*r)->channels().at(0).topic, "divnav/a");
  EXPECT_EQ((*r)->channels().at(0).metadata.at("k"), "v");
  EXPECT_EQ((*r)->schemas().at(1).encoding, "omgidl");
  ASSERT_TRUE((*r)->statistics().has_value());
  const Statistics& st = *(*r)->statistics();
  EXPECT_EQ(st.message_count, 60u);
  EXPECT_GT(st.chunk_count, 10u);  // 64 kB chunks, ~2 MB of messages
  EXPECT_EQ(st.channel_message_counts.at(0), 30u);
  EXPECT_EQ(st.message_start_time, written.front().log);
  EXPECT_EQ(st.message_end_time, written.back().log);
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& p) {
                           return std::string(
                               p.param == Compression::kNone ? "none" : compressionName(p.param));
                         });

std::vector<char> readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void writeAll(const fs::path& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// Reads to the end; the error if there is one, else "".
std::string readToEnd(const fs::path& p, std::size_t* messages = nullptr) {
  auto r = Reader::open(p.string());
  if (!r) return r.status().toString();
  MessageView m;
  std::size_t n = 0;
  for (;;) {
    auto got = (*r)->next(m);
    if (!got) {
      if (messages) *messages = n;
      return got.status().toString();
    }
    if (!*got) break;
    ++n;
  }
  if (messages) *messages = n;
  return "";
}

TEST(McapReader, AFileCutAnywhereIsReadUpToTheCutAndThenRefused) {
  const fs::path path = tempFile("cut.mcap");
  writeFile(path, Compression::kZstd, 16 * 1024, 30);
  const std::vector<char> whole = readAll(path);
  const fs::path cut = tempFile("cut_part.mcap");
  std::size_t last = 0;
  for (std::size_t at = 0; at + 1 < whole.size();
       at += std::max<std::size_t>(1, whole.size() / 97)) {
    writeAll(cut, std::vector<char>(whole.begin(), whole.begin() + static_cast<long>(at)));
    std::size_t n = 0;
    const std::string err = readToEnd(cut, &n);
    EXPECT_FALSE(err.empty()) << "cut at " << at << " of " << whole.size() << " was accepted";
    EXPECT_GE(n, last);  // a longer prefix never yields fewer messages
    last = n;
  }
  EXPECT_GT(last, 0u);
  fs::remove(cut);
  fs::remove(path);
}

TEST(McapReader, ACorruptChunkIsRefusedByItsCrc) {
  const fs::path path = tempFile("crc.mcap");
  writeFile(path, Compression::kNone, 1 << 20, 4);
  std::vector<char> b = readAll(path);
  // Flip a byte in the middle of the one (uncompressed) chunk's message data.
  b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 0x5a);
  writeAll(path, b);
  const std::string err = readToEnd(path);
  EXPECT_NE(err.find("CRC"), std::string::npos) << err;
  fs::remove(path);
}

TEST(McapReader, AFileThatIsNotMcapIsRefused) {
  const fs::path path = tempFile("foreign.mcap");
  writeAll(path, {'n', 'o', 't', ' ', 'm', 'c', 'a', 'p', ' ', 'a', 't', ' ', 'a', 'l', 'l'});
  EXPECT_NE(readToEnd(path).find("magic"), std::string::npos);
  writeAll(path, {});
  EXPECT_FALSE(readToEnd(path).empty());
  EXPECT_FALSE(readToEnd(tempFile("missing.mcap")).empty());
  fs::remove(path);
}

TEST(McapReader, RandomBytesAfterTheMagicNeverCrashIt) {
  std::mt19937 rng(7);
  const fs::path path = tempFile("fuzz.mcap");
  for (int round = 0; round < 200; ++round) {
    std::vector<char> b(kMagic, kMagic + sizeof kMagic);
    const std::size_t n = rng() % 400;
    for (std::size_t i = 0; i < n; ++i) b.push_back(static_cast<char>(rng() & 0xff));
    writeAll(path, b);
    (void)readToEnd(path);  // an error or a few messages; never a crash (ASan suite)
  }
  fs::remove(path);
}

TEST(McapWriter, RefusesAMessageOnAnUnknownChannelAndAChannelOnAnUnknownSchema) {
  const fs::path path = tempFile("unknown.mcap");
  auto w = Writer::open(path.string(), {});
  ASSERT_TRUE(w);
  EXPECT_FALSE((*w)->addChannel(7, "t", "cdr"));
  const std::uint8_t b = 1;
  EXPECT_FALSE((*w)->write(3, 0, 0, 0, &b, 1));
  EXPECT_TRUE((*w)->close());
  EXPECT_EQ(readToEnd(path), "");  // an empty file with its summary is valid
  fs::remove(path);
}

}  // namespace
}  // namespace divnav::mcap
