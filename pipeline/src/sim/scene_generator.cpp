// SIMULATION ONLY: procedural houses for the built-in simulator.
#include "divnav/sim/scene_generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {
namespace {

struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double depth() const { return y1 - y0; }
  bool overlaps(const Rect& o, double margin) const {
    return x0 < o.x1 + margin && o.x0 < x1 + margin && y0 < o.y1 + margin && o.y0 < y1 + margin;
  }
  bool inside(const Rect& o) const { return x0 >= o.x0 && x1 <= o.x1 && y0 >= o.y0 && y1 <= o.y1; }
  Rect inset(double m) const { return {x0 + m, y0 + m, x1 - m, y1 - m}; }
};

/// Direction the front of a piece of furniture faces.
enum class Facing { kPlusX, kMinusX, kPlusY, kMinusY };

enum class Shape { kSolid, kTable, kSofa, kChair, kShelf, kBed, kFlat };
enum class Placement { kWall, kCentre };

Box box(const Rect& r, double z0, double z1) {
  return {Eigen::Vector3d(r.x0, r.y0, z0), Eigen::Vector3d(r.x1, r.y1, z1)};
}

Rect footprint(const Box& b) { return {b.min_m.x(), b.min_m.y(), b.max_m.x(), b.max_m.y()}; }

/// Strip of thickness t at the back of r (the side opposite the facing direction).
Rect backStrip(const Rect& r, Facing f, double t) {
  switch (f) {
    case Facing::kPlusY:
      return {r.x0, r.y0, r.x1, r.y0 + t};
    case Facing::kMinusY:
      return {r.x0, r.y1 - t, r.x1, r.y1};
    case Facing::kPlusX:
      return {r.x0, r.y0, r.x0 + t, r.y1};
    case Facing::kMinusX:
      return {r.x1 - t, r.y0, r.x1, r.y1};
  }
  return r;
}

/// r without its back strip of thickness t.
Rect frontPart(const Rect& r, Facing f, double t) {
  switch (f) {
    case Facing::kPlusY:
      return {r.x0, r.y0 + t, r.x1, r.y1};
    case Facing::kMinusY:
      return {r.x0, r.y0, r.x1, r.y1 - t};
    case Facing::kPlusX:
      return {r.x0 + t, r.y0, r.x1, r.y1};
    case Facing::kMinusX:
      return {r.x0, r.y0, r.x1 - t, r.y1};
  }
  return r;
}

/// The two end strips of thickness t (left and right when looking at the front).
std::array<Rect, 2> sideStrips(const Rect& r, Facing f, double t) {
  if (f == Facing::kPlusY || f == Facing::kMinusY) {
    return {Rect{r.x0, r.y0, r.x0 + t, r.y1}, Rect{r.x1 - t, r.y0, r.x1, r.y1}};
  }
  return {Rect{r.x0, r.y0, r.x1, r.y0 + t}, Rect{r.x0, r.y1 - t, r.x1, r.y1}};
}

/// A surface objects can be put on / inside / under.
struct Surface {
  Rect rect;
  double z_m = 0.0;
  double max_height_m = 0.5;
  RelationType relation = RelationType::kOn;
  std::uint32_t furniture_id = 0;
};

struct FurnitureSpec {
  const char* category;
  Shape shape;
  double w_lo, w_hi, d_lo, d_hi, h;
  Placement placement;
  double probability;
};

struct ObjectSpec {
  const char* category;
  RelationType relation;  ///< kOn, kInside, kUnder or kNextTo.
  std::vector<const char*> supports;
  double probability;
  int count;
};

const std::vector<FurnitureSpec>& furnitureSpecs(RoomType type) {
  using S = Shape;
  using P = Placement;
  // clang-format off
  static const std::vector<FurnitureSpec> hallway = {
      {"bench", S::kTable, 0.9, 1.2, 0.38, 0.42, 0.45, P::kWall, 0.8},
      {"cabinet", S::kSolid, 0.8, 1.0, 0.38, 0.42, 0.9, P::kWall, 0.8},
      {"shelf", S::kShelf, 0.6, 0.8, 0.3, 0.32, 1.2, P::kWall, 0.3}};
  static const std::vector<FurnitureSpec> living = {
      {"rug", S::kFlat, 1.6, 2.2, 1.2, 1.6, 0.01, P::kCentre, 0.7},
      {"sofa", S::kSofa, 1.8, 2.3, 0.85, 0.95, 0.85, P::kWall, 1.0},
      {"tv stand", S::kSolid, 1.2, 1.6, 0.42, 0.48, 0.55, P::kWall, 0.9},
      {"shelf", S::kShelf, 0.8, 1.0, 0.33, 0.37, 1.8, P::kWall, 0.9},
      {"armchair", S::kSofa, 0.8, 0.9, 0.8, 0.9, 0.85, P::kWall, 0.6}};
  static const std::vector<FurnitureSpec> kitchen = {
      {"counter", S::kSolid, 1.6, 2.6, 0.6, 0.62, 0.9, P::kWall, 1.0},
      {"sink", S::kSolid, 0.7, 0.9, 0.6, 0.62, 0.9, P::kWall, 1.0},
      {"fridge", S::kSolid, 0.7, 0.75, 0.68, 0.72, 1.8, P::kWall, 0.9},
      {"table", S::kTable, 1.1, 1.5, 0.8, 0.9, 0.75, P::kCentre, 1.0},
      {"cabinet", S::kSolid, 0.8, 1.0, 0.43, 0.47, 0.9, P::kWall, 0.4}};
  static const std::vector<FurnitureSpec> bathroom = {
      {"toilet", S::kSolid, 0.38, 0.42, 0.62, 0.68, 0.75, P::kWall, 1.0},
      {"sink", S::kSolid, 0.6, 0.8, 0.48, 0.52, 0.85, P::kWall, 1.0},
      {"bathtub", S::kSolid, 1.5, 1.7, 0.7, 0.8, 0.55, P::kWall, 0.8},
      {"shelf", S::kShelf, 0.6, 0.7, 0.3, 0.32, 1.5, P::kWall, 0.7}};
  static const std::vector<FurnitureSpec> bedroom = {
      {"rug", S::kFlat, 1.2, 1.8, 0.8, 1.2, 0.01, P::kCentre, 0.4},
      {"bed", S::kBed, 1.4, 1.8, 1.95, 2.05, 0.5, P::kWall, 1.0},
      {"wardrobe", S::kSolid, 1.0, 1.5, 0.58, 0.62, 2.0, P::kWall, 0.8},
      {"dresser", S::kSolid, 0.9, 1.2, 0.48, 0.52, 0.8, P::kWall, 0.5},
      {"desk", S::kTable, 1.0, 1.2, 0.58, 0.62, 0.75, P::kWall, 0.3}};
  static const std::vector<FurnitureSpec> office = {
      {"desk", S::kTable, 1.2, 1.6, 0.68, 0.72, 0.75, P::kWall, 1.0},
      {"shelf", S::kShelf, 0.8, 1.0, 0.33, 0.37, 1.9, P::kWall, 1.0},
      {"cabinet", S::kSolid, 0.55, 0.65, 0.48, 0.52, 0.75, P::kWall, 0.6},
      {"armchair", S::kSofa, 0.8, 0.9, 0.8, 0.9, 0.85, P::kWall, 0.3}};
  // clang-format on
  switch (type) {
    case RoomType::kHallway:
      return hallway;
    case RoomType::kLivingRoom:
      return living;
    case RoomType::kKitchen:
      return kitchen;
    case RoomType::kBathroom:
      return bathroom;
    case RoomType::kBedroom:
      return bedroom;
    case RoomType::kOffice:
      return office;
  }
  return hallway;
}

