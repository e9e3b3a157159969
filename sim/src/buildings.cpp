#include "storey/sim/buildings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "draw.hpp"
#include "storey/core/angles.hpp"

namespace storey::sim {
namespace {

// Walls: outer ones this thick, partitions and corridor walls thinner.
constexpr double kOuter = 0.2, kInner = 0.12;
// The robot's clearances the plan keeps (SimOptions' robot: tracks 0.7 m long, 0.38 m apart):
// the points it turns on are this far from any wall, leaf or piece of furniture.
constexpr double kTurnClearance = 0.55;
// A ramp up to a split level: 1:12 to 1:8 (short rises may be steeper).
constexpr std::pair<double, double> kRampSlopeDeg = {4.76, 7.13};
constexpr const char* kMezzanine = "mezzanine";  // its level's id

std::string xy(double x, double y) {
  return fmt::format("({:.3f}, {:.3f})", x, y);
}

struct Room {
  double x0 = 0.0, x1 = 0.0;  // along the corridor
  bool north = true;          // which side of the corridor
  double door_x = 0.0;        // the corridor door's centre
  double centre_y = 0.0;      // where the survey turns inside it
};

// One storey's plan: the corridor's rooms on either side, east of the stair hall; the ground
// storey's east part may be a split level (the rooms east of `split_x`).
struct Storey {
  int index = 0;
  double z = 0.0;
  std::string level, split_level;
  std::vector<Room> rooms;
};

// Cuts [x0, x1] into rooms between min_w and max_w wide (the last two share what is left).
std::vector<double> cuts_along(Draw& draw, double x0, double x1, double min_w, double max_w) {
  std::vector<double> cuts{x0};
  double x = x0;
  while (x1 - x > max_w) {
    double w = draw.uniform(min_w, max_w);
    if (x1 - (x + w) < min_w) w = 0.5 * (x1 - x);
    x += w;
    cuts.push_back(x);
  }
  cuts.push_back(x1);
  return cuts;
}

class Generator {
 public:
  Generator(unsigned long long seed, const BuildingGeneratorOptions& o)
      : draw_(seed), seed_(seed), o_(o) {
    const int lo = std::clamp(o.min_storeys, 1, 4), hi = std::clamp(o.max_storeys, lo, 4);
    storeys_ = draw_.integer(lo, hi);
    width_ = draw_.uniform(16.0, 26.0);
    depth_ = draw_.uniform(10.0, 13.0);
    corridor_ = draw_.uniform(1.9, 2.4);
    yc_ = 0.5 * depth_ + draw_.uniform(-0.5, 0.5);
    height_ = draw_.uniform(2.8, 3.3);
    count_ = static_cast<int>(std::lround(height_ / 0.17));
    const double rise = height_ / count_;
    // The simulated robot climbs a riser at most 0.58 of its tread (ground_worlds.cpp).
    tread_ = std::max(draw_.uniform(0.27, 0.31), rise / 0.58 + 0.005);
    stair_width_ = draw_.uniform(1.0, 1.3);
    top_ = 1.6;
    foot_ = top_ + count_ * tread_;
    hall_end_ = foot_ + 1.5;  // the survey turns 0.6 m past the foot, 0.9 m from the rooms
    upper_band_ = depth_ - kOuter / 2 - 0.3 - stair_width_ / 2;
    lane_ = 0.5 * (yc_ + stair_width_ / 2 + upper_band_ - stair_width_ / 2);
    split_ = width_ - hall_end_ >= 8.0 && draw_.chance(o.split_level_chance);
    if (split_) {
      split_x_ = hall_end_ + draw_.uniform(4.0, width_ - hall_end_ - 4.0);
      split_rise_ = draw_.uniform(0.08, 0.20);
      // Its way up across the corridor: a ramp at 1:12 or a single step.
      ramp_ = draw_.chance(0.6);
      ramp_slope_deg_ = draw_.uniform(kRampSlopeDeg.first, kRampSlopeDeg.second);
      ramp_length_ = split_rise_ / std::tan(ramp_slope_deg_ * kRadiansPerDegree);
    }
    // Features added later draw from a stream of their own, so that a seed's building keeps
    // what it had before them.
    Draw more(seed ^ 0x9e3779b97f4a7c15ull);
    if (storeys_ >= 2 && more.chance(o.gallery_chance)) {
      // A void over the hall's south part, 1.2 m of floor from the stairs' band on the
      // corridor's line; a gallery 1.3 to 1.7 m wide between it and the south wall, the hall's
      // floor round it.
      const double gallery = more.uniform(1.3, 1.7);
      void_y0_ = kOuter / 2 + gallery;
      void_y1_ = yc_ - stair_width_ / 2 - 0.05 - 1.2;
      void_x0_ = more.uniform(1.0, 2.5);
      void_x1_ = foot_ - 0.05;
      const int top = more.integer(1, storeys_ - 1);
      glass_rails_ = more.chance(0.3);
      if (void_y1_ - void_y0_ >= 1.5 && void_x1_ - void_x0_ >= 2.0) gallery_top_ = top;
    }
    materials_floor_ = {"tiles", "carpet", "wood", "concrete"};
    materials_wall_ = {"plaster", "brick", "concrete"};
    // The mezzanine, from a stream of its own too: over the top storey's hall, west of a drawn
    // edge 1.8 to 3 m east of the landings, 2 to 4 risers below the next storey's height (where
    // no atrium opens that storey's floor). The hall rises 2.4 to 2.8 m above it.
    Draw mezz(seed ^ 0x2545f4914f6cdd1dull);
    const int top_storey = storeys_ - 1;
    if (mezz.chance(o.mezzanine_chance) && (top_storey == 0 || gallery_top_ < top_storey)) {
      mezzanine_ = true;
      mezz_count_ = count_ - mezz.integer(2, 4);
      mezz_rise_ = mezz_count_ * height_ / count_;
      mezz_x1_ = top_ + mezz.uniform(1.8, 3.0);
      mezz_hall_height_ = mezz_rise_ + mezz.uniform(2.4, 2.8);
      mezz_glass_ = mezz.chance(0.3);
      mezz_floor_material_ = mezz.pick(materials_floor_);
      mezz_wall_material_ = mezz.pick(materials_wall_);
    }
  }

