#include "divnav/map/map_checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "divnav/core/fnv1a.hpp"

namespace divnav {
namespace {

constexpr char kIndexMagic[8] = {'D', 'I', 'V', 'N', 'A', 'V', 'C', 'K'};
constexpr char kTileMagic[8] = {'D', 'I', 'V', 'N', 'A', 'V', 'T', 'L'};
constexpr std::uint32_t kIndexVersion = 4;
constexpr std::uint32_t kOldestIndexVersion = 3;  ///< Without last_source_stamp_ns.
constexpr std::uint32_t kTileVersion = 1;

/// Appends to a byte buffer whose capacity was reserved (no allocation when it suffices).
class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& b) : b_(b) { b_.clear(); }
  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b_.insert(b_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void putArray(const std::vector<T>& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(v.data());
    b_.insert(b_.end(), p, p + v.size() * sizeof(T));
  }
  void seal() { put(fnv1a64(b_.data(), b_.size())); }

 private:
  std::vector<std::uint8_t>& b_;
};

class In {
 public:
  explicit In(const std::vector<std::uint8_t>& b) : b_(b) {}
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

std::uint8_t storageCode(const BeliefMapConfig& c) {
  return c.storage == FeatureStorage::kFloat16 ? 1 : 0;
}

/// Reads a whole file and checks its magic and trailing hash.
Status readChecked(const std::string& path, const char (&magic)[8],
                   std::vector<std::uint8_t>& bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {ErrorCode::kIo, "cannot open checkpoint file " + path};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size < 0) {
    ::close(fd);
    return {ErrorCode::kIo, "cannot read checkpoint file " + path};
  }
  bytes.resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  bytes.resize(done);
  if (bytes.size() < sizeof(magic) + 8 || std::memcmp(bytes.data(), magic, sizeof(magic)) != 0) {
    return {ErrorCode::kParse, path + " is not a divnav checkpoint file"};
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a64(bytes.data(), bytes.size() - 8) != stored) {
    return {ErrorCode::kParse,
            path + " is corrupt (checksum mismatch): delete the checkpoint folder to start empty"};
  }
  return Status::ok();
}

struct IndexEntry {
  std::int32_t tile_x = 0, tile_y = 0;
  std::uint64_t batch = 0;
};

struct Index {
  std::uint64_t generation = 0;
  CheckpointMeta meta;
  std::vector<IndexEntry> entries;
};

/// Parses DIR/index against `c` (kSizeMismatch for another configuration).
Status readIndex(const std::string& dir, const BeliefMapConfig& c, Index& out) {
  const std::string path = dir + "/index";
  std::vector<std::uint8_t> bytes;
  if (Status s = readChecked(path, kIndexMagic, bytes); !s) return s;
  In r(bytes);
  char magic[8];
  for (char& ch : magic) r.get(ch);
  std::uint32_t version = 0;
  std::int32_t sx = 0, sy = 0, dim = 0, tile = 0;
  double cell = 0;
  std::uint8_t storage = 0;
  std::uint32_t count = 0;
  if (!r.get(version) || version < kOldestIndexVersion || version > kIndexVersion) {
    return {ErrorCode::kParse,
            path + ": unsupported checkpoint version " + std::to_string(version)};
  }
  const bool ok = r.get(sx) && r.get(sy) && r.get(cell) && r.get(dim) && r.get(tile) &&
                  r.get(storage) && r.get(out.generation) && r.get(out.meta.last_source_seq) &&
                  r.get(out.meta.map_epoch) && r.get(out.meta.query_id) &&
                  r.get(out.meta.batch_id) &&
                  (version < 4 || r.get(out.meta.last_source_stamp_ns)) && r.get(count);
  if (!ok) return {ErrorCode::kParse, path + ": truncated header"};
  if (sx != c.grid.size_x || sy != c.grid.size_y || cell != c.grid.cell_size_m ||
      dim != c.feature_dim || tile != c.tile_size_cells || storage != storageCode(c)) {
    return {ErrorCode::kSizeMismatch, path + " was written for a different map configuration (" +
                                          std::to_string(sx) + "x" + std::to_string(sy) + " @ " +
                                          std::to_string(cell) + " m, f=" + std::to_string(dim) +
                                          "); use the same config or delete the folder"};
  }
  const int tiles_x = c.tilesX();
  const int tiles_y = c.tilesY();
  if (count > static_cast<std::uint32_t>(tiles_x * tiles_y)) {
    return {ErrorCode::kParse, path + ": more tiles than the map has"};
  }
  out.entries.resize(count);
  for (IndexEntry& e : out.entries) {
    if (!r.get(e.tile_x) || !r.get(e.tile_y) || !r.get(e.batch)) {
      return {ErrorCode::kParse, path + ": truncated tile list"};
    }
    if (e.tile_x < 0 || e.tile_y < 0 || e.tile_x >= tiles_x || e.tile_y >= tiles_y) {
      return {ErrorCode::kParse, path + ": tile coordinates outside the map"};
    }
  }
  if (r.position() != bytes.size() - 8) return {ErrorCode::kParse, path + ": trailing bytes"};
  return Status::ok();
}

Status ioError(const char* what, const char* path) {
  return {ErrorCode::kIo, std::string(what) + " " + path + ": " + std::strerror(errno) +
                              " (disk full or folder not writable?)"};
}

}  // namespace

