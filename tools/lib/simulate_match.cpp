// The synthetic match (tools/lib/simulate.h): players with intent (chase, press, position,
// dribble, pass, shoot), a ball with rolling, bouncing and spin, and procedural locomotion whose
// gait follows the root speed with feet planted on the ground (two-bone leg IK onto fixed plants).
#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "rigstream/pose.h"
#include "simulate.h"

namespace rigstream {
namespace tools {
namespace sim {
namespace {

namespace P = rigstream::pose;
using glm::dquat;
using glm::dvec2;
using glm::dvec3;

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfLength = 52.5, kHalfWidth = 34.0;  // pitch, metres
constexpr double kGoalHalfWidth = 3.66, kGoalHeight = 2.44;
constexpr double kBallRadius = 0.11, kGravity = 9.81;
constexpr double kSole = 0.025;                           // toe base height when planted
constexpr double kMaxDrop = 0.15;                         // most the pelvis lowers below standing
const dvec3 kUp(0, 1, 0);

// splitmix64: small, fast and the same on every platform.
struct Random {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
  double range(double a, double b) { return a + (b - a) * uniform(); }
};

double clampd(double v, double lo, double hi) { return std::min(hi, std::max(lo, v)); }
double smooth(double t) { t = clampd(t, 0, 1); return t * t * (3 - 2 * t); }
double wrap_angle(double a) { return std::remainder(a, 2 * kPi); }
dquat yaw_q(double yaw) { return glm::angleAxis(yaw, kUp); }
dvec3 forward_of(double yaw) { return dvec3(std::sin(yaw), 0, std::cos(yaw)); }
dvec3 left_of(double yaw) { return dvec3(std::cos(yaw), 0, -std::sin(yaw)); }
dvec3 flat(const dvec2& v, double y = 0) { return dvec3(v.x, y, v.y); }
dvec2 xz(const dvec3& v) { return dvec2(v.x, v.z); }

// A frame with +Y along `y` and +X as close to `x_hint` as orthogonality allows.
dquat frame_from(const dvec3& y_axis, const dvec3& x_hint, const dvec3& fallback) {
  const dvec3 y = glm::normalize(y_axis);
  dvec3 x = x_hint - glm::dot(x_hint, y) * y;
  if (glm::length(x) < 1e-6) x = fallback - glm::dot(fallback, y) * y;
  x = glm::normalize(x);
  return glm::normalize(glm::quat_cast(glm::dmat3(x, y, glm::cross(x, y))));
}

struct Foot {
  bool planted = true;
  dvec3 toe{0.0};     // toe base (planted: fixed on the ground); GLM does not zero-initialise
  double yaw = 0;
  dvec3 lift_toe{0.0};  // where the swing started
  double lift_yaw = 0;
  double swing = 0;       // swing progress 0..1 (not planted)
  dvec3 land{0.0};        // where the swing comes down
  double swing_rate = 0;  // progress per second, fixed at lift-off
  bool was_stance = true; // its phase was in stance last frame (lift-off on the transition)
};

struct Player {
  int team = 0;
  dvec2 base{0.0};             // formation spot, attacking towards +x for team 0
  bool keeper = false;
  dvec2 pos{0.0}, vel{0.0};
  double yaw = 0;
  double top_speed = 7;
  double phase = 0;            // stride phase, 0..1: right foot lands at 0, left at 0.5
  Foot feet[2];                // 0 right, 1 left
  double len[P::kJointCount];
  float len_out[P::kJointCount];  // the same as written to boneLen
  double off[P::kOffsetCount][3];
  double pelvis_y = 1;
  double cooldown = 0;         // seconds before it may touch the ball again
  dvec2 target{0.0};
  double want_speed = 0;
  RigState state;
  float prev_rot[80];
  bool has_prev = false;
};

struct Ball {
  dvec3 pos{0, kBallRadius, 0}, vel{0, 0, 0}, spin{0, 0, 0};
  dquat orientation{1, 0, 0, 0};
  RigState state;
};

}  // namespace

struct Match::Impl {
  Options options;
  Random rng;
  double dt;
  uint64_t frame = 0;
  std::vector<Player> players;
  Ball ball;
  int owner = -1;              // player in possession, -1 free
  int receiver = -1;           // intended receiver of the last pass
  double decision_timer = 0;

  explicit Impl(const Options& o) : options(o), rng{o.seed * 0x2545F4914F6CDD1Dull + 1}, dt(1.0 / o.fps) {
    setup_players();
  }