  GeneratedBuilding run() {
    GeneratedBuilding out;
    out.storeys = storeys_;
    out.split_level = split_;
    const char* names[] = {"ground", "first", "second", "third"};
    for (int k = 0; k < storeys_; ++k) {
      Storey s;
      s.index = k;
      s.z = k * height_;
      s.level = names[k];
      if (k == 0 && split_) s.split_level = "split";
      plan_rooms(&s);
      out.rooms += static_cast<int>(s.rooms.size());
      plans_.push_back(std::move(s));
    }
    std::string& t = script_;
    t += fmt::format(
        "# A building made by `storey generate building --seed {}`: {} storey(s) {:.2f} m high, "
        "{:.1f} x {:.1f} m,\n# rooms either side of a corridor {:.2f} m wide, a stair hall at "
        "the west end{}.\n# The path `survey` visits every room, climbs to the top storey and "
        "comes back down.\n\n",
        seed_, storeys_, height_, width_, depth_, corridor_,
        split_ ? fmt::format(", and the ground storey's east part a split level {:.0f} cm up",
                             100.0 * split_rise_)
               : "");
    for (const Storey& s : plans_) {
      t += fmt::format("add level {} z={:.3f} height={:.3f}\n", s.level, s.z, height_);
      if (!s.split_level.empty())
        t += fmt::format("add level {} z={:.3f} height={:.3f}\n", s.split_level, split_rise_,
                         height_ - split_rise_);
    }
    if (mezzanine_)
      t += fmt::format("add level {} z={:.3f} height={:.3f}\n", kMezzanine,
                       plans_.back().z + mezz_rise_, mezz_hall_height_ - mezz_rise_);
    out.ramp = ramp_;
    out.gallery_storeys = gallery_top_;
    out.glass_parapet = gallery_top_ > 0 && glass_rails_;
    for (const Storey& s : plans_) write_storey(s);
    if (mezzanine_) write_mezzanine(&out);
    // Drawn after the storeys, so that a seed's storeys are those it gave before wings were.
    if (draw_.chance(o_.wing_chance)) write_wing(&out);
    write_survey(&out);
    out.closed_doors = closed_doors_;
    out.glass_walls = glass_walls_;
    out.script = std::move(script_);
    return out;
  }

 private:
  // The band of the hall the stair up from storey k climbs in: the corridor's line from the
  // ground storey, the hall's north part from the first, and so on in turn (a storey's stair up
  // beside the hole of the one from below).
  double band_of(int k) const { return k % 2 == 0 ? yc_ : upper_band_; }
  // The edges across a band of the hole over a stair climbing in it (5 cm clear of the stair).
  std::pair<double, double> hole_across(double band) const {
    return {band - stair_width_ / 2 - 0.05, band + stair_width_ / 2 + 0.05};
  }
  // Where the survey turns off a stair's head (on the landing) and short of its foot.
  double landing_x() const { return top_ - 0.6; }
  double past_x() const { return foot_ + 0.6; }

  const std::string& level_at(const Storey& s, double x) const {
    return !s.split_level.empty() && x >= split_x_ ? s.split_level : s.level;
  }