Expected<CheckpointStore> CheckpointStore::open(const std::string& dir,
                                                const BeliefMapConfig& config) {
  if (dir.empty()) return Status(ErrorCode::kInvalidArgument, "checkpoint folder: empty path");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (std::filesystem::exists(dir) && !std::filesystem::is_directory(dir)) {
    return Status(ErrorCode::kIo, "the checkpoint folder " + dir + " is a file");
  }
  CheckpointStore s;
  s.dir_ = dir;
  if (ec || !std::filesystem::is_directory(dir)) {
    // A folder that cannot be made now (read-only or full file system) is made at the first
    // write that finds it possible; until then every write fails with kIo, counted by the
    // caller, and the map goes on without persistence.
    s.folder_error_ = "cannot create the checkpoint folder " + dir + ": " +
                      (ec ? ec.message() : std::string("not a folder"));
  }
  s.config_ = config;
  s.tiles_x_ = config.tilesX();
  const auto n_tiles =
      static_cast<std::size_t>(s.tiles_x_) * static_cast<std::size_t>(config.tilesY());
  s.committed_.assign(n_tiles, 0);
  s.written_.assign(n_tiles, 0);
  if (s.folder_error_.empty() && exists(dir)) {
    Index idx;
    if (Status st = readIndex(dir, config, idx); !st) return st;
    for (const IndexEntry& e : idx.entries) {
      const auto i = static_cast<std::size_t>(e.tile_y) * s.tiles_x_ + e.tile_x;
      s.committed_[i] = e.batch;
      s.written_[i] = e.batch;
    }
  }
  const std::size_t cells = static_cast<std::size_t>(config.tile_size_cells) *
                            static_cast<std::size_t>(config.tile_size_cells);
  const std::size_t feature_bytes = config.storage == FeatureStorage::kFloat16 ? 2 : 4;
  const std::size_t tile_bytes = 64 + cells * 12 + cells * config.feature_dim * feature_bytes;
  const std::size_t index_bytes = 128 + n_tiles * 16;
  s.buffer_.reserve(std::max(tile_bytes, index_bytes));
  s.path_.resize(dir.size() + 64);
  s.tmp_path_.resize(dir.size() + 64);
  return s;
}

bool CheckpointStore::exists(const std::string& dir) {
  struct stat st {};
  return ::stat((dir + "/index").c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

const char* CheckpointStore::tilePath(int tile_index, std::uint64_t batch) {
  std::snprintf(path_.data(), path_.size(), "%s/t%d_%llu.tile", dir_.c_str(), tile_index,
                static_cast<unsigned long long>(batch));
  return path_.data();
}

Status CheckpointStore::writeFile(const char* final_path, const std::vector<std::uint8_t>& bytes,
                                  bool sync) {
  if (!folder_error_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec || !std::filesystem::is_directory(dir_)) {
      return Status(ErrorCode::kIo, folder_error_ + " (disk full or folder not writable?)");
    }
    folder_error_.clear();
  }
  std::snprintf(tmp_path_.data(), tmp_path_.size(), "%s.tmp", final_path);
  const int fd = ::open(tmp_path_.data(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return ioError("cannot create", tmp_path_.data());
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Status s = ioError("cannot write", tmp_path_.data());
      ::close(fd);
      ::unlink(tmp_path_.data());
      return s;
    }
    done += static_cast<std::size_t>(n);
  }
  if (sync && ::fsync(fd) != 0) {
    Status s = ioError("cannot flush", tmp_path_.data());
    ::close(fd);
    ::unlink(tmp_path_.data());
    return s;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp_path_.data());
    return ioError("cannot close", tmp_path_.data());
  }
  if (std::rename(tmp_path_.data(), final_path) != 0) {
    ::unlink(tmp_path_.data());
    return ioError("cannot rename", tmp_path_.data());
  }
  bytes_written_ += bytes.size();
  return Status::ok();
}

Status CheckpointStore::writeTile(const MapTile& t, std::uint64_t batch_id) {
  if (t.tile_x < 0 || t.tile_y < 0 || t.tile_x >= tiles_x_ ||
      static_cast<std::size_t>(t.tile_y) * tiles_x_ + t.tile_x >= written_.size()) {
    return {ErrorCode::kOutOfRange, "checkpoint: tile outside the map"};
  }
  const int index = t.tile_y * tiles_x_ + t.tile_x;
  Out w(buffer_);
  for (char ch : kTileMagic) w.put(ch);
  w.put(kTileVersion);
  w.put(static_cast<std::int32_t>(t.tile_x));
  w.put(static_cast<std::int32_t>(t.tile_y));
  w.put(t.version);
  w.putArray(t.precision);
  w.putArray(t.checked_precision);
  w.putArray(t.obstacle);
  if (config_.storage == FeatureStorage::kFloat16) {
    w.putArray(t.features_f16);
  } else {
    w.putArray(t.features_f32);
  }
  w.seal();
  if (Status s = writeFile(tilePath(index, batch_id), buffer_, false); !s) return s;
  const auto i = static_cast<std::size_t>(index);
  // An older uncommitted version is superseded: no index will ever name it.
  if (written_[i] != 0 && written_[i] != committed_[i] && written_[i] != batch_id) {
    ::unlink(tilePath(index, written_[i]));
  }
  written_[i] = batch_id;
  return Status::ok();
}