  // ---- set-up ----
  void setup_players() {
    const uint32_t n = options.players;
    const uint32_t home = (n + 1) / 2;
    for (uint32_t i = 0; i < n; ++i) {
      Player p;
      p.team = i < home ? 0 : 1;
      const uint32_t index = p.team == 0 ? i : i - home;
      const uint32_t team_size = p.team == 0 ? home : n - home;
      p.base = formation_spot(index, team_size);
      p.keeper = index == 0 && team_size >= 4;  // tiny teams play without a keeper
      const double size = rng.range(0.94, 1.06);  // 1.70 .. 1.92 m
      for (int j = 0; j < P::kJointCount; ++j) {
        p.len[j] = P::kDefaultBoneLength[j] * size;
        p.len_out[j] = float(p.len[j]);
      }
      for (int k = 0; k < P::kOffsetCount; ++k)
        for (int c = 0; c < 3; ++c) p.off[k][c] = P::kDefaultOffset[k][c] * size;
      p.top_speed = p.keeper ? 5.5 : rng.range(6.8, 8.0);
      const double side = p.team == 0 ? 1.0 : -1.0;
      p.pos = dvec2(side * p.base.x, side * p.base.y) + dvec2(rng.range(-1, 1), rng.range(-1, 1));
      p.yaw = p.team == 0 ? kPi / 2 : -kPi / 2;  // face the other goal
      p.phase = rng.uniform();
      p.pelvis_y = standing_height(p);
      for (int k = 0; k < 2; ++k) {
        p.feet[k].toe = neutral_toe(p, k, p.pos, p.yaw);
        p.feet[k].yaw = p.yaw;
      }
      players.push_back(p);
    }
    if (!players.empty()) {  // kick-off: the nearest home player starts with the ball
      owner = 0;
      double best = 1e9;
      for (size_t i = 0; i < players.size(); ++i) {
        const double d = glm::length(players[i].pos);
        if (players[i].team == 0 && d < best) { best = d; owner = static_cast<int>(i); }
      }
    }
  }

  // A 4-4-2 style grid for any team size: keeper, then lines of up to four.
  static dvec2 formation_spot(uint32_t index, uint32_t team_size) {
    if (index == 0) return dvec2(-kHalfLength + 3, 0);
    const uint32_t outfield = team_size - 1;
    const uint32_t k = index - 1;
    const uint32_t lines = std::max(1u, (outfield + 3) / 4);
    const uint32_t line = std::min(lines - 1, k / 4);
    const uint32_t in_line = line + 1 < lines ? 4 : outfield - 4 * (lines - 1);
    const uint32_t slot = k - 4 * line;
    const double x = -35 + 33.0 * (lines > 1 ? double(line) / double(lines - 1) : 0.5);
    const double z = in_line > 1 ? -24 + 48.0 * double(slot) / double(in_line - 1) : 0;
    return dvec2(x, z);
  }

  static double standing_height(const Player& p) {
    const double ankle = kSole + p.len[P::kRAnkle] * std::cos(7 * kPi / 18);
    return ankle + p.len[P::kRHip] + p.len[P::kRKnee] - p.off[0][1] - 0.015;
  }

  // Where a foot's toe base rests when the body stands at `pos` facing `yaw`.
  static dvec3 neutral_toe(const Player& p, int side, const dvec2& pos, double yaw) {
    const double lateral = (side == 0 ? -1 : 1) * std::fabs(p.off[0][0]) * 0.95;
    const double ahead = p.len[P::kRAnkle] * std::sin(7 * kPi / 18);
    return flat(pos, kSole) + lateral * left_of(yaw) + ahead * forward_of(yaw);
  }

  // ---- intent ----
  dvec2 attack_dir(const Player& p) const { return dvec2(p.team == 0 ? 1 : -1, 0); }
  dvec2 goal_of_opponent(const Player& p) const { return dvec2(p.team == 0 ? kHalfLength : -kHalfLength, 0); }

  int nearest(int team, const dvec2& at, bool allow_keeper, int exclude = -1) const {
    int best = -1;
    double best_d = 1e18;
    for (size_t i = 0; i < players.size(); ++i) {
      const Player& p = players[i];
      if (p.team != team || static_cast<int>(i) == exclude || (p.keeper && !allow_keeper)) continue;
      const double d = glm::length(p.pos - at);
      if (d < best_d) { best_d = d; best = static_cast<int>(i); }
    }
    return best;
  }