  void plan_rooms(Storey* s) {
    for (const bool north : {true, false}) {
      std::vector<double> cuts;
      const auto add = [&](double a, double b) {
        const std::vector<double> c = cuts_along(draw_, a, b, 3.2, 6.0);
        cuts.insert(cuts.end(), cuts.empty() ? c.begin() : c.begin() + 1, c.end());
      };
      if (!s->split_level.empty()) {
        add(hall_end_, split_x_);
        add(split_x_, width_);
      } else {
        add(hall_end_, width_);
      }
      for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        Room r;
        r.x0 = cuts[i];
        r.x1 = cuts[i + 1];
        r.north = north;
        // The corridor door anywhere along the room, its leaf (into the room, at a jamb) clear
        // of the partitions; in a south room clear of the leaf of a door in its west partition
        // too (that one 1 m from the corridor, swinging east into this room).
        // Beside a ramp, the door (and the survey's turn into the room) west of its foot.
        const double lo = r.x0 + (north ? 0.75 : 1.6);
        double hi = r.x1 - 0.75;
        if (ramp_ && !s->split_level.empty() && std::abs(r.x1 - split_x_) < 1e-9) {
          if (split_x_ - ramp_length_ - 1.05 >= lo)
            hi = std::min(hi, split_x_ - ramp_length_ - 1.05);
          else
            ramp_ = false;  // no room for it: a step
        }
        r.door_x = draw_.uniform(lo, hi);
        const double inner = north ? yc_ + corridor_ / 2 : yc_ - corridor_ / 2;
        const double outer = north ? depth_ - kOuter / 2 : kOuter / 2;
        r.centre_y = 0.5 * (inner + outer);
        s->rooms.push_back(r);
      }
    }
  }

  void wall(const std::string& id, const std::string& level, double x0, double y0, double x1,
            double y1, double thickness, const std::string& material, double height = 0.0,
            double base = 0.0) {
    script_ += fmt::format("add wall {} level={} from={} to={} thickness={:.2f} material={}{}{}\n",
                           id, level, xy(x0, y0), xy(x1, y1), thickness, material,
                           height > 0.0 ? fmt::format(" height={:.2f}", height) : "",
                           base > 0.0 ? fmt::format(" base={:.2f}", base) : "");
  }