const std::vector<ObjectSpec>& objectSpecs(RoomType type) {
  using T = RelationType;
  // clang-format off
  static const std::vector<ObjectSpec> hallway = {
      {"shoes", T::kUnder, {"bench"}, 0.7, 1}, {"shoes", T::kNextTo, {"cabinet"}, 0.4, 1},
      {"keys", T::kOn, {"cabinet", "bench"}, 0.7, 1}, {"umbrella", T::kNextTo, {"cabinet", "bench"}, 0.6, 1},
      {"backpack", T::kOn, {"bench"}, 0.5, 1}, {"plant", T::kNextTo, {"cabinet", "shelf"}, 0.4, 1},
      {"fire extinguisher", T::kNextTo, {"cabinet", "bench"}, 0.3, 1}};
  static const std::vector<ObjectSpec> living = {
      {"remote", T::kOn, {"coffee table"}, 1.0, 1}, {"remote", T::kOn, {"sofa"}, 0.9, 1},
      {"pillow", T::kOn, {"sofa", "armchair"}, 0.9, 2}, {"book", T::kInside, {"shelf"}, 0.9, 2},
      {"vase", T::kOn, {"tv stand", "coffee table"}, 0.7, 1}, {"candle", T::kOn, {"coffee table", "tv stand"}, 0.6, 1},
      {"clock", T::kOn, {"tv stand"}, 0.5, 1}, {"clock", T::kInside, {"shelf"}, 0.3, 1},
      {"plant", T::kNextTo, {"sofa", "tv stand", "armchair"}, 0.8, 1}, {"cup", T::kOn, {"coffee table"}, 0.5, 1},
      {"phone", T::kOn, {"sofa", "coffee table"}, 0.5, 1}, {"picture frame", T::kInside, {"shelf"}, 0.5, 1},
      {"lamp", T::kOn, {"tv stand"}, 0.3, 1}};
  static const std::vector<ObjectSpec> kitchen = {
      {"cup", T::kOn, {"counter", "table"}, 1.0, 2}, {"bowl", T::kOn, {"counter", "table"}, 0.8, 1},
      {"bottle", T::kOn, {"counter"}, 0.7, 1}, {"kettle", T::kOn, {"counter"}, 0.8, 1},
      {"towel", T::kOn, {"counter"}, 0.6, 1}, {"apple", T::kOn, {"table", "counter"}, 0.6, 2},
      {"fire extinguisher", T::kNextTo, {"counter", "fridge"}, 0.7, 1},
      {"trash can", T::kNextTo, {"counter", "sink"}, 0.6, 1}, {"plant", T::kOn, {"table"}, 0.3, 1},
      {"book", T::kOn, {"table"}, 0.3, 1}};
  static const std::vector<ObjectSpec> bathroom = {
      {"towel", T::kOn, {"sink", "bathtub"}, 1.0, 1}, {"towel", T::kInside, {"shelf"}, 0.7, 1},
      {"soap", T::kOn, {"sink"}, 0.9, 1}, {"toothbrush", T::kOn, {"sink"}, 0.9, 1},
      {"bottle", T::kOn, {"bathtub"}, 0.7, 1}, {"candle", T::kOn, {"bathtub"}, 0.4, 1},
      {"trash can", T::kNextTo, {"toilet", "sink"}, 0.6, 1}, {"basket", T::kNextTo, {"bathtub", "sink"}, 0.4, 1}};
  static const std::vector<ObjectSpec> bedroom = {
      {"pillow", T::kOn, {"bed"}, 1.0, 2}, {"teddy bear", T::kOn, {"bed"}, 0.6, 1},
      {"lamp", T::kOn, {"nightstand"}, 0.9, 1}, {"book", T::kOn, {"nightstand", "desk"}, 0.7, 1},
      {"clock", T::kOn, {"nightstand", "dresser"}, 0.7, 1}, {"phone", T::kOn, {"nightstand", "bed"}, 0.6, 1},
      {"laptop", T::kOn, {"bed", "desk"}, 0.5, 1}, {"shoes", T::kNextTo, {"bed", "wardrobe"}, 0.7, 1},
      {"basket", T::kNextTo, {"dresser", "wardrobe"}, 0.5, 1}, {"picture frame", T::kOn, {"dresser"}, 0.4, 1},
      {"cup", T::kOn, {"nightstand"}, 0.3, 1}};
  static const std::vector<ObjectSpec> office = {
      {"laptop", T::kOn, {"desk"}, 1.0, 1}, {"book", T::kOn, {"desk"}, 0.8, 1},
      {"book", T::kInside, {"shelf"}, 1.0, 3}, {"cup", T::kOn, {"desk"}, 0.8, 1},
      {"lamp", T::kOn, {"desk"}, 0.7, 1}, {"phone", T::kOn, {"desk"}, 0.5, 1},
      {"trash can", T::kUnder, {"desk"}, 0.8, 1}, {"backpack", T::kNextTo, {"desk", "cabinet"}, 0.6, 1},
      {"plant", T::kNextTo, {"shelf", "cabinet"}, 0.5, 1}, {"clock", T::kOn, {"cabinet"}, 0.3, 1},
      {"picture frame", T::kOn, {"desk", "cabinet"}, 0.3, 1}};
  // clang-format on
  switch (type) {
    case RoomType::kHallway:
      return hallway;
    case RoomType::kLivingRoom:
      return living;
    case RoomType::kKitchen:
      return kitchen;
    case RoomType::kBathroom:
      return bathroom;
    case RoomType::kBedroom:
      return bedroom;
    case RoomType::kOffice:
      return office;
  }
  return hallway;
}