  void plan() {
    const dvec2 b = xz(ball.pos);
    const dvec2 ball_ahead = b + xz(ball.vel) * 0.4;
    const int owner_team = owner >= 0 ? players[owner].team : -1;
    int chaser[2] = {-1, -1};
    for (int t = 0; t < 2; ++t) {
      if (t == owner_team) continue;
      const bool near_own_goal = std::fabs(b.x - (t == 0 ? -kHalfLength : kHalfLength)) < 16 && std::fabs(b.y) < 20;
      chaser[t] = (receiver >= 0 && players[receiver].team == t && owner < 0) ? receiver : nearest(t, ball_ahead, near_own_goal);
    }
    for (size_t i = 0; i < players.size(); ++i) {
      Player& p = players[i];
      const int id = static_cast<int>(i);
      if (id == owner) {
        dribble_target(p);
      } else if (id == chaser[p.team]) {
        p.target = ball_ahead;
        p.want_speed = p.top_speed;
      } else {
        formation_target(p, b, owner_team);
      }
    }
  }

  void dribble_target(Player& p) {
    dvec2 to_goal = goal_of_opponent(p) - p.pos;
    dvec2 dir = glm::normalize(to_goal);
    // veer away from the nearest opponent
    const int opp = nearest(1 - p.team, p.pos, true);
    if (opp >= 0) {
      const dvec2 away = p.pos - players[opp].pos;
      const double d = glm::length(away);
      if (d < 6 && d > 1e-6) dir = glm::normalize(dir + (away / d) * (0.8 * (6 - d) / 6));
    }
    p.target = xz(ball.pos) + dir * 0.8;
    p.want_speed = std::min(p.top_speed * 0.75, 5.5);
  }

  void formation_target(Player& p, const dvec2& b, int owner_team) {
    const double side = p.team == 0 ? 1.0 : -1.0;
    dvec2 spot(side * p.base.x, side * p.base.y);
    if (p.keeper) {
      spot = dvec2(side * (-kHalfLength + 2.5), clampd(b.y * 0.15, -3, 3));
    } else {
      // attackers push up (the front line most), defenders drop off
      const double push = owner_team == p.team ? 16.0 + 0.3 * (p.base.x + 35) : (owner_team >= 0 ? -7.0 : 0.0);
      spot.x = clampd(side * p.base.x * 0.75 + b.x * 0.55 + side * push, -kHalfLength + 8, kHalfLength - 6);
      spot.y = clampd(side * p.base.y * 0.85 + b.y * 0.3, -kHalfWidth + 2, kHalfWidth - 2);
      if (owner_team >= 0 && owner_team != p.team && owner >= 0) {
        // the nearest defender presses the ball carrier from the goal side
        if (nearest(p.team, players[owner].pos, false) == static_cast<int>(&p - players.data())) {
          const dvec2 own_goal(p.team == 0 ? -kHalfLength : kHalfLength, 0);
          // jockey goal-side at arm's length; the tackle comes when the carrier runs into it
          spot = players[owner].pos + glm::normalize(own_goal - players[owner].pos) * 2.2;
          p.target = spot;
          p.want_speed = p.top_speed * 0.7;
          return;
        }
      }
    }
    p.target = spot;
    const double d = glm::length(spot - p.pos);
    p.want_speed = std::min(d > 15 ? p.top_speed * 0.8 : 4.5, d * 0.9);
  }

  // ---- the ball carrier's decisions ----
  void decide() {
    decision_timer -= dt;
    if (owner < 0 || decision_timer > 0) return;
    decision_timer = 0.3;
    Player& p = players[owner];
    if (glm::length(xz(ball.pos) - p.pos) > 1.8) return;  // only with the ball close
    const double to_goal = glm::length(goal_of_opponent(p) - p.pos);
    const int opp = nearest(1 - p.team, p.pos, true);
    const double pressure = opp >= 0 ? glm::length(players[opp].pos - p.pos) : 1e9;
    if (to_goal < 40 && rng.uniform() < 0.05 + 0.8 * (40 - to_goal) / 40) return shoot(p);
    const double chance = p.keeper ? 0.9 : (pressure < 1.8 ? 0.4 : 0.06);
    if (rng.uniform() < chance) pass(p);
  }

  void kick(Player& p, const dvec3& velocity, const dvec3& spin) {
    ball.vel = velocity;
    ball.spin = spin;
    p.cooldown = 0.6;
    owner = -1;
  }

  void shoot(Player& p) {
    const dvec2 goal = goal_of_opponent(p) + dvec2(0, rng.range(-kGoalHalfWidth + 0.5, kGoalHalfWidth - 0.5));
    const dvec2 dir = glm::normalize(goal - xz(ball.pos));
    const double speed = rng.range(18, 26);
    const dvec3 v = flat(dir * speed, rng.range(1.0, 5.0));
    kick(p, v, dvec3(0, rng.range(-8, 8), 0) + glm::cross(glm::normalize(v), kUp) * 6.0);
    receiver = -1;
  }