  void write_storey(const Storey& s) {
    const int k = s.index;
    std::string& t = script_;
    const std::string wall_material = draw_.pick(materials_wall_);
    const double wall_height = height_;
    t += fmt::format("\n# ---- storey {} ({}, z = {:.2f} m) ----\n", k, s.level, s.z);
    // Floors: the ground storey's (and its split level's), or one with a hole over the stair
    // from the storey below.
    const std::string floor_material = draw_.pick(materials_floor_);
    const double east = s.split_level.empty() ? width_ : split_x_;
    if (k == 0) {
      t += fmt::format("add floor floor{} level={} points=[{}, {}, {}, {}] material={}\n", k,
                       s.level, xy(0, 0), xy(east, 0), xy(east, depth_), xy(0, depth_),
                       floor_material);
      if (!s.split_level.empty())
        t += fmt::format(
            "add floor floor{}_split level={} points=[{}, {}, {}, {}] thickness={:.3f} "
            "material={}\n",
            k, s.split_level, xy(split_x_, 0), xy(width_, 0), xy(width_, depth_),
            xy(split_x_, depth_), split_rise_ + 0.05, draw_.pick(materials_floor_));
    } else {
      const auto [h0, h1] = hole_across(band_of(k - 1));
      const bool atrium = k <= gallery_top_;
      t += fmt::format(
          "add floor floor{} level={} points=[{}, {}, {}, {}] holes=[[{}, {}, {}, {}]{}] "
          "material={}\n",
          k, s.level, xy(0, 0), xy(width_, 0), xy(width_, depth_), xy(0, depth_), xy(top_, h0),
          xy(foot_, h0), xy(foot_, h1), xy(top_, h1),
          atrium ? fmt::format(", [{}, {}, {}, {}]", xy(void_x0_, void_y0_), xy(void_x1_, void_y0_),
                               xy(void_x1_, void_y1_), xy(void_x0_, void_y1_))
                 : "",
          floor_material);
      if (atrium) {  // the gallery's parapet round the void, wood or glass
        const char* m = glass_rails_ ? "glass" : "wood";
        const double x0 = void_x0_ - 0.03, x1 = void_x1_ + 0.03;
        const double y0 = void_y0_ - 0.03, y1 = void_y1_ + 0.03;
        wall(fmt::format("gallery{}_s", k), s.level, x0, y0, x1, y0, 0.05, m, 1.0);
        wall(fmt::format("gallery{}_e", k), s.level, x1, y0, x1, y1, 0.05, m, 1.0);
        wall(fmt::format("gallery{}_n", k), s.level, x1, y1, x0, y1, 0.05, m, 1.0);
        wall(fmt::format("gallery{}_w", k), s.level, x0, y1, x0, y0, 0.05, m, 1.0);
      }
      // Rails round the hole (the robot drives beside them).
      wall(fmt::format("rail{}_n", k), s.level, top_, h1 + 0.03, foot_, h1 + 0.03, 0.05, "wood",
           1.0);
      wall(fmt::format("rail{}_s", k), s.level, top_, h0 - 0.03, foot_, h0 - 0.03, 0.05, "wood",
           1.0);
      wall(fmt::format("rail{}_e", k), s.level, foot_ + 0.03, h0 - 0.03, foot_ + 0.03, h1 + 0.03,
           0.05, "wood", 1.0);
    }
    // The stair up from this storey: from the hall's corridor line or its north part (storeys
    // in turn), climbing west to the landing.
    if (k + 1 < storeys_) {
      const double band = band_of(k);
      t += fmt::format(
          "add stairs stairs{}{} level={} to={} at={} yaw=180 count={} tread={:.3f} "
          "width={:.2f} material=concrete\n",
          k, k + 1, s.level, plans_[static_cast<std::size_t>(k + 1)].level, xy(foot_, band), count_,
          tread_, stair_width_);
    }
    // Outer walls, split where the split level begins.
    const auto outer = [&](const std::string& id, double x0, double y0, double x1, double y1,
                           const std::string& level) {
      const bool lower = !s.split_level.empty() && level == s.split_level;
      wall(id, level, x0, y0, x1, y1, kOuter, wall_material,
           lower ? wall_height - split_rise_ : wall_height);
    };
    const double inner_n = yc_ + corridor_ / 2, inner_s = yc_ - corridor_ / 2;
    // Under a mezzanine the outer walls end at its floor (above it they are its own): the west
    // wall, and the south and north ones as far as its edge, in pieces of their own.
    const bool under_mezzanine = mezzanine_ && k + 1 == storeys_;
    const double from_x = under_mezzanine ? mezz_x1_ : 0.0;
    if (under_mezzanine) {
      wall(fmt::format("w{}_west", k), s.level, 0, depth_, 0, 0, kOuter, wall_material, mezz_rise_);
      wall(fmt::format("w{}_south_hall", k), s.level, 0, 0, from_x, 0, kOuter, wall_material,
           mezz_rise_);
      wall(fmt::format("w{}_north_hall", k), s.level, 0, depth_, from_x, depth_, kOuter,
           wall_material, mezz_rise_);
    } else {
      outer(fmt::format("w{}_west", k), 0, depth_, 0, 0, s.level);
    }
    if (s.split_level.empty()) {
      outer(fmt::format("w{}_south", k), from_x, 0, width_, 0, s.level);
      outer(fmt::format("w{}_north", k), from_x, depth_, width_, depth_, s.level);
    } else {
      outer(fmt::format("w{}_south", k), from_x, 0, split_x_, 0, s.level);
      outer(fmt::format("w{}_north", k), from_x, depth_, split_x_, depth_, s.level);
      outer(fmt::format("w{}_south_split", k), split_x_, 0, width_, 0, s.split_level);
      outer(fmt::format("w{}_north_split", k), split_x_, depth_, width_, depth_, s.split_level);
    }
    outer(fmt::format("w{}_east", k), width_, 0, width_, depth_, level_at(s, width_));
    if (!s.split_level.empty() && ramp_)
      t += fmt::format("add ramp ramp{} level={} to={} at={} yaw=0 slope={:.2f}deg width={:.2f}\n",
                       k, s.level, s.split_level, xy(split_x_ - ramp_length_, yc_), ramp_slope_deg_,
                       corridor_ - kInner - 0.02);
    else if (!s.split_level.empty())
      t += fmt::format("add step step{} level={} to={} at={} yaw=0 width={:.2f}\n", k, s.level,
                       s.split_level, xy(split_x_, yc_), corridor_ - kInner - 0.02);
    // The corridor's walls, a piece per level, and the walls between the hall and the rooms.
    std::vector<std::pair<double, double>> pieces = {{hall_end_, east}};
    if (!s.split_level.empty()) pieces.push_back({split_x_, width_});
    for (std::size_t p = 0; p < pieces.size(); ++p) {
      const auto [a, b] = pieces[p];
      const std::string& level = level_at(s, a);
      const double height = level == s.level ? wall_height : wall_height - split_rise_;
      const std::string n_id = fmt::format("corridor{}_n{}", k, p);
      const std::string s_id = fmt::format("corridor{}_s{}", k, p);
      wall(n_id, level, a, inner_n, b, inner_n, kInner, wall_material, height);
      // The south wall runs east to west, so that its doors' leaves, like the north's, swing
      // into the rooms (to the wall's left).
      wall(s_id, level, b, inner_s, a, inner_s, kInner, wall_material, height);
      for (const Room& r : s.rooms) {
        if (r.x0 < a - 1e-9 || r.x1 > b + 1e-9) continue;
        const std::string id = fmt::format("door{}_{}{}", k, r.north ? "n" : "s",
                                           static_cast<int>(std::lround(r.x0 * 10)));
        t += fmt::format("add door {} wall={} offset={:.3f} width=0.9 open=90\n", id,
                         r.north ? n_id : s_id, r.north ? r.door_x - a : b - r.door_x);
      }
    }
    wall(fmt::format("hall{}_n", k), s.level, hall_end_, inner_n, hall_end_, depth_, kInner,
         wall_material, wall_height);
    wall(fmt::format("hall{}_s", k), s.level, hall_end_, 0, hall_end_, inner_s, kInner,
         wall_material, wall_height);
    // Partitions between rooms; some with a second door 1 m from the partition's far end (its
    // leaf into the room to the east, away from the survey's line and the furniture there),
    // open or closed.
    for (const Room& r : s.rooms) {
      if (r.x1 >= width_ - 1e-9) continue;
      const std::string& level = level_at(s, r.x1 - 0.01);
      const bool at_split = !s.split_level.empty() && std::abs(r.x1 - split_x_) < 1e-9;
      const double height = level == s.level && !at_split ? wall_height : wall_height - split_rise_;
      const std::string id = fmt::format("part{}_{}{}", k, r.north ? "n" : "s",
                                         static_cast<int>(std::lround(r.x1 * 10)));
      const std::string& part_level = at_split ? s.split_level : level;
      const double y0 = r.north ? inner_n : kOuter / 2, y1 = r.north ? depth_ : inner_s;
      // Some partitions glass (the laser sees through; the robot does not drive through).
      if (!at_split && draw_.chance(0.15)) {
        wall(id, part_level, r.x1, y0, r.x1, y1, 0.04, "glass", height);
        ++glass_walls_;
        continue;
      }
      wall(id, part_level, r.x1, y0, r.x1, y1, kInner, wall_material, height);
      if (!at_split && draw_.chance(0.4)) {
        const bool closed = draw_.chance(0.5);
        if (closed) ++closed_doors_;
        const double offset = (y1 - y0) - 1.0;
        t += fmt::format("add door {}_door wall={} offset={:.3f} width=0.9 open={}\n", id, id,
                         offset, closed ? 0 : -90);
      }
    }
    // Furniture against the outer wall in the west part of a room, a column in a wide one,
    // windows in the outer walls.
    for (const Room& r : s.rooms) {
      const std::string& level = level_at(s, 0.5 * (r.x0 + r.x1));
      const int tag = static_cast<int>(std::lround(r.x0 * 10));
      const char* side = r.north ? "n" : "s";
      if (draw_.chance(0.75)) {
        struct Piece {
          const char* kind;
          double w, d;
        };
        const std::vector<Piece> furniture = {
            {"desk", 1.6, 0.8}, {"cabinet", 0.8, 0.45}, {"shelf", 0.9, 0.35}, {"table", 1.2, 0.8}};
        const Piece& p = draw_.pick(furniture);
        // In the room's west corner, else its east one, clear of the survey's line into the
        // room (door_x) by the turning clearance.
        double cx = r.x0 + kInner / 2 + 0.05 + p.w / 2;
        if (cx + p.w / 2 > r.door_x - kTurnClearance) cx = r.x1 - kInner / 2 - 0.05 - p.w / 2;
        if (cx + p.w / 2 <= r.door_x - kTurnClearance ||
            cx - p.w / 2 >= r.door_x + kTurnClearance) {
          const double cy =
              r.north ? depth_ - kOuter / 2 - 0.03 - p.d / 2 : kOuter / 2 + 0.03 + p.d / 2;
          t += fmt::format("add {} {}{}_{}{} level={} at={} yaw={}\n", p.kind, p.kind, k, side, tag,
                           level, xy(cx, cy), r.north ? 180 : 0);
        }
      }
      // A column 0.9 m from a partition, on the side away from the survey's line into the room.
      if (r.x1 - r.x0 >= 4.5 && draw_.chance(0.4)) {
        const double cx = r.door_x - r.x0 > r.x1 - r.door_x ? r.x0 + 0.9 : r.x1 - 0.9;
        if (std::abs(cx - r.door_x) >= 0.15 + kTurnClearance + 0.2)
          t += fmt::format("add column col{}_{}{} level={} at={} radius=0.15\n", k, side, tag,
                           level, xy(cx, r.centre_y));
      }
      if (draw_.chance(0.5)) {
        const bool on_split = !s.split_level.empty() && r.x0 >= split_x_ - 1e-9;
        const double a = on_split ? split_x_ : from_x;
        const std::string wall_id =
            fmt::format("w{}_{}{}", k, r.north ? "north" : "south", on_split ? "_split" : "");
        t += fmt::format("add window win{}_{}{} wall={} offset={:.3f} width=1.2 sill=0.9\n", k,
                         side, tag, wall_id, 0.5 * (r.x0 + r.x1) - a);
      }
    }
  }

