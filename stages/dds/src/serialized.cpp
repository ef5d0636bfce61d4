#include "divnav/dds/serialized.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>

#include <bit>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "divnav/dds/dds_status.hpp"

namespace divnav::dds {
namespace {

constexpr std::size_t kHeaderBytes = 4;

/// What Cyclone 0.10.2's ddsi_sertype_default_init keeps of a descriptor, for the CDR stream
/// functions. They read only `type` (size, align, flags, keys, ops) and opt_size_xcdr1/2 of the
/// sertype, so the rest (name, serdata ops, pool) stays zero: this sertype is never registered
/// with a domain and never makes a serdata.
class StreamType {
 public:
  explicit StreamType(const dds_topic_descriptor_t& desc) {
    st_.type.size = desc.m_size;
    st_.type.align = desc.m_align;
    st_.type.flagset = desc.m_flagset;
    keys_.resize(desc.m_nkeys);
    for (std::uint32_t i = 0; i < desc.m_nkeys; ++i) {
      keys_[i].ops_offs = desc.m_keys[i].m_offset;
      keys_[i].idx = desc.m_keys[i].m_idx;
    }
    st_.type.keys.nkeys = desc.m_nkeys;
    st_.type.keys.keys = keys_.empty() ? nullptr : keys_.data();
    st_.type.ops.nops = dds_stream_countops(desc.m_ops, desc.m_nkeys, desc.m_keys);
    // The stream functions only read the ops; the sertype's field is not const.
    st_.type.ops.ops = const_cast<std::uint32_t*>(desc.m_ops);
    // As Cyclone does: whether the C layout equals the CDR layout (then a memcpy does).
    st_.opt_size_xcdr1 = dds_stream_check_optimize(&st_.type, CDR_ENC_VERSION_1);
    st_.opt_size_xcdr2 = dds_stream_check_optimize(&st_.type, CDR_ENC_VERSION_2);
  }
  StreamType(const StreamType&) = delete;
  StreamType& operator=(const StreamType&) = delete;

  const ddsi_sertype_default* get() const noexcept { return &st_; }