  void pass(Player& p) {
    int best = -1;
    double best_score = -1e18;
    for (size_t i = 0; i < players.size(); ++i) {
      const Player& m = players[i];
      if (m.team != p.team || &m == &p) continue;
      const double d = glm::length(m.pos - p.pos);
      if (d < 6 || d > 45) continue;
      const int opp = nearest(1 - p.team, m.pos, true);
      const double open = opp >= 0 ? std::min(8.0, glm::length(players[opp].pos - m.pos)) : 8.0;
      const double progress = glm::dot(m.pos - p.pos, attack_dir(p));
      const double score = progress * 1.0 + open * 1.5 - d * 0.1 + rng.range(0, 4) - (m.keeper ? 15 : 0);
      if (score > best_score) { best_score = score; best = static_cast<int>(i); }
    }
    if (best < 0) return;
    const Player& m = players[best];
    const double d = glm::length(m.pos - p.pos);
    const bool lofted = d > 28;
    const double speed = lofted ? clampd(0.45 * d + 6, 14, 24) : clampd(6 + 0.6 * d, 9, 20);
    const dvec2 lead = m.pos + m.vel * (d / speed);
    const dvec2 dir = glm::normalize(lead - xz(ball.pos));
    const double flight = d / speed;
    const double vy = lofted ? 0.5 * kGravity * flight * 0.8 : 0.0;
    const dvec3 v = flat(dir * speed, vy);
    kick(p, v, lofted ? glm::cross(glm::normalize(v), kUp) * -8.0 : dvec3(0));
    receiver = best;
  }

  // Possession: touches, receptions and tackles.
  void contest() {
    const dvec2 b = xz(ball.pos);
    if (owner >= 0 && glm::length(players[owner].pos - b) > 4) owner = -1;  // lost it
    for (size_t i = 0; i < players.size(); ++i) {
      Player& p = players[i];
      p.cooldown = std::max(0.0, p.cooldown - dt);
      if (p.cooldown > 0 || static_cast<int>(i) == owner) continue;
      const double reach = p.keeper ? 0.9 : 0.75;
      const double d = glm::length(p.pos - b);
      if (d > reach || ball.pos.y > (p.keeper ? kGoalHeight : 0.7)) continue;
      if (owner < 0) {
        owner = static_cast<int>(i);
        receiver = -1;
        ball.vel *= 0.25;  // controlled
      } else if (players[owner].team != p.team && rng.uniform() < 1.0 * dt) {
        players[owner].cooldown = 0.8;
        owner = static_cast<int>(i);
        ball.vel = flat(glm::normalize(p.pos - b + dvec2(1e-6, 0)) * -2.0);
      }
    }
    if (owner >= 0) {  // dribbling: push the ball ahead when it is at the feet
      Player& p = players[owner];
      const dvec2 rel = b - p.pos;
      const dvec2 bv = xz(ball.vel);
      const double speed = glm::length(p.vel);
      if (glm::length(rel) < 0.6 && glm::length(bv) < speed + 1.0 && ball.pos.y < 0.3) {
        dvec2 dir = p.target - p.pos;
        dir = glm::length(dir) > 1e-6 ? glm::normalize(dir) : attack_dir(p);
        ball.vel = flat(dir * (speed + 1.6), 0.0);
      }
    }
  }

  // ---- physics ----
  void move_players() {
    for (size_t i = 0; i < players.size(); ++i) {
      Player& p = players[i];
      dvec2 to = p.target - p.pos;
      const double d = glm::length(to);
      dvec2 want = d > 0.05 ? to / d * std::min(p.want_speed, 2.5 * d) : dvec2(0);
      for (size_t j = 0; j < players.size(); ++j) {  // keep a personal distance
        if (i == j) continue;
        const dvec2 away = p.pos - players[j].pos;
        const double s = glm::length(away);
        if (s < 1.2 && s > 1e-6) want += away / s * (1.2 - s) * 3.0;
      }
      dvec2 dv = want - p.vel;
      const double max_dv = 5.0 * dt;  // acceleration limit, m/s^2
      if (glm::length(dv) > max_dv) dv = glm::normalize(dv) * max_dv;
      p.vel += dv;
      p.pos += p.vel * dt;
      p.pos.x = clampd(p.pos.x, -kHalfLength - 3, kHalfLength + 3);
      p.pos.y = clampd(p.pos.y, -kHalfWidth - 3, kHalfWidth + 3);
      // face the way of travel, or the ball when nearly still
      const double speed = glm::length(p.vel);
      const dvec2 look = speed > 0.6 ? p.vel : xz(ball.pos) - p.pos;
      if (glm::length(look) > 1e-3) {
        const double want_yaw = std::atan2(look.x, look.y);
        const double turn = 7.0 / (1.0 + 0.25 * speed) * dt;
        p.yaw = wrap_angle(p.yaw + clampd(wrap_angle(want_yaw - p.yaw), -turn, turn));
      }
    }
  }