  // Where the mezzanine's stair (on the band a stair up from the top storey would climb) starts.
  double mezzanine_foot() const { return top_ + mezz_count_ * tread_; }

  // The mezzanine over the top storey's hall (drawn in the constructor): its floor west of
  // mezz_x1_, notched for its stair, which climbs west to the landings' line like the storeys'
  // stairs; its walls above the storey's (which end at its floor); a 1 m parapet (wood or glass)
  // along its open edge and rails along the notch; a column under its south-east corner (and, in
  // a building of one storey, where no stair band is beside it, its north-east one); the hall's
  // other walls raised above the storey's.
  void write_mezzanine(GeneratedBuilding* out) {
    const Storey& s = plans_.back();
    const int k = s.index;
    const double band = band_of(k), x1 = mezz_x1_;
    const auto [h0, h1] = hole_across(band);
    std::string& t = script_;
    t += fmt::format(
        "\n# ---- a mezzanine {:.2f} m over the {} storey's stair hall, west of x = {:.2f} m; the "
        "hall {:.2f} m high ----\n",
        mezz_rise_, s.level, x1, mezz_hall_height_);
    // Its own walls round it, where the storey's end (write_storey), to the hall's height; the
    // hall's other walls raised above the storey's.
    const std::string& m = mezz_wall_material_;
    const double own = mezz_hall_height_ - mezz_rise_;
    wall("mezzanine_w", kMezzanine, 0, depth_, 0, 0, kOuter, m, own);
    wall("mezzanine_s", kMezzanine, 0, 0, x1, 0, kOuter, m, own);
    wall("mezzanine_n", kMezzanine, x1, depth_, 0, depth_, kOuter, m, own);
    const double base = height_, raise = mezz_hall_height_ - height_;
    wall(fmt::format("hall{}_high_s", k), s.level, x1, 0, hall_end_, 0, kOuter, m, raise, base);
    wall(fmt::format("hall{}_high_n", k), s.level, hall_end_, depth_, x1, depth_, kOuter, m, raise,
         base);
    wall(fmt::format("hall{}_high_e", k), s.level, hall_end_, 0, hall_end_, depth_, kInner, m,
         raise, base);
    t += fmt::format(
        "add stairs stairs{}_mezzanine level={} to={} at={} yaw=180 count={} tread={:.3f} "
        "width={:.2f} material=concrete\n",
        k, s.level, kMezzanine, xy(mezzanine_foot(), band), mezz_count_, tread_, stair_width_);
    t += fmt::format(
        "add floor floor_mezzanine level={} points=[{}, {}, {}, {}, {}, {}, {}, {}] "
        "material={}\n",
        kMezzanine, xy(0, 0), xy(x1, 0), xy(x1, h0), xy(top_, h0), xy(top_, h1), xy(x1, h1),
        xy(x1, depth_), xy(0, depth_), mezz_floor_material_);
    const char* rail = mezz_glass_ ? "glass" : "wood";
    const double edge = x1 + 0.03;
    wall("mezzanine_edge_s", kMezzanine, edge, kOuter / 2, edge, h0 - 0.03, 0.05, rail, 1.0);
    wall("mezzanine_rail_s", kMezzanine, edge, h0 - 0.03, top_, h0 - 0.03, 0.05, rail, 1.0);
    wall("mezzanine_rail_n", kMezzanine, top_, h1 + 0.03, edge, h1 + 0.03, 0.05, rail, 1.0);
    wall("mezzanine_edge_n", kMezzanine, edge, h1 + 0.03, edge, depth_ - kOuter / 2, 0.05, rail,
         1.0);
    const auto column = [&](const char* id, double y) {
      t += fmt::format("add column {} level={} at={} radius=0.15 height={:.3f}\n", id, s.level,
                       xy(x1 - 0.15, y), mezz_rise_ - 0.1);
    };
    column("mezzanine_col_s", kOuter / 2 + 0.35);
    if (storeys_ == 1) column("mezzanine_col_n", depth_ - kOuter / 2 - 0.35);
    out->mezzanine = true;
    out->mezzanine_rise = mezz_rise_;
    out->mezzanine_glass_parapet = mezz_glass_;
  }