 private:
  ddsi_sertype_default st_{};
  std::vector<ddsi_sertype_default_desc_key_t> keys_;
};

/// The CDR encoding format (CDR_ENC_FORMAT_*) of the top-level type, as Cyclone picks the
/// encapsulation identifier of a topic from it.
Expected<std::uint32_t> encodingFormat(const dds_topic_descriptor_t& desc) {
  ddsi_sertype_extensibility ext{};
  if (!dds_stream_extensibility(desc.m_ops, &ext)) {
    return Status(ErrorCode::kInvalidArgument, std::string("type '") + desc.m_typename +
                                                   "': serializer ops have no top-level type");
  }
  return static_cast<std::uint32_t>(ddsi_sertype_extensibility_enc_format(ext));
}

/// Checks that `topic` is a topic of `desc`'s type and returns the XCDR version its writers use
/// (the first entry of its DATA_REPRESENTATION QoS, which dds_create_topic always sets).
Expected<std::uint32_t> topicXcdrVersion(dds_entity_t topic, const dds_topic_descriptor_t& desc) {
  if (desc.m_typename == nullptr || desc.m_ops == nullptr) {
    return Status(ErrorCode::kInvalidArgument, "topic descriptor without type name or ops");
  }
  // One byte more than the expected name: a longer name is cut and then differs.
  std::vector<char> name(std::strlen(desc.m_typename) + 2, '\0');
  if (const dds_return_t rc = dds_get_type_name(topic, name.data(), name.size()); rc < 0) {
    return statusFromDds(rc, "dds_get_type_name(topic)");
  }
  if (std::strcmp(name.data(), desc.m_typename) != 0) {
    return Status(ErrorCode::kInvalidArgument, std::string("topic has type '") + name.data() +
                                                   "', the descriptor is of '" + desc.m_typename +
                                                   "'");
  }
  std::unique_ptr<dds_qos_t, decltype(&dds_delete_qos)> qos(dds_create_qos(), &dds_delete_qos);
  if (const dds_return_t rc = dds_get_qos(topic, qos.get()); rc < 0) {
    return statusFromDds(rc, "dds_get_qos(topic)");
  }
  std::uint32_t n = 0;
  dds_data_representation_id_t* ids = nullptr;
  std::uint32_t version = CDR_ENC_VERSION_1;
  if (dds_qget_data_representation(qos.get(), &n, &ids) && n > 0 && ids != nullptr) {
    version = ids[0] == DDS_DATA_REPRESENTATION_XCDR2 ? CDR_ENC_VERSION_2 : CDR_ENC_VERSION_1;
  }
  dds_free(ids);
  // A type that needs XCDR2 (appendable, mutable, optional members) is never written as XCDR1.
  if (dds_stream_minimum_xcdr_version(desc.m_ops) == CDR_ENC_VERSION_2) version = CDR_ENC_VERSION_2;
  return version;
}

/// XCDR version and encoding format of an encapsulation identifier, given as its two bytes on the
/// wire (big endian, XTypes 1.3 sec. 7.6.3.1.2). Only the ones Cyclone's default serdata accepts
/// (is_valid_xcdr_id in ddsi_serdata_default.c): PL_CDR version 1 is for discovery data only.
struct Encapsulation {
  std::uint32_t xcdr_version = 0;
  std::uint32_t format = 0;
  bool little_endian = false;
};
bool parseEncapsulation(std::uint8_t hi, std::uint8_t lo, Encapsulation& out) {
  if (hi != 0) return false;
  out.little_endian = (lo & 1u) != 0;
  switch (lo & ~1u) {
    case 0x00:
      out = {CDR_ENC_VERSION_1, CDR_ENC_FORMAT_PLAIN, out.little_endian};
      return true;
    case 0x06:
      out = {CDR_ENC_VERSION_2, CDR_ENC_FORMAT_PLAIN, out.little_endian};
      return true;
    case 0x08:
      out = {CDR_ENC_VERSION_2, CDR_ENC_FORMAT_DELIMITED, out.little_endian};
      return true;
    case 0x0a:
      out = {CDR_ENC_VERSION_2, CDR_ENC_FORMAT_PL, out.little_endian};
      return true;
    default:
      return false;
  }
}

Status invalid(const dds_topic_descriptor_t& desc, const std::string& what) {
  return Status(ErrorCode::kInvalidArgument,
                std::string("CDR of '") + desc.m_typename + "': " + what);
}

}  // namespace

Expected<std::vector<std::uint8_t>> serializeSample(dds_entity_t topic,
                                                    const dds_topic_descriptor_t& type,
                                                    const void* sample) {
  if (sample == nullptr) return Status(ErrorCode::kInvalidArgument, "serializeSample: null sample");
  auto version = topicXcdrVersion(topic, type);
  if (!version) return version.status();
  auto format = encodingFormat(type);
  if (!format) return format.status();
  const StreamType st(type);

  // As serdata_default_from_sample: the payload from offset 0 (CDR alignment is relative to the
  // byte after the encapsulation header), padded to a multiple of 4 with the count in `options`.
  dds_ostream_t os;
  dds_ostream_init(&os, 0, *version);
  if (!dds_stream_write_sample(&os, sample, st.get())) {
    dds_ostream_fini(&os);
    return invalid(type,
                   "the sample cannot be serialised (a bound exceeded or an enum value out "
                   "of range)");
  }
  const std::size_t payload = os.m_index;
  const std::size_t pad = (4 - payload % 4) % 4;
  std::vector<std::uint8_t> out(kHeaderBytes + payload + pad, 0);
  // The identifier as Cyclone stores it in the serdata (native byte order in memory, so the bytes
  // are the big-endian wire form), options big endian.
  const std::uint16_t identifier =
      ddsi_sertype_get_native_enc_identifier(*version, static_cast<std::uint32_t>(*format));
  std::memcpy(out.data(), &identifier, sizeof identifier);
  out[2] = 0;
  out[3] = static_cast<std::uint8_t>(pad);
  if (payload > 0) std::memcpy(out.data() + kHeaderBytes, os.m_buffer, payload);
  dds_ostream_fini(&os);
  return out;
}

Status deserializeSample(dds_entity_t topic, const dds_topic_descriptor_t& type,
                         const std::uint8_t* data, std::size_t size, void* sample) {
  if (sample == nullptr)
    return Status(ErrorCode::kInvalidArgument, "deserializeSample: null sample");
  auto version = topicXcdrVersion(topic, type);
  if (!version) return version.status();
  auto format = encodingFormat(type);
  if (!format) return format.status();
  if (data == nullptr || size < kHeaderBytes) {
    return invalid(type,
                   std::to_string(size) + " bytes: shorter than the 4-byte encapsulation header");
  }
  if (size - kHeaderBytes > std::numeric_limits<std::uint32_t>::max() / 2) {
    return invalid(type, std::to_string(size) + " bytes: larger than CDR allows");
  }
  Encapsulation enc;
  if (!parseEncapsulation(data[0], data[1], enc)) {
    return invalid(type, "unknown encapsulation identifier " + std::to_string(data[0]) + "," +
                             std::to_string(data[1]));
  }
  if (enc.format != *format) {
    return invalid(type, "encapsulation (XCDR" + std::to_string(enc.xcdr_version) + ", format " +
                             std::to_string(enc.format) + ") does not match the type (format " +
                             std::to_string(*format) + ")");
  }
  // Cyclone 0.10.2 (serdata_default_from_ser_iov_common) takes bit 1 of the options as padding.
  const std::size_t pad = data[3] & 2u;
  const std::size_t payload = size - kHeaderBytes;
  if (payload < pad) return invalid(type, "padding larger than the payload");

  // dds_stream_normalize byte-swaps in place and the reader expects the CDR's alignment to be the
  // buffer's: copy into an 8-byte aligned buffer of our own.
  std::unique_ptr<std::uint64_t[]> buffer(new std::uint64_t[payload / 8 + 1]);
  if (payload > 0) std::memcpy(buffer.get(), data + kHeaderBytes, payload);
  const bool bswap = enc.little_endian != (std::endian::native == std::endian::little);
  const StreamType st(type);
  std::uint32_t actual = 0;
  if (!dds_stream_normalize(buffer.get(), static_cast<std::uint32_t>(payload - pad), bswap,
                            enc.xcdr_version, st.get(), false, &actual)) {
    return invalid(type, std::to_string(size) +
                             " bytes are not a valid sample (truncated, a length past the end, "
                             "an unterminated string or an invalid value: dds_stream_normalize)");
  }
  dds_istream_t is;
  dds_istream_init(&is, actual, buffer.get(), enc.xcdr_version);
  dds_stream_read_sample(&is, sample, st.get());
  dds_istream_fini(&is);
  return Status::ok();
}

}  // namespace divnav::dds