  void move_ball() {
    const bool grounded = ball.pos.y <= kBallRadius + 1e-3 && std::fabs(ball.vel.y) < 0.5;
    if (grounded) {
      ball.pos.y = kBallRadius;
      ball.vel.y = 0;
      dvec3 h(ball.vel.x, 0, ball.vel.z);
      const double s = glm::length(h);
      const double decel = (0.55 + 0.02 * s * s) * dt;  // rolling resistance + drag
      h = s > decel ? h * ((s - decel) / s) : dvec3(0);
      ball.vel = h;
      ball.spin = glm::cross(kUp, h) / kBallRadius;  // rolling without slipping
    } else {
      const dvec3 drag = -0.012 * glm::length(ball.vel) * ball.vel;
      const dvec3 magnus = 0.0008 * glm::cross(ball.spin, ball.vel);
      ball.vel += (dvec3(0, -kGravity, 0) + drag + magnus) * dt;
      ball.spin *= 1.0 - 0.1 * dt;
    }
    ball.pos += ball.vel * dt;
    if (ball.pos.y < kBallRadius) {  // bounce: lose height and some speed, friction sets spin
      ball.pos.y = kBallRadius;
      ball.vel.y = -ball.vel.y * 0.55;
      if (ball.vel.y < 0.6) ball.vel.y = 0;
      ball.vel.x *= 0.85;
      ball.vel.z *= 0.85;
      ball.spin = glm::mix(ball.spin, glm::cross(kUp, dvec3(ball.vel.x, 0, ball.vel.z)) / kBallRadius, 0.6);
    }
    const double w = glm::length(ball.spin);
    if (w > 1e-9) ball.orientation = glm::normalize(glm::angleAxis(w * dt, ball.spin / w) * ball.orientation);
    restart_if_out();
  }

  void restart_if_out() {
    const bool out_x = std::fabs(ball.pos.x) > kHalfLength + kBallRadius;
    const bool out_z = std::fabs(ball.pos.z) > kHalfWidth + kBallRadius;
    if (!out_x && !out_z) return;
    const bool goal = out_x && std::fabs(ball.pos.z) < kGoalHalfWidth && ball.pos.y < kGoalHeight;
    if (goal) {
      ball.pos = dvec3(0, kBallRadius, 0);  // kick-off
    } else {
      ball.pos.x = clampd(ball.pos.x, -kHalfLength + 1, kHalfLength - 1);
      ball.pos.z = clampd(ball.pos.z, -kHalfWidth + 0.5, kHalfWidth - 0.5);
      ball.pos.y = kBallRadius;
    }
    ball.vel = dvec3(0);
    ball.spin = dvec3(0);
    owner = -1;
    receiver = -1;
  }

  // ---- locomotion and pose ----
  struct Gait { double rate, duty; };  // stride phase per second, stance fraction

  static Gait gait(double speed) {
    const double step_hz = clampd(1.6 + 0.25 * speed, 1.6, 3.4);
    const double stride_time = 2.0 / step_hz;
    const double stance_travel = 0.8;  // metres the body moves over a planted foot
    const double duty = speed > 1e-3 ? clampd(stance_travel / (speed * stride_time), 0.2, 0.62) : 0.62;
    return {step_hz / 2.0, duty};
  }