  // The survey's visit to the mezzanine, from the top storey's corridor: in a building of one
  // storey first the hall under it (its south and north parts, to 1.2 m from the west wall);
  // up its stair, along its south part (and its north one where the stair splits it) to 0.7 m
  // from its edge and back, and down again to the corridor's line east of the stairs.
  template <typename Go>
  void mezzanine_visit(const Go& go) const {
    const double band = band_of(storeys_ - 1);
    const double landing = landing_x(), past = past_x(), past_m = mezzanine_foot() + 0.6;
    const auto [h0, h1] = hole_across(band);
    const double south = 0.5 * (kOuter / 2 + h0), north = 0.5 * (h1 + depth_ - kOuter / 2);
    if (storeys_ == 1) {
      go(hall_end_ + 0.4, yc_);
      go(past_m, yc_);
      for (const double y : {south, north}) {
        go(past_m, y);
        go(1.2, y);
        go(past_m, y);
      }
    } else {
      go(past, yc_);
      if (band != yc_) {
        go(past, lane_);
        go(past_m, lane_);
      }
    }
    go(past_m, band);
    go(landing, band);  // up
    const double east = mezz_x1_ - 0.7;
    go(landing, south);
    go(east, south);
    go(landing, south);
    if (band == yc_) {
      go(landing, north);
      go(east, north);
      go(landing, north);
    }
    go(landing, band);
    go(past_m, band);  // down
    if (band != yc_) {
      go(past_m, lane_);
      go(past, lane_);
      go(past, yc_);
    }
  }

