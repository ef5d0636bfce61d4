// DDS samples of every topic type, as a remote writer could send them, through what a reader does
// with them: Cyclone's CDR check (dds_stream_normalize_data: bounds, lengths, string terminators),
// Cyclone's deserialiser (dds_stream_read), then the bridge codec's decode() and its validation.
// Input: byte 0 picks the topic type (dds_sample_codec.hpp), bit 0 of byte 1 marks big-endian
// CDR, then samples, each a 2-byte little-endian length and that many bytes of CDR (no
// encapsulation header). All samples go to one codec object, so chunk reassembly is fuzzed too.
#include <cstdint>
#include <cstring>
#include <vector>

#include "dds/ddsi/ddsi_cdrstream.h"
#include "dds_sample_codec.hpp"
#include "fuzz_support.hpp"

namespace {

struct DecodeAll {
  const std::uint8_t* data;
  std::size_t size;
  bool big_endian;

  template <typename Codec>
  void operator()(const dds_topic_descriptor_t& desc, const char* /*name*/) const {
    Codec codec;
    typename Codec::Msg out{};
    std::size_t pos = 0;
    std::vector<std::uint64_t> buf;  // 8-byte aligned, as Cyclone's receive buffers are
    while (pos + 2 <= size) {
      std::size_t len = static_cast<std::size_t>(data[pos]) | (std::size_t{data[pos + 1]} << 8);
      pos += 2;
      if (len > size - pos) len = size - pos;
      buf.assign(len / 8 + 1, 0);
      std::memcpy(buf.data(), data + pos, len);
      pos += len;
      char* cdr = reinterpret_cast<char*>(buf.data());
      std::uint32_t actual = 0;
      const bool bswap = big_endian == (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
      if (dds_stream_normalize_data(cdr, &actual, static_cast<std::uint32_t>(len), bswap,
                                    divnav::fuzz::kXcdr1, desc.m_ops) == nullptr) {
        continue;  // Cyclone drops it: the codec never sees it
      }
      typename Codec::Idl sample{};
      dds_istream_t is;
      dds_istream_init(&is, actual, cdr, divnav::fuzz::kXcdr1);
      (void)dds_stream_read(&is, reinterpret_cast<char*>(&sample), desc.m_ops);
      (void)codec.decode(sample, out);
      dds_stream_free_sample(&sample, desc.m_ops);
      dds_istream_fini(&is);
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  if (size < 2) return 0;
  divnav::fuzz::withTopicType(data[0], DecodeAll{data + 2, size - 2, (data[1] & 1) != 0});
  return 0;
}