  void animate(Player& p) {
    const double speed = glm::length(p.vel);
    const Gait g = gait(speed);
    const double run = clampd(speed / 7.0, 0, 1);
    bool swinging = !p.feet[0].planted || !p.feet[1].planted;
    bool off_balance = false;
    for (int k = 0; k < 2; ++k) {
      const dvec3 n = neutral_toe(p, k, p.pos, p.yaw);
      if (glm::length(xz(n - p.feet[k].toe)) > 0.15 || std::fabs(wrap_angle(p.yaw - p.feet[k].yaw)) > 0.5)
        off_balance = true;
    }
    if (speed > 0.25 || swinging || off_balance) p.phase = std::fmod(p.phase + g.rate * dt, 1.0);

    for (int k = 0; k < 2; ++k) {
      Foot& f = p.feet[k];
      const double psi = std::fmod(p.phase + 0.5 * k, 1.0);
      const bool stance = psi < g.duty;
      const bool lift_now = f.planted && ((f.was_stance && !stance) || overstretched(p, k));
      f.was_stance = stance;
      if (lift_now) {
        f.planted = false;
        f.lift_toe = f.toe;
        f.lift_yaw = f.yaw;
        f.swing = 0;
        // the swing lasts what is left of this foot's cycle, or a quick recovery step
        const double left = stance ? 0.3 : (1.0 - psi);
        f.swing_rate = g.rate / std::max(0.15, left);
      }
      if (f.planted) continue;
      f.swing = std::min(1.0, f.swing + f.swing_rate * dt);
      const double s = f.swing;
      const double to_land = (1.0 - s) / f.swing_rate;
      const double half_stance = 0.5 * g.duty / g.rate;
      // aim at where the hip will be mid-stance; the aim is frozen for the end of the swing so the
      // foot comes down vertically instead of chasing a moving target along the ground
      if (s < 0.7) f.land = neutral_toe(p, k, p.pos + p.vel * (to_land + half_stance), p.yaw);
      const dvec3 land = f.land;
      const double lift = (0.07 + 0.06 * run) * std::sin(kPi * s);
      f.toe = glm::mix(f.lift_toe, land, smooth(s)) + kUp * lift;
      f.yaw = f.lift_yaw + wrap_angle(p.yaw - f.lift_yaw) * smooth(s);
      if (s >= 1.0) {  // touch-down: from here on the toe base does not move
        f.planted = true;
        f.toe = land;
        f.yaw = f.lift_yaw + wrap_angle(p.yaw - f.lift_yaw);
      }
    }
    pose(p, g, run);
  }

  // A planted foot the hip can no longer reach without crouching: step with it now.
  // (The check assumes a flat foot and an upright pelvis at the lowest height pose() allows.)
  static bool overstretched(const Player& p, int k) {
    const Foot& f = p.feet[k];
    const double pitch = kPi / 9;
    const dvec3 ankle = f.toe - (forward_of(f.yaw) * std::cos(pitch) - kUp * std::sin(pitch)) * p.len[P::kRAnkle];
    const dvec3 hip = flat(p.pos, standing_height(p) - kMaxDrop) + yaw_q(p.yaw) * dvec3(p.off[k][0], p.off[k][1], p.off[k][2]);
    return glm::length(ankle - hip) > 0.95 * (p.len[P::kRHip] + p.len[P::kRKnee]);
  }

  // Foot pitch (bone below horizontal): flat 20 deg, heel lifting to 45 deg before toe-off.
  static double foot_pitch(const Foot& f, double psi, const Gait& g) {
    const double flat_pitch = kPi / 9;
    const double off_pitch = kPi / 4;
    if (f.planted) {
      const double start = 0.6 * g.duty;
      return psi < g.duty && psi > start ? flat_pitch + (off_pitch - flat_pitch) * smooth((psi - start) / (g.duty - start)) : flat_pitch;
    }
    return off_pitch + (flat_pitch - off_pitch) * smooth(f.swing);
  }