Status CheckpointStore::commit(const CheckpointMeta& meta, std::uint64_t generation) {
  // The tile files must be on disk before an index names them (power loss, not only a crash).
  {
    const int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) return ioError("cannot open", dir_.c_str());
    const int rc = ::syncfs(dfd);
    ::close(dfd);
    if (rc != 0) return ioError("cannot flush", dir_.c_str());
  }
  Out w(buffer_);
  for (char ch : kIndexMagic) w.put(ch);
  w.put(kIndexVersion);
  w.put(static_cast<std::int32_t>(config_.grid.size_x));
  w.put(static_cast<std::int32_t>(config_.grid.size_y));
  w.put(config_.grid.cell_size_m);
  w.put(static_cast<std::int32_t>(config_.feature_dim));
  w.put(static_cast<std::int32_t>(config_.tile_size_cells));
  w.put(storageCode(config_));
  w.put(generation);
  w.put(meta.last_source_seq);
  w.put(meta.map_epoch);
  w.put(meta.query_id);
  w.put(meta.batch_id);
  w.put(meta.last_source_stamp_ns);
  std::uint32_t count = 0;
  for (std::uint64_t b : written_) count += b != 0 ? 1 : 0;
  w.put(count);
  for (std::size_t i = 0; i < written_.size(); ++i) {
    if (written_[i] == 0) continue;
    w.put(static_cast<std::int32_t>(static_cast<int>(i) % tiles_x_));
    w.put(static_cast<std::int32_t>(static_cast<int>(i) / tiles_x_));
    w.put(written_[i]);
  }
  w.seal();
  std::snprintf(path_.data(), path_.size(), "%s/index", dir_.c_str());
  if (Status s = writeFile(path_.data(), buffer_, true); !s) return s;
  {
    const int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      (void)::fsync(dfd);  // the rename itself
      ::close(dfd);
    }
  }
  // The files of the previous checkpoint that the new index no longer names.
  for (std::size_t i = 0; i < written_.size(); ++i) {
    if (committed_[i] != 0 && committed_[i] != written_[i]) {
      ::unlink(tilePath(static_cast<int>(i), committed_[i]));
    }
    committed_[i] = written_[i];
  }
  return Status::ok();
}

Status CheckpointStore::load(const std::string& dir, BeliefMap& map, CheckpointMeta* meta) {
  const BeliefMapConfig& c = map.config();
  Index idx;
  if (Status s = readIndex(dir, c, idx); !s) return s;
  const std::size_t n = static_cast<std::size_t>(c.tile_size_cells) * c.tile_size_cells;
  const int tiles_x = c.tilesX();
  std::vector<MapTile> tiles(idx.entries.size());
  std::vector<std::uint8_t> bytes;
  for (std::size_t k = 0; k < idx.entries.size(); ++k) {
    const IndexEntry& e = idx.entries[k];
    char name[64];
    std::snprintf(name, sizeof(name), "/t%d_%llu.tile", e.tile_y * tiles_x + e.tile_x,
                  static_cast<unsigned long long>(e.batch));
    const std::string path = dir + name;
    if (Status s = readChecked(path, kTileMagic, bytes); !s) return s;
    In r(bytes);
    char magic[8];
    for (char& ch : magic) r.get(ch);
    std::uint32_t version = 0;
    std::int32_t tx = 0, ty = 0;
    MapTile& t = tiles[k];
    bool ok = r.get(version) && version == kTileVersion && r.get(tx) && r.get(ty) &&
              r.get(t.version) && r.getArray(t.precision, n) &&
              r.getArray(t.checked_precision, n) && r.getArray(t.obstacle, n);
    ok = ok &&
         (c.storage == FeatureStorage::kFloat16 ? r.getArray(t.features_f16, n * c.feature_dim)
                                                : r.getArray(t.features_f32, n * c.feature_dim));
    if (!ok || r.position() != bytes.size() - 8) {
      return {ErrorCode::kParse, path + ": truncated or malformed tile"};
    }
    if (tx != e.tile_x || ty != e.tile_y) {
      return {ErrorCode::kParse, path + ": holds another tile than the index names"};
    }
    t.tile_x = tx;
    t.tile_y = ty;
  }
  // Everything parsed: build the new map and swap it in (the old one is untouched until here).
  auto fresh = BeliefMap::create(c);
  if (!fresh) return fresh.status();
  for (const MapTile& t : tiles) {
    if (Status s = fresh->putTile(t); !s) return s;
  }
  fresh->restoreGeneration(idx.generation);
  map = std::move(*fresh);
  if (meta != nullptr) *meta = idx.meta;
  return Status::ok();
}

}  // namespace divnav