template <typename T>
const T& pick(SimRandom& rng, const std::vector<T>& items) {
  return items[rng.index(items.size())];
}

class Builder {
 public:
  Builder(std::uint64_t seed, const SceneGeneratorConfig& config)
      : config_(config), rng_(deriveSeed(seed, "scene")) {
    scene_.seed = seed;
    scene_.wall_height_m = config.wall_height_m;
  }

  Scene build() {
    layout();
    for (const auto& room : scene_.rooms) addStructure(room);
    room_state_.resize(scene_.rooms.size());
    for (const auto& room : scene_.rooms) addFurniture(room);
    for (const auto& room : scene_.rooms) addObjects(room);
    addProximityRelations();
    return std::move(scene_);
  }

 private:
  struct RoomState {
    Rect interior;
    std::vector<Rect> blocked;     ///< Footprints of furniture and floor objects.
    std::vector<Rect> door_zones;  ///< Keep-clear rectangles in front of doorways.
    std::vector<std::uint32_t> furniture;
    std::vector<Surface> surfaces;
    std::vector<std::vector<Rect>> surface_objects;  ///< Footprints already on each surface.
    std::vector<int> wall_sides_free;                ///< unused
  };

  // --- Layout -------------------------------------------------------------------------------
  void layout() {
    const int n_lo = std::clamp(config_.min_rooms, 4, 6);
    const int n_hi = std::clamp(config_.max_rooms, n_lo, 6);
    const int n_total = rng_.uniformInt(n_lo, n_hi);
    const int n_bottom = n_total / 2 + ((n_total % 2 == 1 && rng_.bernoulli(0.5)) ? 1 : 0);
    const int n_top = n_total - n_bottom;
    const double hall_w = rng_.uniform(1.5, 1.9);
    const double d_bottom = rng_.uniform(3.6, 4.6);
    const double d_top = rng_.uniform(3.6, 4.6);
    std::vector<double> w_bottom(static_cast<std::size_t>(n_bottom));
    std::vector<double> w_top(static_cast<std::size_t>(n_top));
    double sum_b = 0.0, sum_t = 0.0;
    for (auto& w : w_bottom) sum_b += (w = rng_.uniform(3.2, 5.0));
    for (auto& w : w_top) sum_t += (w = rng_.uniform(3.2, 5.0));
    const double length = std::max(sum_b, sum_t);
    for (auto& w : w_bottom) w *= length / sum_b;
    for (auto& w : w_top) w *= length / sum_t;
    const double depth = d_bottom + hall_w + d_top;
    const double x_start = -0.5 * length;
    const double y_start = -0.5 * depth;

    // Room slots: bottom row, then top row.
    std::vector<Rect> slots;
    double x = x_start;
    for (const double w : w_bottom) {
      slots.push_back({x, y_start, x + w, y_start + d_bottom});
      x += w;
    }
    x = x_start;
    for (const double w : w_top) {
      slots.push_back({x, y_start + d_bottom + hall_w, x + w, y_start + depth});
      x += w;
    }
    // Room types: living room in the largest slot, a bathroom in the smallest.
    std::vector<RoomType> types = {RoomType::kKitchen, RoomType::kBedroom};
    std::vector<RoomType> extras = {RoomType::kOffice, RoomType::kBedroom, RoomType::kOffice};
    rng_.shuffle(extras);
    for (int i = 0; i < n_total - 4; ++i) types.push_back(extras[static_cast<std::size_t>(i)]);
    rng_.shuffle(types);
    std::vector<std::size_t> order(slots.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return slots[a].width() * slots[a].depth() > slots[b].width() * slots[b].depth();
    });
    std::vector<RoomType> slot_type(slots.size(), RoomType::kOffice);
    slot_type[order.front()] = RoomType::kLivingRoom;
    slot_type[order.back()] = RoomType::kBathroom;
    std::size_t next = 0;
    for (std::size_t k = 1; k + 1 < order.size(); ++k) slot_type[order[k]] = types[next++];

    // Hallway is room 0.
    addRoom(RoomType::kHallway,
            {x_start, y_start + d_bottom, x_start + length, y_start + d_bottom + hall_w});
    for (std::size_t i = 0; i < slots.size(); ++i) addRoom(slot_type[i], slots[i]);