  void pose(Player& p, const Gait& g, double run) {
    dquat w[P::kJointCount];
    const double phase_angle = 2 * kPi * p.phase;
    const double twist = 0.1 * run * std::sin(phase_angle);
    const double lean = 0.04 + 0.16 * run;
    const dvec3 left = left_of(p.yaw), fwd = forward_of(p.yaw), right = -left;
    auto body = [&](double yaw_offset, double pitch) {
      return glm::angleAxis(pitch, left_of(p.yaw + yaw_offset)) * yaw_q(p.yaw + yaw_offset);
    };
    w[P::kPelvis] = body(twist, lean * 0.6);
    w[P::kSpine2] = body(twist * 0.5, lean * 0.8);
    w[P::kSpine3] = body(-twist * 0.3, lean);
    w[P::kSpine4] = body(-twist * 0.8, lean);
    const dvec2 to_ball = xz(ball.pos) - p.pos;
    const double head_yaw = glm::length(to_ball) > 0.5
        ? clampd(wrap_angle(std::atan2(to_ball.x, to_ball.y) - p.yaw), -1.0, 1.0) : 0.0;
    w[P::kBaseNeck] = body(head_yaw * 0.4, lean * 0.3);
    w[P::kBaseHead] = body(head_yaw, -0.1 + (glm::length(to_ball) < 3 ? 0.35 : 0.0));

    // pelvis height: nominal, lowered with speed and whenever a planted foot would be out of reach
    const double nominal = standing_height(p) - 0.05 * run + 0.025 * run * std::cos(2 * phase_angle);
    double height = nominal;
    dvec3 ankle[2];
    double pitch[2];
    for (int k = 0; k < 2; ++k) {
      const Foot& f = p.feet[k];
      pitch[k] = foot_pitch(f, std::fmod(p.phase + 0.5 * k, 1.0), g);
      const dvec3 fdir = forward_of(f.yaw) * std::cos(pitch[k]) - kUp * std::sin(pitch[k]);
      ankle[k] = f.toe - fdir * p.len[P::kRAnkle];
      if (!f.planted) continue;
      const dvec3 hip_off = w[P::kPelvis] * dvec3(p.off[k][0], p.off[k][1], p.off[k][2]);
      const double reach = 0.985 * (p.len[P::kRHip] + p.len[P::kRKnee]);
      const dvec2 horizontal = xz(ankle[k]) - (p.pos + xz(hip_off));
      const double h2 = reach * reach - glm::dot(horizontal, horizontal);
      if (h2 > 0) height = std::min(height, ankle[k].y + std::sqrt(h2) - hip_off.y);
      else height = std::min(height, ankle[k].y - hip_off.y);
    }
    // rise slowly, drop at once (a drop is what keeps a planted foot reachable)
    height = std::max(height, standing_height(p) - kMaxDrop);  // never a squat: overstretched() steps instead
    p.pelvis_y = height < p.pelvis_y ? height : std::min(height, p.pelvis_y + 0.6 * dt);
    const dvec3 root = flat(p.pos, p.pelvis_y);

    for (int k = 0; k < 2; ++k) leg_ik(p, k, root, w, ankle[k], pitch[k], fwd, right);
    arms(w, phase_angle, run, right, fwd);

    // outputs: loc, local quaternions (sign-continuous), world-space offsets
    float world[80], local[80];
    for (int j = 0; j < P::kJointCount; ++j) {
      world[4 * j] = float(w[j].x); world[4 * j + 1] = float(w[j].y);
      world[4 * j + 2] = float(w[j].z); world[4 * j + 3] = float(w[j].w);
    }
    P::local_from_world(world, local);
    for (int j = 0; j < P::kJointCount; ++j) {
      float* q = p.state.rot + 4 * j;
      double d = local[4 * j + 3];
      if (p.has_prev) {
        d = 0;
        for (int c = 0; c < 4; ++c) d += double(local[4 * j + c]) * p.prev_rot[4 * j + c];
      }
      for (int c = 0; c < 4; ++c) q[c] = d < 0 ? -local[4 * j + c] : local[4 * j + c];
    }
    std::copy(p.state.rot, p.state.rot + 80, p.prev_rot);
    p.has_prev = true;
    for (int c = 0; c < 3; ++c) p.state.loc[c] = float(root[c]);
    for (int k = 0; k < P::kOffsetCount; ++k) {
      const dvec3 o = w[k < 2 ? P::kPelvis : P::kSpine4] * dvec3(p.off[k][0], p.off[k][1], p.off[k][2]);
      for (int c = 0; c < 3; ++c) p.state.off[3 * k + c] = float(o[c]);
    }
  }