  // A wing off the ground storey's east wall, its axis slanted 15 to 45 deg from the corridor's
  // (north or south), entered by a door at the corridor's end: side walls from the east wall,
  // the far end across the axis, curved (an arc of straight pieces about 0.6 m long) or
  // straight, a window in its longer side. One storey high, on the level of the storey's east.
  void write_wing(GeneratedBuilding* out) {
    const Storey& s = plans_.front();
    const std::string& level = level_at(s, width_);
    const bool lower = level != s.level;
    const double angle = draw_.uniform(15.0, 45.0) * (draw_.chance(0.5) ? 1.0 : -1.0);
    const double a = draw_.uniform(1.8, 2.6);  // half its opening along the east wall
    const double theta = angle * kRadiansPerDegree;
    const double length = draw_.uniform(5.0, 8.0);
    const bool curved = draw_.chance(0.6);
    const double half = a * std::cos(theta);  // half its width across the axis
    const double sagitta = curved ? draw_.uniform(0.5, std::min(1.5, half)) : 0.0;
    const std::pair<double, double> u{std::cos(theta), std::sin(theta)}, n{-u.second, u.first};
    // A point of the wing's frame: t along the axis, r across it (north of it for r > 0).
    const auto at = [&](double t, double r) {
      return std::pair<double, double>{width_ + t * u.first + r * n.first,
                                       yc_ + t * u.second + r * n.second};
    };
    const double height = lower ? height_ - split_rise_ : height_;
    const std::string material = draw_.pick(materials_wall_);
    // The side walls start on the east wall's line: at t = +-a sin(theta).
    const auto north0 = at(a * std::sin(theta), half), south0 = at(-a * std::sin(theta), -half);
    const auto north1 = at(length, half), south1 = at(length, -half);
    std::vector<std::pair<double, double>> end;  // the far end, south to north
    if (curved) {
      const double radius = (half * half + sagitta * sagitta) / (2.0 * sagitta);
      const double phi = std::asin(half / radius);
      const int pieces = std::max(3, static_cast<int>(std::ceil(2.0 * phi * radius / 0.6)));
      for (int i = 0; i <= pieces; ++i) {
        const double f = -phi + 2.0 * phi * i / pieces;
        end.push_back(at(length + sagitta - radius + radius * std::cos(f), radius * std::sin(f)));
      }
    } else {
      end = {south1, north1};
    }
    std::string& t = script_;
    t += fmt::format(
        "\n# ---- a wing {:.0f} deg off the corridor's line, {:.1f} m long, its end {} ----\n",
        angle, length, curved ? fmt::format("curved ({:.2f} m deep)", sagitta) : "straight");
    std::string points = xy(width_, yc_ - a);
    for (const auto& p : end) points += ", " + xy(p.first, p.second);
    points += ", " + xy(width_, yc_ + a);
    t += fmt::format("add floor wing_floor level={} points=[{}]{} material={}\n", level, points,
                     lower ? fmt::format(" thickness={:.3f}", split_rise_ + 0.05) : "",
                     draw_.pick(materials_floor_));
    wall("wing_s", level, south0.first, south0.second, south1.first, south1.second, kOuter,
         material, height);
    wall("wing_n", level, north1.first, north1.second, north0.first, north0.second, kOuter,
         material, height);
    for (std::size_t i = 0; i + 1 < end.size(); ++i)
      wall(curved ? fmt::format("wing_end{}", i) : "wing_end", level, end[i].first, end[i].second,
           end[i + 1].first, end[i + 1].second, kOuter, material, height);
    // The door from the corridor, 1.2 m wide, its leaf into the wing on the side the survey
    // turns away from (into the corridor it would close the way into the rooms at its end).
    t += fmt::format("add door wing_door wall=w0_east offset={:.3f} width=1.2 open=-90{}\n", yc_,
                     angle < 0.0 ? " hinge=end" : "");
    const bool north_longer = angle < 0.0;  // the side that starts further back
    t += fmt::format("add window wing_window wall={} offset={:.3f} width=1.2 sill=0.9\n",
                     north_longer ? "wing_n" : "wing_s",
                     0.5 * (length + a * std::abs(std::sin(theta))));
    wing_ = true;
    wing_length_ = length;
    wing_u_ = u;
    out->wing = true;
    out->wing_angle_deg = angle;
    out->curved_walls = curved ? static_cast<int>(end.size()) - 1 : 0;
  }

