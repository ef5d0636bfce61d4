#include "divnav/map/map_checkpoint.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

namespace divnav {
namespace {

constexpr char kMagic[8] = {'D', 'I', 'V', 'N', 'A', 'V', 'M', 'P'};
constexpr std::uint32_t kVersion = 2;  // 2 added CheckpointMeta; 1 is still read

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void putArray(const std::vector<T>& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class Reader {
 public:
  explicit Reader(const std::vector<std::uint8_t>& b) : b_(b) {}
  template <typename T>
  bool get(T& v) {
    if (pos_ + sizeof(T) > b_.size()) return false;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  template <typename T>
  bool getArray(std::vector<T>& v, std::size_t n) {
    if (pos_ + n * sizeof(T) > b_.size()) return false;
    v.resize(n);
    std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  std::size_t position() const { return pos_; }

 private:
  const std::vector<std::uint8_t>& b_;
  std::size_t pos_ = 0;
};

}  // namespace

Status saveMapCheckpoint(const BeliefMap& map, const std::string& path,
                         const CheckpointMeta& meta) {
  const auto& c = map.config();
  Writer w;
  for (char ch : kMagic) w.put(ch);
  w.put(kVersion);
  w.put(static_cast<std::int32_t>(c.grid.size_x));
  w.put(static_cast<std::int32_t>(c.grid.size_y));
  w.put(c.grid.cell_size_m);
  w.put(static_cast<std::int32_t>(c.feature_dim));
  w.put(static_cast<std::int32_t>(c.tile_size_cells));
  w.put(static_cast<std::uint8_t>(c.storage == FeatureStorage::kFloat16 ? 1 : 0));
  w.put(map.generation());
  w.put(meta.last_source_seq);
  w.put(meta.map_epoch);
  w.put(meta.query_id);
  w.put(static_cast<std::uint32_t>(map.allocatedTiles().size()));
  for (int index : map.allocatedTiles()) {
    const MapTile& t = *map.tileByIndex(index);
    w.put(static_cast<std::int32_t>(t.tile_x));
    w.put(static_cast<std::int32_t>(t.tile_y));
    w.putArray(t.precision);
    w.putArray(t.checked_precision);
    w.putArray(t.obstacle);
    if (c.storage == FeatureStorage::kFloat16) {
      w.putArray(t.features_f16);
    } else {
      w.putArray(t.features_f32);
    }
  }
  w.put(fnv1a(w.bytes().data(), w.bytes().size()));

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      return {ErrorCode::kIo, "cannot open " + tmp + " for writing (does the folder exist?)"};
    out.write(reinterpret_cast<const char*>(w.bytes().data()),
              static_cast<std::streamsize>(w.bytes().size()));
    out.flush();
    if (!out) return {ErrorCode::kIo, "writing " + tmp + " failed (disk full?)"};
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return {ErrorCode::kIo, "cannot rename " + tmp + " to " + path};
  }
  return Status::ok();
}

Status loadMapCheckpoint(const std::string& path, BeliefMap& map, CheckpointMeta* meta) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {ErrorCode::kIo, "cannot open checkpoint " + path};
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof(kMagic) + 8 || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return {ErrorCode::kParse, path + " is not a divnav map checkpoint"};
  }
  std::uint64_t stored_hash;
  std::memcpy(&stored_hash, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a(bytes.data(), bytes.size() - 8) != stored_hash) {
    return {ErrorCode::kParse, path + " is corrupt (checksum mismatch): delete it to start empty"};
  }
  Reader r(bytes);
  char magic[8];
  for (char& ch : magic) r.get(ch);
  std::uint32_t version = 0;
  std::int32_t sx = 0, sy = 0, dim = 0, tile = 0;
  double cell = 0;
  std::uint8_t storage = 0;
  std::uint64_t generation = 0;
  std::uint32_t count = 0;
  if (!r.get(version) || version < 1 || version > kVersion) {
    return {ErrorCode::kParse,
            path + ": unsupported checkpoint version " + std::to_string(version)};
  }
  r.get(sx), r.get(sy), r.get(cell), r.get(dim), r.get(tile), r.get(storage), r.get(generation);
  CheckpointMeta stored_meta;
  if (version >= 2) {
    r.get(stored_meta.last_source_seq), r.get(stored_meta.map_epoch), r.get(stored_meta.query_id);
  }
  if (!r.get(count)) return {ErrorCode::kParse, path + ": truncated header"};
  const auto& c = map.config();
  if (sx != c.grid.size_x || sy != c.grid.size_y || cell != c.grid.cell_size_m ||
      dim != c.feature_dim || tile != c.tile_size_cells ||
      storage != (c.storage == FeatureStorage::kFloat16 ? 1 : 0)) {
    return {ErrorCode::kSizeMismatch, path + " was written for a different map configuration (" +
                                          std::to_string(sx) + "x" + std::to_string(sy) + " @ " +
                                          std::to_string(cell) + " m, f=" + std::to_string(dim) +
                                          "); use the same config or delete the checkpoint"};
  }
  const std::size_t n = static_cast<std::size_t>(tile) * tile;
  std::vector<MapTile> tiles(count);
  for (MapTile& t : tiles) {
    std::int32_t tx = 0, ty = 0;
    bool ok = r.get(tx) && r.get(ty) && r.getArray(t.precision, n) &&
              r.getArray(t.checked_precision, n) && r.getArray(t.obstacle, n);
    ok =
        ok && (storage ? r.getArray(t.features_f16, n * dim) : r.getArray(t.features_f32, n * dim));
    if (!ok) return {ErrorCode::kParse, path + ": truncated tile data"};
    t.tile_x = tx;
    t.tile_y = ty;
    if (tx < 0 || ty < 0 || tx >= map.tilesX() || ty >= map.tilesY()) {
      return {ErrorCode::kParse, path + ": tile coordinates outside the map"};
    }
  }
  if (r.position() != bytes.size() - 8) return {ErrorCode::kParse, path + ": trailing bytes"};
  // Everything parsed: now build the new map and swap it in (the old one is untouched until here).
  auto fresh = BeliefMap::create(c);
  if (!fresh) return fresh.status();
  for (const MapTile& t : tiles) {
    if (Status s = fresh->putTile(t); !s) return s;
  }
  fresh->restoreGeneration(generation);
  map = std::move(*fresh);
  if (meta != nullptr) *meta = stored_meta;
  return Status::ok();
}

}  // namespace divnav