    // Doorways: every room to the hallway; sometimes between neighbours on the same side.
    const double dw = config_.door_width_m;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      const Rect& s = slots[i];
      const int room = static_cast<int>(i) + 1;
      const double gx = rng_.uniform(s.x0 + 0.35, s.x1 - 0.35 - dw);
      const bool bottom = i < w_bottom.size();
      const double y = bottom ? s.y1 : s.y0;
      addDoor(0, room, {gx, y, gx + dw, y}, /*along_x=*/true);
      const bool has_right_neighbour = bottom ? (i + 1 < w_bottom.size()) : (i + 1 < slots.size());
      if (has_right_neighbour && rng_.bernoulli(0.4)) {
        const double gy = rng_.uniform(s.y0 + 0.35, s.y1 - 0.35 - dw);
        addDoor(room, room + 1, {s.x1, gy, s.x1, gy + dw}, /*along_x=*/false);
      }
    }
  }

  void addRoom(RoomType type, const Rect& r) {
    Room room;
    room.id = static_cast<int>(scene_.rooms.size());
    room.type = type;
    room.x_min_m = r.x0;
    room.y_min_m = r.y0;
    room.x_max_m = r.x1;
    room.y_max_m = r.y1;
    scene_.rooms.push_back(room);
  }

  /// A doorway on the wall line through `line` (degenerate in y if along_x, in x otherwise).
  void addDoor(int a, int b, const Rect& line, bool along_x) {
    const double t = 0.5 * config_.wall_thickness_m;
    Door d;
    d.room_a = a;
    d.room_b = b;
    Rect open = along_x ? Rect{line.x0, line.y0 - t, line.x1, line.y0 + t}
                        : Rect{line.x0 - t, line.y0, line.x0 + t, line.y1};
    d.opening = box(open, 0.0, config_.door_height_m);
    scene_.doors.push_back(d);
  }

  // --- Structure ----------------------------------------------------------------------------
  void addStructure(const Room& room) {
    const Rect r{room.x_min_m, room.y_min_m, room.x_max_m, room.y_max_m};
    const double h = config_.wall_height_m;
    const double t = 0.5 * config_.wall_thickness_m;
    Instance floor;
    floor.category = "floor";
    floor.kind = InstanceKind::kStructure;
    floor.room_id = room.id;
    floor.attributes.material =
        room.type == RoomType::kBathroom || room.type == RoomType::kKitchen ? "ceramic" : "wood";
    floor.parts = {box(r, -0.05, 0.0)};
    scene_.addInstance(floor);
    Instance ceiling;
    ceiling.category = "ceiling";
    ceiling.kind = InstanceKind::kStructure;
    ceiling.room_id = room.id;
    ceiling.attributes.colour = "white";
    ceiling.parts = {box(r, h, h + 0.05)};
    scene_.addInstance(ceiling);

    // Each room has its own half-thickness wall on each side, with gaps at its doorways.
    Instance wall;
    wall.category = "wall";
    wall.kind = InstanceKind::kStructure;
    wall.room_id = room.id;
    wall.attributes.colour = "white";
    struct Side {
      bool along_x;
      double fixed, lo, hi;  // wall line coordinate and extent
      Rect (*strip)(double fixed, double a, double b, double t);
    };
    const auto south = [](double f, double a, double b, double tt) {
      return Rect{a, f, b, f + tt};
    };
    const auto north = [](double f, double a, double b, double tt) {
      return Rect{a, f - tt, b, f};
    };
    const auto west = [](double f, double a, double b, double tt) { return Rect{f, a, f + tt, b}; };
    const auto east = [](double f, double a, double b, double tt) { return Rect{f - tt, a, f, b}; };
    const Side sides[4] = {{true, r.y0, r.x0, r.x1, +south},
                           {true, r.y1, r.x0, r.x1, +north},
                           {false, r.x0, r.y0, r.y1, +west},
                           {false, r.x1, r.y0, r.y1, +east}};
    for (const Side& s : sides) {
      std::vector<std::pair<double, double>> gaps;
      for (const Door& d : scene_.doors) {
        if (d.room_a != room.id && d.room_b != room.id) continue;
        const Box& o = d.opening;
        const double line =
            s.along_x ? 0.5 * (o.min_m.y() + o.max_m.y()) : 0.5 * (o.min_m.x() + o.max_m.x());
        const bool door_along_x = (o.max_m.x() - o.min_m.x()) > (o.max_m.y() - o.min_m.y());
        if (door_along_x != s.along_x || std::abs(line - s.fixed) > 1e-6) continue;
        gaps.emplace_back(s.along_x ? o.min_m.x() : o.min_m.y(),
                          s.along_x ? o.max_m.x() : o.max_m.y());
      }
      std::sort(gaps.begin(), gaps.end());
      double cursor = s.lo;
      for (const auto& [g0, g1] : gaps) {
        if (g0 > cursor) wall.parts.push_back(box(s.strip(s.fixed, cursor, g0, t), 0.0, h));
        // Lintel above the doorway.
        wall.parts.push_back(box(s.strip(s.fixed, g0, g1, t), config_.door_height_m, h));
        cursor = std::max(cursor, g1);
      }
      if (cursor < s.hi) wall.parts.push_back(box(s.strip(s.fixed, cursor, s.hi, t), 0.0, h));
    }
    scene_.addInstance(wall);
  }

  // --- Furniture ----------------------------------------------------------------------------
  void addFurniture(const Room& room) {
    RoomState& st = room_state_[static_cast<std::size_t>(room.id)];
    const double t = 0.5 * config_.wall_thickness_m;
    st.interior = Rect{room.x_min_m, room.y_min_m, room.x_max_m, room.y_max_m}.inset(t);
    for (const Door& d : scene_.doors) {
      if (d.room_a != room.id && d.room_b != room.id) continue;
      const Rect o = footprint(d.opening);
      const bool along_x = o.width() > o.depth();
      const double reach = 0.95, side = 0.2;
      st.door_zones.push_back(along_x ? Rect{o.x0 - side, o.y0 - reach, o.x1 + side, o.y1 + reach}
                                      : Rect{o.x0 - reach, o.y0 - side, o.x1 + reach, o.y1 + side});
    }
    for (const FurnitureSpec& spec : furnitureSpecs(room.type)) {
      if (!rng_.bernoulli(spec.probability)) continue;
      placeFurniture(room, st, spec);
    }
  }

  /// `parent`: the footprint a companion (chair, nightstand) may stand right next to.
  bool freeForFurniture(const RoomState& st, const Rect& r, bool is_flat,
                        const Rect* parent = nullptr) const {
    if (!r.inside(st.interior)) return false;
    for (const Rect& z : st.door_zones) {
      if (!is_flat && r.overlaps(z, 0.0)) return false;
    }
    if (is_flat) return true;
    for (const Rect& b : st.blocked) {
      const bool is_parent = parent != nullptr && b.x0 == parent->x0 && b.y0 == parent->y0 &&
                             b.x1 == parent->x1 && b.y1 == parent->y1;
      if (r.overlaps(b, is_parent ? 0.0 : 0.05)) return false;
    }
    return true;
  }

  void placeFurniture(const Room& room, RoomState& st, const FurnitureSpec& spec) {
    const bool flat = spec.shape == Shape::kFlat;
    for (int attempt = 0; attempt < 40; ++attempt) {
      const double w = rng_.uniform(spec.w_lo, spec.w_hi);
      const double d = rng_.uniform(spec.d_lo, spec.d_hi);
      Rect r;
      Facing facing = Facing::kPlusY;
      const Rect& in = st.interior;
      if (spec.placement == Placement::kWall) {
        const int side = rng_.uniformInt(0, 3);
        if (side <= 1) {  // against a wall parallel to x
          if (in.width() < w) continue;
          const double x0 = rng_.uniform(in.x0, in.x1 - w);
          r = side == 0 ? Rect{x0, in.y0, x0 + w, in.y0 + d} : Rect{x0, in.y1 - d, x0 + w, in.y1};
          facing = side == 0 ? Facing::kPlusY : Facing::kMinusY;
        } else {
          if (in.depth() < w) continue;
          const double y0 = rng_.uniform(in.y0, in.y1 - w);
          r = side == 2 ? Rect{in.x0, y0, in.x0 + d, y0 + w} : Rect{in.x1 - d, y0, in.x1, y0 + w};
          facing = side == 2 ? Facing::kPlusX : Facing::kMinusX;
        }
      } else {
        const bool rotate = rng_.bernoulli(0.5);
        const double rw = rotate ? d : w, rd = rotate ? w : d;
        const double margin = flat ? 0.3 : 0.75;
        if (in.width() < rw + 2 * margin || in.depth() < rd + 2 * margin) continue;
        const double x0 = rng_.uniform(in.x0 + margin, in.x1 - margin - rw);
        const double y0 = rng_.uniform(in.y0 + margin, in.y1 - margin - rd);
        r = {x0, y0, x0 + rw, y0 + rd};
        facing = rotate ? Facing::kPlusX : Facing::kPlusY;
      }
      if (!freeForFurniture(st, r, flat)) continue;
      const std::uint32_t id =
          addFurnitureInstance(room, st, spec.category, spec.shape, r, facing, spec.h);
      addCompanions(room, st, spec.category, id, r, facing);
      return;
    }
  }

  std::uint32_t addFurnitureInstance(const Room& room, RoomState& st, const std::string& category,
                                     Shape shape, const Rect& r, Facing facing, double h) {
    Instance inst;
    inst.category = category;
    inst.kind = InstanceKind::kFurniture;
    inst.room_id = room.id;
    const CategoryInfo* info = findCategory(category);
    if (info != nullptr) {
      if (!info->colours.empty()) inst.attributes.colour = pick(rng_, info->colours);
      if (!info->materials.empty()) inst.attributes.material = pick(rng_, info->materials);
    }
    const double area = r.width() * r.depth();
    inst.attributes.size = area < 0.4 ? "small" : (area < 1.5 ? "medium" : "large");
    std::vector<Surface> surfaces;
    buildShape(shape, r, facing, h, inst.parts, surfaces);
    inst.relations.push_back({RelationType::kIn, 0, room.id});
    const std::uint32_t id = scene_.addInstance(inst);
    for (auto& s : surfaces) {
      s.furniture_id = id;
      st.surfaces.push_back(s);
      st.surface_objects.emplace_back();
    }
    st.furniture.push_back(id);
    if (shape != Shape::kFlat) st.blocked.push_back(r);
    return id;
  }

  void buildShape(Shape shape, const Rect& r, Facing f, double h, std::vector<Box>& parts,
                  std::vector<Surface>& surfaces) {
    switch (shape) {
      case Shape::kSolid:
        parts.push_back(box(r, 0.0, h));
        if (h <= 1.2) surfaces.push_back({r, h, 0.5, RelationType::kOn, 0});
        break;
      case Shape::kFlat:
        parts.push_back(box(r, 0.0, h));
        break;
      case Shape::kTable: {
        const double top = 0.04, leg = 0.05, in = 0.03;
        parts.push_back(box(r, h - top, h));
        const double xs[2] = {r.x0 + in, r.x1 - in - leg};
        const double ys[2] = {r.y0 + in, r.y1 - in - leg};
        for (const double lx : xs) {
          for (const double ly : ys)
            parts.push_back(box({lx, ly, lx + leg, ly + leg}, 0.0, h - top));
        }
        surfaces.push_back({r, h, 0.5, RelationType::kOn, 0});
        surfaces.push_back(
            {r.inset(in + leg + 0.02), 0.0, h - top - 0.04, RelationType::kUnder, 0});
        break;
      }
      case Shape::kSofa: {
        const double seat = 0.45, back = 0.2;
        parts.push_back(box(r, 0.0, seat));
        parts.push_back(box(backStrip(r, f, back), seat, h));
        surfaces.push_back({frontPart(r, f, back), seat, 0.4, RelationType::kOn, 0});
        break;
      }
      case Shape::kChair: {
        const double seat = 0.45, leg = 0.04;
        const double xs[2] = {r.x0, r.x1 - leg};
        const double ys[2] = {r.y0, r.y1 - leg};
        for (const double lx : xs) {
          for (const double ly : ys)
            parts.push_back(box({lx, ly, lx + leg, ly + leg}, 0.0, seat - 0.04));
        }
        parts.push_back(box(r, seat - 0.04, seat));
        parts.push_back(box(backStrip(r, f, 0.05), seat, h));
        break;
      }
      case Shape::kBed: {
        const double base = h, head = 0.08;
        parts.push_back(box(frontPart(r, f, head), 0.0, base));
        parts.push_back(box(backStrip(r, f, head), 0.0, 1.0));
        surfaces.push_back({frontPart(r, f, head), base, 0.5, RelationType::kOn, 0});
        break;
      }
      case Shape::kShelf: {
        const double p = 0.02;
        for (const Rect& s : sideStrips(r, f, p)) parts.push_back(box(s, 0.0, h));
        parts.push_back(box(backStrip(r, f, p), 0.0, h));
        const Rect inner = frontPart(r, f, p);
        const auto ends = sideStrips(inner, f, p);
        Rect board = inner;  // inner without its side panels
        if (f == Facing::kPlusY || f == Facing::kMinusY) {
          board.x0 = ends[0].x1;
          board.x1 = ends[1].x0;
        } else {
          board.y0 = ends[0].y1;
          board.y1 = ends[1].y0;
        }
        const int levels = h >= 1.6 ? 4 : 3;
        std::vector<double> tops = {0.08};  // plinth
        parts.push_back(box(board, 0.0, 0.08));
        for (int k = 1; k < levels; ++k) {
          const double z = h * k / levels;
          parts.push_back(box(board, z - p, z));
          tops.push_back(z);
        }
        parts.push_back(box(board, h - p, h));
        for (std::size_t k = 0; k < tops.size(); ++k) {
          const double next = k + 1 < tops.size() ? tops[k + 1] - p : h - p;
          surfaces.push_back({board, tops[k], next - tops[k] - 0.03, RelationType::kInside, 0});
        }
        if (h <= 1.5) surfaces.push_back({board, h, 0.4, RelationType::kOn, 0});
        break;
      }
    }
  }

  /// Chairs at tables and desks, a coffee table in front of a sofa, nightstands by a bed.
  void addCompanions(const Room& room, RoomState& st, const std::string& category,
                     std::uint32_t /*id*/, const Rect& r, Facing f) {
    if (category == "table") {
      const bool long_x = r.width() >= r.depth();
      const double cw = 0.45, gap = 0.02;
      const int per_side = (long_x ? r.width() : r.depth()) >= 1.3 ? 2 : 1;
      for (int side = 0; side < 2; ++side) {
        for (int k = 0; k < per_side; ++k) {
          if (!rng_.bernoulli(0.85)) continue;
          const double frac = (k + 0.5) / per_side;
          Rect c;
          Facing cf;
          if (long_x) {
            const double cx = r.x0 + frac * r.width() - 0.5 * cw;
            c = side == 0 ? Rect{cx, r.y0 - gap - cw, cx + cw, r.y0 - gap}
                          : Rect{cx, r.y1 + gap, cx + cw, r.y1 + gap + cw};
            cf = side == 0 ? Facing::kPlusY : Facing::kMinusY;
          } else {
            const double cy = r.y0 + frac * r.depth() - 0.5 * cw;
            c = side == 0 ? Rect{r.x0 - gap - cw, cy, r.x0 - gap, cy + cw}
                          : Rect{r.x1 + gap, cy, r.x1 + gap + cw, cy + cw};
            cf = side == 0 ? Facing::kPlusX : Facing::kMinusX;
          }
          if (freeForFurniture(st, c, false, &r)) {
            addFurnitureInstance(room, st, "chair", Shape::kChair, c, cf, 0.9);
          }
        }
      }
    } else if (category == "desk") {
      const double cw = 0.5, gap = 0.05;
      Rect c;
      const double cx = 0.5 * (r.x0 + r.x1) - 0.5 * cw, cy = 0.5 * (r.y0 + r.y1) - 0.5 * cw;
      Facing cf = f;  // the chair faces the desk: opposite of the desk's facing
      switch (f) {
        case Facing::kPlusY:
          c = {cx, r.y1 + gap, cx + cw, r.y1 + gap + cw};
          cf = Facing::kMinusY;
          break;
        case Facing::kMinusY:
          c = {cx, r.y0 - gap - cw, cx + cw, r.y0 - gap};
          cf = Facing::kPlusY;
          break;
        case Facing::kPlusX:
          c = {r.x1 + gap, cy, r.x1 + gap + cw, cy + cw};
          cf = Facing::kMinusX;
          break;
        case Facing::kMinusX:
          c = {r.x0 - gap - cw, cy, r.x0 - gap, cy + cw};
          cf = Facing::kPlusX;
          break;
      }
      if (freeForFurniture(st, c, false, &r))
        addFurnitureInstance(room, st, "chair", Shape::kChair, c, cf, 0.9);
    } else if (category == "sofa") {
      const double w = rng_.uniform(0.9, 1.2), d = rng_.uniform(0.5, 0.6);
      const double gap = rng_.uniform(0.35, 0.45);
      const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
      Rect c;
      switch (f) {
        case Facing::kPlusY:
          c = {cx - 0.5 * w, r.y1 + gap, cx + 0.5 * w, r.y1 + gap + d};
          break;
        case Facing::kMinusY:
          c = {cx - 0.5 * w, r.y0 - gap - d, cx + 0.5 * w, r.y0 - gap};
          break;
        case Facing::kPlusX:
          c = {r.x1 + gap, cy - 0.5 * w, r.x1 + gap + d, cy + 0.5 * w};
          break;
        case Facing::kMinusX:
          c = {r.x0 - gap - d, cy - 0.5 * w, r.x0 - gap, cy + 0.5 * w};
          break;
      }
      if (freeForFurniture(st, c, false)) {
        addFurnitureInstance(room, st, "coffee table", Shape::kTable, c, f, 0.45);
      }
    } else if (category == "bed") {
      const double w = 0.45, d = 0.4, gap = 0.05;
      for (int side = 0; side < 2; ++side) {
        if (!rng_.bernoulli(0.75)) continue;
        Rect c;
        const bool along_x = f == Facing::kPlusY || f == Facing::kMinusY;
        const Rect head = backStrip(r, f, d);
        if (along_x) {
          c = side == 0 ? Rect{r.x0 - gap - w, head.y0, r.x0 - gap, head.y1}
                        : Rect{r.x1 + gap, head.y0, r.x1 + gap + w, head.y1};
        } else {
          c = side == 0 ? Rect{head.x0, r.y0 - gap - w, head.x1, r.y0 - gap}
                        : Rect{head.x0, r.y1 + gap, head.x1, r.y1 + gap + w};
        }
        if (freeForFurniture(st, c, false, &r)) {
          addFurnitureInstance(room, st, "nightstand", Shape::kSolid, c, f, 0.55);
        }
      }
    }
  }

  // --- Objects ------------------------------------------------------------------------------
  void addObjects(const Room& room) {
    RoomState& st = room_state_[static_cast<std::size_t>(room.id)];
    for (const ObjectSpec& spec : objectSpecs(room.type)) {
      for (int k = 0; k < spec.count; ++k) {
        if (!rng_.bernoulli(spec.probability)) continue;
        placeObject(room, st, spec, k);
      }
    }
  }

  Instance makeObject(const Room& room, const std::string& category, double& w, double& d,
                      double& h) {
    Instance inst;
    inst.category = category;
    inst.kind = InstanceKind::kObject;
    inst.room_id = room.id;
    const CategoryInfo* info = findCategory(category);
    const double scale = rng_.uniform(0.8, 1.25);
    w = (info != nullptr ? info->width_m : 0.2) * scale;
    d = (info != nullptr ? info->depth_m : 0.2) * scale;
    h = (info != nullptr ? info->height_m : 0.2) * scale;
    if (rng_.bernoulli(0.5)) std::swap(w, d);
    inst.attributes.size = scale < 0.92 ? "small" : (scale > 1.13 ? "large" : "medium");
    if (info != nullptr) {
      if (!info->colours.empty()) inst.attributes.colour = pick(rng_, info->colours);
      if (!info->materials.empty()) inst.attributes.material = pick(rng_, info->materials);
      if (!info->fine_names.empty() && rng_.bernoulli(0.5)) {
        inst.attributes.fine_name = pick(rng_, info->fine_names);
      }
    }
    inst.relations.push_back({RelationType::kIn, 0, room.id});
    return inst;
  }

  void placeObject(const Room& room, RoomState& st, const ObjectSpec& spec, int k) {
    // Candidate supports of the wanted categories; the k-th copy prefers the k-th category so
    // that copies land in different contexts (a remote on the table and one on the sofa).
    std::vector<std::size_t> candidates;
    for (std::size_t i = 0; i < st.surfaces.size(); ++i) {
      const Surface& s = st.surfaces[i];
      const Instance* furn = &at(s.furniture_id);
      if (spec.relation != RelationType::kNextTo && s.relation != spec.relation) continue;
      if (spec.relation == RelationType::kNextTo && s.relation != RelationType::kOn &&
          s.relation != RelationType::kUnder) {
        continue;
      }
      for (const char* c : spec.supports) {
        if (furn->category == c) candidates.push_back(i);
      }
    }
    if (spec.relation == RelationType::kNextTo) {
      // Next to: any furniture of the wanted categories, not its surfaces.
      std::vector<std::uint32_t> furniture;
      for (const std::uint32_t id : st.furniture) {
        for (const char* c : spec.supports) {
          if (at(id).category == c) furniture.push_back(id);
        }
      }
      if (furniture.empty()) return;
      rng_.shuffle(furniture);
      for (const std::uint32_t fid : furniture) {
        if (placeNextTo(room, st, spec.category, fid)) return;
      }
      return;
    }
    if (candidates.empty()) return;
    rng_.shuffle(candidates);
    std::stable_sort(candidates.begin(), candidates.end(), [&](std::size_t a, std::size_t b) {
      const auto rank = [&](std::size_t i) {
        const std::string& c = at(st.surfaces[i].furniture_id).category;
        for (std::size_t j = 0; j < spec.supports.size(); ++j) {
          if (c == spec.supports[(j + static_cast<std::size_t>(k)) % spec.supports.size()])
            return j;
        }
        return spec.supports.size();
      };
      return rank(a) < rank(b);
    });
    for (const std::size_t si : candidates) {
      if (placeOnSurface(room, st, spec.category, si)) return;
    }
  }

  bool placeOnSurface(const Room& room, RoomState& st, const std::string& category,
                      std::size_t surface_index) {
    const Surface s = st.surfaces[surface_index];
    double w = 0, d = 0, h = 0;
    Instance inst = makeObject(room, category, w, d, h);
    if (h > s.max_height_m) {
      const double shrink = s.max_height_m / h;
      if (shrink < 0.6) return false;
      w *= shrink;
      d *= shrink;
      h *= shrink;
    }
    const Rect area = s.rect.inset(0.02);
    if (area.width() < w || area.depth() < d) return false;
    for (int attempt = 0; attempt < 25; ++attempt) {
      const double x0 = rng_.uniform(area.x0, area.x1 - w);
      const double y0 = rng_.uniform(area.y0, area.y1 - d);
      const Rect r{x0, y0, x0 + w, y0 + d};
      bool ok = true;
      for (const Rect& o : st.surface_objects[surface_index]) {
        if (r.overlaps(o, 0.03)) {
          ok = false;
          break;
        }
      }
      if (!ok) continue;
      // Floor-level placements (under a table) must also keep doorways clear.
      if (s.z_m == 0.0) {
        for (const Rect& z : st.door_zones) {
          if (r.overlaps(z, 0.0)) ok = false;
        }
        if (!ok) continue;
      }
      inst.parts = {box(r, s.z_m, s.z_m + h)};
      inst.relations.push_back({s.relation, s.furniture_id, -1});
      scene_.addInstance(inst);
      st.surface_objects[surface_index].push_back(r);
      return true;
    }
    return false;
  }

  bool placeNextTo(const Room& room, RoomState& st, const std::string& category,
                   std::uint32_t furniture_id) {
    const Rect f = footprint(at(furniture_id).bounds);
    double w = 0, d = 0, h = 0;
    Instance inst = makeObject(room, category, w, d, h);
    for (int attempt = 0; attempt < 25; ++attempt) {
      const int side = rng_.uniformInt(0, 3);
      const double gap = rng_.uniform(0.03, 0.15);
      Rect r;
      if (side <= 1) {
        if (f.width() + 0.2 < w) continue;
        const double x0 = rng_.uniform(f.x0 - 0.1, f.x1 + 0.1 - w);
        r = side == 0 ? Rect{x0, f.y0 - gap - d, x0 + w, f.y0 - gap}
                      : Rect{x0, f.y1 + gap, x0 + w, f.y1 + gap + d};
      } else {
        if (f.depth() + 0.2 < d) continue;
        const double y0 = rng_.uniform(f.y0 - 0.1, f.y1 + 0.1 - d);
        r = side == 2 ? Rect{f.x0 - gap - w, y0, f.x0 - gap, y0 + d}
                      : Rect{f.x1 + gap, y0, f.x1 + gap + w, y0 + d};
      }
      if (!r.inside(st.interior)) continue;
      bool ok = true;
      for (const Rect& z : st.door_zones) {
        if (r.overlaps(z, 0.0)) ok = false;
      }
      for (const Rect& b : st.blocked) {
        if (r.overlaps(b, 0.02)) ok = false;
      }
      if (!ok) continue;
      inst.parts = {box(r, 0.0, h)};
      inst.relations.push_back({RelationType::kNextTo, furniture_id, -1});
      scene_.addInstance(inst);
      st.blocked.push_back(r);
      return true;
    }
    return false;
  }

  // --- Relations ----------------------------------------------------------------------------
  /// "next to" between instances of one room whose footprints are within next_to_gap_m and whose
  /// heights overlap; "near" from an instance to furniture within near_gap_m. Symmetric.
  void addProximityRelations() {
    auto& insts = scene_.instances;
    for (std::size_t i = 0; i < insts.size(); ++i) {
      Instance& a = insts[i];
      // Flat rugs lie under things rather than next to them: no proximity relations.
      if (a.kind == InstanceKind::kStructure || a.category == "rug") continue;
      for (std::size_t j = 0; j < insts.size(); ++j) {
        if (i == j) continue;
        const Instance& b = insts[j];
        if (b.kind == InstanceKind::kStructure || b.room_id != a.room_id || b.category == "rug") {
          continue;
        }
        if (a.kind == InstanceKind::kObject && b.kind == InstanceKind::kObject &&
            std::abs(a.bounds.min_m.z() - b.bounds.min_m.z()) > 1e-6) {
          continue;  // objects at different levels are not "next to" each other
        }
        const bool supported = hasSupport(a, b.id) || hasSupport(b, a.id);
        if (supported || a.hasRelation(RelationType::kNextTo, b.id)) continue;
        const double gap = a.bounds.footprintGap(b.bounds);
        const bool heights_overlap = a.bounds.min_m.z() < b.bounds.max_m.z() + 1e-6 &&
                                     b.bounds.min_m.z() < a.bounds.max_m.z() + 1e-6;
        if (gap <= config_.next_to_gap_m && heights_overlap) {
          a.relations.push_back({RelationType::kNextTo, b.id, -1});
        } else if (gap <= config_.near_gap_m && b.kind == InstanceKind::kFurniture) {
          a.relations.push_back({RelationType::kNear, b.id, -1});
        }
      }
    }
  }

  const Instance& at(std::uint32_t id) const { return scene_.instances[id - 1]; }

  static bool hasSupport(const Instance& a, std::uint32_t b) {
    return a.hasRelation(RelationType::kOn, b) || a.hasRelation(RelationType::kInside, b) ||
           a.hasRelation(RelationType::kUnder, b);
  }

  SceneGeneratorConfig config_;
  SimRandom rng_;
  Scene scene_;
  std::vector<RoomState> room_state_;
};

}  // namespace