  // The survey: along the ground storey's corridor and into every room (the hall too), up each
  // stair to the top storey, and back down, the ground storey's corridor again at the end.
  void write_survey(GeneratedBuilding* out) {
    std::vector<std::pair<double, double>> p;
    const auto go = [&](double x, double y) {
      if (p.empty() || std::hypot(x - p.back().first, y - p.back().second) > 1e-3)
        p.push_back({x, y});
    };
    const auto rooms = [&](const Storey& s) {
      go(width_ - 1.0, yc_);
      if (wing_ && s.index == 0) {  // through the wing's door, to 0.8 m from its end, and back
        go(width_ + 0.75, yc_);
        go(width_ + (wing_length_ - 0.8) * wing_u_.first,
           yc_ + (wing_length_ - 0.8) * wing_u_.second);
        go(width_ + 0.75, yc_);
        go(width_ - 1.0, yc_);
      }
      std::vector<Room> order = s.rooms;
      std::sort(order.begin(), order.end(),
                [](const Room& a, const Room& b) { return a.door_x > b.door_x; });
      for (const Room& r : order) {
        go(r.door_x, yc_);
        go(r.door_x, r.centre_y);
        go(r.door_x, yc_);
      }
    };
    const double landing = landing_x(), past = past_x();
    go(hall_end_ + 0.4, yc_);
    // With no stairs in it, the hall is a room like the others: into it, to 1.5 m from its west
    // wall, and back (a building of more storeys crosses it to the stairs; one with a mezzanine
    // drives under it after the rooms).
    if (storeys_ == 1 && !mezzanine_) {
      go(1.5, yc_);
      go(hall_end_ + 0.4, yc_);
    }
    for (int k = 0; k < storeys_; ++k) {
      const Storey& s = plans_[static_cast<std::size_t>(k)];
      if (k > 0) {
        // Off the landing by the lane between the stairs, round the hole's east rail.
        const double band = band_of(k - 1);
        go(landing, band);
        go(landing, lane_);
        go(past, lane_);
        go(past, yc_);
        if (k <= gallery_top_) {  // round the void's east and south sides, and back
          const double y = 0.5 * (kOuter / 2 + void_y0_);
          go(past, y);
          go(void_x0_ + 0.6, y);
          go(past, y);
          go(past, yc_);
        }
      }
      rooms(s);
      if (k + 1 == storeys_ && mezzanine_) mezzanine_visit(go);
      if (k + 1 < storeys_) {
        const double band = band_of(k);
        go(past, yc_);
        if (band != yc_) {
          go(past, lane_);
          go(past, band);
        }
        go(landing, band);  // up
      }
    }
    // Down again, storey by storey, the corridor of each in passing.
    for (int k = storeys_ - 1; k > 0; --k) {
      const double band = band_of(k - 1);
      go(past, yc_);
      go(past, lane_);
      go(landing, lane_);
      go(landing, band);
      go(past, band);  // down
      if (band != yc_) go(past, lane_);
      go(past, yc_);
      go(0.5 * (hall_end_ + width_), yc_);
    }
    go(width_ - 1.0, yc_);
    script_ += "\nnavigate path survey level=ground speed=0.4 points=[\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i > 0)
        out->survey_length +=
            std::hypot(p[i].first - p[i - 1].first, p[i].second - p[i - 1].second);
      script_ += "  " + xy(p[i].first, p[i].second) + ",\n";
    }
    script_ += "]\n";
  }

  Draw draw_;
  unsigned long long seed_;
  BuildingGeneratorOptions o_;
  // The atrium: a void over the hall's south part in the floors of storeys 1 to gallery_top_
  // (0: none), railed, the gallery between it and the south wall.
  int gallery_top_ = 0;
  double void_x0_ = 0, void_x1_ = 0, void_y0_ = 0, void_y1_ = 0;
  bool glass_rails_ = false;
  // The mezzanine (write_mezzanine): mezz_rise_ over the top storey, west of mezz_x1_.
  bool mezzanine_ = false, mezz_glass_ = false;
  int mezz_count_ = 0;
  double mezz_rise_ = 0.0, mezz_x1_ = 0.0, mezz_hall_height_ = 0.0;
  std::string mezz_floor_material_, mezz_wall_material_;
  // The slanted wing (write_wing): its axis from (width_, yc_) along wing_u_.
  bool wing_ = false;
  double wing_length_ = 0.0;
  std::pair<double, double> wing_u_{1.0, 0.0};
  int storeys_ = 1, count_ = 0, closed_doors_ = 0;
  double width_ = 0, depth_ = 0, corridor_ = 0, yc_ = 0, height_ = 0, tread_ = 0;
  double stair_width_ = 0, top_ = 0, foot_ = 0, hall_end_ = 0, upper_band_ = 0, lane_ = 0;
  bool split_ = false, ramp_ = false;
  double ramp_length_ = 0.0, ramp_slope_deg_ = 0.0;
  int glass_walls_ = 0;
  double split_x_ = 0, split_rise_ = 0;
  std::vector<std::string> materials_floor_, materials_wall_;
  std::vector<Storey> plans_;
  std::string script_;
};

}  // namespace

GeneratedBuilding generate_building(unsigned long long seed,
                                    const BuildingGeneratorOptions& options) {
  return Generator(seed, options).run();
}

}  // namespace storey::sim
