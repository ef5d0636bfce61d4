#pragma once
/// @file serialized.hpp
/// The CDR bytes of a sample, and a sample from CDR bytes, without a network: what a writer of the
/// topic puts on the wire and what a reader of the topic accepts. Used to check the ROS 2 wire
/// types against other implementations (test/integration/ros2) and to store samples as MCAP `cdr`.
///
/// Bytes are the serialized payload INCLUDING the 4-byte encapsulation header, exactly as in an
/// RTPS DATA submessage and in MCAP's `cdr` message encoding: header {0x00, 0x01} = CDR_LE (XCDR1,
/// little endian), then 2 option bytes whose low 2 bits count the padding Cyclone appends to make
/// the size a multiple of 4.
///
/// How it works (Cyclone 0.10.2): Cyclone 0.11 has dds_get_entity_sertype() to reach a topic's
/// sertype and run its serdata functions; 0.10.2 exports no way to get from a topic handle to its
/// sertype. So these functions take the topic's descriptor as well and run the same CDR stream
/// code that the topic's default serdata runs (ddsi_cdrstream.h: dds_stream_write_sample for
/// from_sample, dds_stream_normalize for from_ser, dds_stream_read_sample for to_sample) on the
/// descriptor's serializer ops. The topic gives the data representation (XCDR1 or XCDR2, its
/// DATA_REPRESENTATION QoS, as its writers use) and is checked to have the descriptor's type name.
/// test/integration/ros2 checks that the bytes equal what Cyclone's own serdata gives for a sample
/// written to a local reader.
///
/// Validation on deserialisation: like a Cyclone reader (dds_stream_normalize), the whole buffer is
/// checked against the type before anything is read into the sample: every length, string and
/// sequence must fit in the buffer, strings must be NUL-terminated, booleans 0 or 1, bounded
/// strings and sequences within their bounds, enums within their range. A buffer that fails any
/// check is refused as a whole (kInvalidArgument) and the sample is left unchanged: nothing is
/// read partially, nothing is guessed. Big-endian CDR is accepted and byte-swapped. Bytes after the
/// last field (trailing bytes, padding) are ignored, as CDR allows and Cyclone does.

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dds/topic.hpp"

namespace divnav::dds {

/// The wire bytes of `sample`, a sample of `type`, as a writer of `topic` sends it.
/// `topic` must be a topic whose type name is type.m_typename (else kInvalidArgument).
/// kInvalidArgument also if the sample cannot be serialised (a bounded string or sequence over its
/// bound, an enum value out of range). Thread safe; allocates.
Expected<std::vector<std::uint8_t>> serializeSample(dds_entity_t topic,
                                                    const dds_topic_descriptor_t& type,
                                                    const void* sample);

/// Reads wire bytes `data[0, size)` (with the encapsulation header) of `type` into `sample`.
/// `sample` must be zero-initialised or hold a sample of `type` from an earlier call: its strings
/// and sequences are reallocated as needed (as dds_take does with caller-owned samples). The
/// caller frees it with dds_sample_free(sample, &type, DDS_FREE_CONTENTS) (or the Sample<T>
/// wrapper). kInvalidArgument for a truncated or malformed buffer (see the file comment), an
/// encapsulation that does not fit the type (e.g. XCDR2 delimited for a @final type), or a topic
/// of another type name; then `sample` is unchanged. Thread safe (one sample per call).
Status deserializeSample(dds_entity_t topic, const dds_topic_descriptor_t& type,
                         const std::uint8_t* data, std::size_t size, void* sample);

/// serializeSample for a typed topic (the descriptor comes from TopicTraits<T>).
template <typename T>
Expected<std::vector<std::uint8_t>> serializeSample(const Topic<T>& topic, const T& sample) {
  return serializeSample(topic.handle(), *TopicTraits<T>::descriptor(), &sample);
}

/// deserializeSample for a typed topic (the descriptor comes from TopicTraits<T>).
template <typename T>
Status deserializeSample(const Topic<T>& topic, const std::uint8_t* data, std::size_t size,
                         T& sample) {
  return deserializeSample(topic.handle(), *TopicTraits<T>::descriptor(), data, size, &sample);
}

}  // namespace divnav::dds