Status SceneGeneratorConfig::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(wall_height_m) || wall_height_m < 2.0 || wall_height_m > 5.0) {
    return {ErrorCode::kInvalidArgument, "wall_height_m must be in [2, 5] m"};
  }
  if (!positive(wall_thickness_m) || wall_thickness_m > 0.4) {
    return {ErrorCode::kInvalidArgument, "wall_thickness_m must be in (0, 0.4] m"};
  }
  if (!positive(door_width_m) || door_width_m < 0.6 || door_width_m > 1.6) {
    return {ErrorCode::kInvalidArgument, "door_width_m must be in [0.6, 1.6] m"};
  }
  if (!positive(door_height_m) || door_height_m > wall_height_m) {
    return {ErrorCode::kInvalidArgument, "door_height_m must be in (0, wall_height_m]"};
  }
  if (min_rooms < 4 || max_rooms > 6 || min_rooms > max_rooms) {
    return {ErrorCode::kInvalidArgument, "rooms must satisfy 4 <= min_rooms <= max_rooms <= 6"};
  }
  if (!positive(next_to_gap_m) || !positive(near_gap_m) || near_gap_m < next_to_gap_m) {
    return {ErrorCode::kInvalidArgument, "need 0 < next_to_gap_m <= near_gap_m"};
  }
  return Status::ok();
}

Expected<Scene> generateScene(std::uint64_t seed, const SceneGeneratorConfig& config) {
  if (Status s = config.validate(); !s) return s;
  Builder builder(seed, config);
  Scene scene = builder.build();
  if (Status s = scene.validate(); !s) {
    return Status{ErrorCode::kInternal, "generated scene is inconsistent: " + s.toString()};
  }
  return scene;
}

}  // namespace divnav::sim