  // Two-bone IK: thigh and shin reach the ankle with the knee bending forward; foot and toes by pitch.
  void leg_ik(const Player& p, int k, const dvec3& root, dquat* w, const dvec3& ankle, double pitch,
              const dvec3& fwd, const dvec3& right) {
    const int hip_j = k == 0 ? P::kRHip : P::kLHip;
    const dvec3 hip = root + w[P::kPelvis] * dvec3(p.off[k][0], p.off[k][1], p.off[k][2]);
    const double l1 = p.len[hip_j], l2 = p.len[hip_j + 1];
    dvec3 to = ankle - hip;
    double d = glm::length(to);
    const dvec3 u = d > 1e-9 ? to / d : -kUp;
    d = clampd(d, std::fabs(l1 - l2) + 1e-4, (l1 + l2) * 0.9999);
    const double cos_a = clampd((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1, 1);
    const dvec3 foot_fwd = forward_of(p.feet[k].yaw);
    dvec3 pole = glm::normalize(fwd + foot_fwd) - glm::dot(glm::normalize(fwd + foot_fwd), u) * u;
    pole = glm::length(pole) > 1e-6 ? glm::normalize(pole) : fwd;
    const dvec3 knee = hip + l1 * (cos_a * u + std::sqrt(1 - cos_a * cos_a) * pole);
    const dvec3 end = hip + d * u;
    const dvec3 thigh = glm::normalize(knee - hip), shin = glm::normalize(end - knee);
    const dvec3 hinge = -glm::cross(thigh, shin);
    w[hip_j] = frame_from(thigh, hinge, right);
    w[hip_j + 1] = frame_from(shin, hinge, right);
    const dvec3 foot_dir = foot_fwd * std::cos(pitch) - kUp * std::sin(pitch);
    const dvec3 foot_right = -left_of(p.feet[k].yaw);
    w[hip_j + 2] = frame_from(foot_dir, foot_right, right);
    if (p.feet[k].planted) {
      w[hip_j + 3] = frame_from(foot_fwd, foot_right, right);  // toes flat on the ground
    } else {
      float r[4];
      P::rest_rotation(hip_j + 3, r);
      w[hip_j + 3] = w[hip_j + 2] * dquat(r[3], r[0], r[1], r[2]);
    }
  }

  // Arms swing against the legs; elbows bend more with speed.
  static void arms(dquat* w, double phase_angle, double run, const dvec3& right, const dvec3& fwd) {
    const double amplitude = 0.15 + 0.55 * run;
    const double elbow = 0.35 + 1.1 * run;
    for (int side = 0; side < 2; ++side) {
      const int sh = side == 0 ? P::kRShoulder : P::kLShoulder;
      const double swing = (side == 0 ? -1 : 1) * amplitude * std::cos(phase_angle);
      const double out = (side == 0 ? 1 : -1) * 0.16;  // away from the body
      dvec3 upper = glm::angleAxis(swing, right) * -kUp;
      upper = glm::angleAxis(out, fwd) * upper;
      w[sh] = frame_from(upper, right, fwd);
      const dvec3 x = w[sh] * dvec3(1, 0, 0);
      w[sh + 1] = glm::normalize(glm::angleAxis(elbow, x) * w[sh]);
      w[sh + 2] = w[sh + 1];
    }
  }

  void step() {
    plan();
    decide();
    move_players();
    contest();
    move_ball();
    for (Player& p : players) animate(p);
    for (int c = 0; c < 3; ++c) ball.state.loc[c] = float(ball.pos[c]);
    const dquat& q = ball.orientation;
    ball.state.rot[0] = float(q.x); ball.state.rot[1] = float(q.y);
    ball.state.rot[2] = float(q.z); ball.state.rot[3] = float(q.w);
    ++frame;
  }
};

Match::Match(const Options& options) : impl_(new Impl(options)) {}
Match::~Match() { delete impl_; }
void Match::step() { impl_->step(); }
uint64_t Match::frame() const { return impl_->frame; }
uint32_t Match::player_count() const { return static_cast<uint32_t>(impl_->players.size()); }
const RigState& Match::player(uint32_t i) const { return impl_->players[i].state; }
const RigState& Match::ball() const { return impl_->ball.state; }
int Match::team(uint32_t i) const { return impl_->players[i].team; }

const float* Match::bone_lengths(uint32_t i) const { return impl_->players[i].len_out; }

float Match::foot_height(uint32_t i, int side) const {
  return float(impl_->players[i].feet[side == 0 ? 0 : 1].toe.y);
}

RawSegment Match::simulate_segment(uint64_t count) {
  RawSegment seg;
  seg.fps = impl_->options.fps;
  seg.startFrame = static_cast<int64_t>(impl_->frame);
  seg.endFrame = seg.startFrame + static_cast<int64_t>(count) - 1;
  const uint32_t n = player_count();
  std::vector<RawRig> rigs(n + 1);
  uint32_t numbers[2] = {0, 0};
  for (uint32_t i = 0; i < n; ++i) {
    RawRig& r = rigs[i];
    const int t = team(i);
    const uint32_t number = ++numbers[t];
    r.id = std::string(t == 0 ? "home-" : "away-") + std::to_string(number);
    r.type = "humanoid";
    r.name = std::string(t == 0 ? "Home " : "Away ") + std::to_string(number);
    r.numRot = 20; r.numOff = 4; r.numLen = 20;
    const float* len = bone_lengths(i);
    r.boneLen.assign(len, len + 20);
  }
  rigs[n].id = "ball"; rigs[n].type = "ball"; rigs[n].name = "ball"; rigs[n].numRot = 1;
  for (uint64_t f = 0; f < count; ++f) {
    step();
    for (uint32_t i = 0; i < n; ++i) {
      const RigState& s = player(i);
      rigs[i].loc.insert(rigs[i].loc.end(), s.loc, s.loc + 3);
      rigs[i].boneRot.insert(rigs[i].boneRot.end(), s.rot, s.rot + 80);
      rigs[i].boneOff.insert(rigs[i].boneOff.end(), s.off, s.off + 12);
    }
    rigs[n].loc.insert(rigs[n].loc.end(), ball().loc, ball().loc + 3);
    rigs[n].boneRot.insert(rigs[n].boneRot.end(), ball().rot, ball().rot + 4);
  }
  seg.rigs = std::move(rigs);
  return seg;
}

}  // namespace sim
}  // namespace tools
}  // namespace rigstream
