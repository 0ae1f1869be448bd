// tools/lib/simulate.h — segment streams (manifest + segment files) and the synthetic match
// generator behind `rigstream simulate` (native tools only).
//
// The manifest itself (docs/manifest.md) is written by tools/lib/manifest.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "encoder.h"
#include "manifest.h"

namespace rigstream {
namespace tools {

// "seg-00000.json" for index 0 (at least 5 digits).
std::string segment_uri(uint64_t index);

// Creates `dir` and its missing parents. Returns false with a message on failure.
bool make_directories(const std::string& dir, std::string& error);

namespace sim {

struct Options {
  uint64_t seed = 1;
  uint32_t players = 22;          // split into two teams (home gets the odd one)
  double fps = 30;
  double seconds = 60;            // recorded length; live: 0 runs until stopped
  double segment_seconds = 1;
  bool live = false;              // write one segment per segment duration of wall-clock time
  uint32_t window = 0;            // live: keep only the newest N segments listed (0: all)
  ZfpSettings zfp;
};

// One rig of the match at one frame (all zero until the first step()).
struct RigState {
  float loc[3] = {};
  float rot[80] = {};  // humanoid: 20 quaternions; ball: the first one
  float off[12] = {};  // humanoid only
};

// The deterministic match: the same seed and options give bit-identical frames.
class Match {
 public:
  explicit Match(const Options& options);
  ~Match();
  Match(const Match&) = delete;
  Match& operator=(const Match&) = delete;

  // Advances one frame (1/fps seconds); player() and ball() then hold that frame.
  void step();
  uint64_t frame() const;                  // frames simulated so far
  uint32_t player_count() const;
  const RigState& player(uint32_t i) const;
  const RigState& ball() const;
  const float* bone_lengths(uint32_t i) const;  // 20 per player, constant, valid as long as the Match
  int team(uint32_t i) const;                   // 0 home, 1 away
  // Height of a foot's toe-base target (side 0 right, 1 left): exactly 0.025 m (the sole) while
  // the foot is planted, higher while it swings. For tests and diagnostics.
  float foot_height(uint32_t player, int side) const;

  // Simulates the next `count` frames and returns them as a segment whose frames are numbered
  // from frame() (players "home-1".."home-11", "away-1"..; the ball "ball").
  RawSegment simulate_segment(uint64_t count);

 private:
  struct Impl;
  Impl* impl_;
};

struct Report {
  uint64_t frames = 0, segments = 0, json_bytes = 0;
};

// Writes a recorded match (or a live stream, options.live) into out_dir: segments + manifest.
// Live mode with seconds == 0 runs until the process is stopped (SIGINT/SIGTERM end it
// cleanly with a final manifest whose endList is true). Errors are io (the message says which
// file).
bool run(const Options& options, const std::string& out_dir, Report& report, std::string& error);

}  // namespace sim
}  // namespace tools
}  // namespace rigstream
