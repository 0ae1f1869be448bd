// tools/lib/bvh.h — BVH motion capture in, humanoid rig segments out (native tools only).
//
// Three steps, each usable on its own:
//   1. parse(): BVH text -> Clip (HIERARCHY with any channel order and End Sites, MOTION).
//      Hostile input is expected: every count is checked before allocation and every error
//      names its line ("line 12: CHANNELS expects 1..6 channels, got 9").
//   2. resolve_mapping(): which BVH joint plays each of the 20 rig joints (a table of the usual
//      CMU / Motionbuilder / 3ds Max / Daz / iClone names, overridable by a mapping file).
//   3. retarget(): per frame, the rig's quaternions, root location, bone lengths and world-space
//      offsets such that the rig's forward kinematics (rigstream/pose.h) reproduces the BVH's
//      joint positions, with bone roll taken from the BVH joints' own orientation.
// convert_clip() runs all three and writes a segment stream with a manifest.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "encoder.h"

namespace rigstream {
namespace tools {
namespace bvh {

enum class ErrorCode {
  ok = 0,
  io,              // file cannot be read
  syntax,          // unexpected or missing keyword / brace
  bad_number,      // a number that does not parse or is not finite
  bad_channel,     // unknown channel name, or a channel count outside 1..6
  count_mismatch,  // a motion line with the wrong number of values, or fewer lines than Frames
  limit_exceeded,  // more joints, frames or values than ParseLimits allow
  mapping,         // no BVH joint for a required rig joint, or a bad mapping file
};

struct Error {
  ErrorCode code = ErrorCode::ok;
  int line = 0;  // 1-based line of the input (0: not about one line)
  std::string message;
  bool ok() const { return code == ErrorCode::ok; }
  std::string to_string() const;  // "line 12: ..." or the message alone
};

enum class Channel : uint8_t { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

struct Node {
  std::string name;       // End Sites are named "<parent name>/End"
  int parent = -1;        // index into Clip::nodes; -1 for the root
  bool end_site = false;  // End Site: no channels, a leaf
  double offset[3] = {0, 0, 0};
  std::vector<Channel> channels;
  uint32_t first_channel = 0;  // index of its first value on a motion line
  int line = 0;
};

struct Clip {
  std::vector<Node> nodes;     // parents before children (file order)
  uint32_t channel_count = 0;  // values per motion line
  uint64_t frames = 0;
  double frame_time = 0;       // seconds
  std::vector<float> motion;   // frames * channel_count, in file order
};

struct ParseLimits {
  uint32_t max_nodes = 4096;
  uint64_t max_frames = 10000000;
  uint64_t max_values = 256ull << 20;  // frames * channels
};

// Parses BVH text (LF, CRLF or mixed line endings; tabs or spaces). Translation of a joint with
// position channels is OFFSET + channel values; rotations are in degrees, composed in the order
// the channels are listed (R = R_first * R_second * R_third, column vectors).
Error parse(const std::string& text, Clip& out, const ParseLimits& limits = {});
Error load(const std::string& path, Clip& out, const ParseLimits& limits = {});

// World transforms of every node at one frame (in BVH units): positions (x,y,z per node) and
// rotations (x,y,z,w per node). frame must be < clip.frames.
void forward_kinematics(const Clip& clip, uint64_t frame, std::vector<double>& positions,
                        std::vector<double>& rotations);

// Rig slots: 0..19 are the rig joints; 20..24 are the tips of the bones that end the chains
// (where the toes, hands and head end), used for those bones' lengths and directions.
constexpr int kTipRToe = 20, kTipLToe = 21, kTipRHand = 22, kTipLHand = 23, kTipHead = 24;
constexpr int kSlotCount = 25;
const char* slot_name(int slot);  // pose joint names, then "rToeTip" "lToeTip" "rHandTip" "lHandTip" "headTip"

struct Mapping {
  int node[kSlotCount];  // BVH node index per slot, -1 when unmapped
  Mapping() { for (int& n : node) n = -1; }
};

// Maps BVH joints onto rig slots: first by `mapping_text` (lines "slot = bvhName" or
// "slot bvhName", '#' comments, bvhName "-" leaves a slot unmapped; slot is a name of
// slot_name() or 0..24), then by the built-in name table (case-insensitive, a "prefix:" such as
// "mixamorig:" ignored). Spine joints 9, 10, 11, 18 and the toes may stay unmapped (placed
// between their neighbours); every other rig joint is required. Each mapped joint must descend
// from its rig parent's joint. Errors: mapping (with the line of the mapping text when it is
// the cause).
Error resolve_mapping(const Clip& clip, const std::string& mapping_text, Mapping& out);

// Metres per BVH unit guessed from the skeleton's leg length (thigh + shin, pose-independent):
// the one of m, cm, mm, inch and CMU's ASF unit (1/0.45 inch) giving a height nearest 1.7 m.
double detect_scale(const Clip& clip, const Mapping& mapping);

// One retargeted humanoid over the chosen frames (the layout of encoder.h's RawRig fields).
struct RigMotion {
  std::vector<uint64_t> source_frames;  // BVH frame of each output frame
  std::vector<float> loc;               // frames*3
  std::vector<float> rot;               // frames*80, sign-continuous from frame to frame
  std::vector<float> off;               // frames*12, world-space (docs/skeleton.md, "Positions")
  std::vector<float> len;               // 20, constant
  std::vector<float> targets;           // frames*60: the BVH's own joint positions per slot (m)
  bool measured[20] = {};               // slots whose target is a real BVH joint (error counted)
};

struct RetargetOptions {
  double scale = 0;        // metres per BVH unit; 0: detect_scale()
  uint64_t frame_step = 1; // use every n-th BVH frame
};

// Computes the rig motion. Requires a mapping from resolve_mapping().
RigMotion retarget(const Clip& clip, const Mapping& mapping, const RetargetOptions& options);

// Joint position error of a rig motion against its targets, over the measured joints.
struct ErrorStats {
  double mean_cm = 0, max_cm = 0;
  uint64_t samples = 0;
};
// Poses loc/rot/off/len (frames of 20-joint data laid out as RigMotion) with pose.h and compares.
ErrorStats measure(const RigMotion& motion, const float* loc, const float* rot, const float* off,
                   const float* len);

struct ConvertOptions {
  double fps = 30;              // output frame rate; 0 keeps the BVH's own. Must divide the
                                // BVH rate within 1% (120 -> 30, 60 -> 30, ...)
  double segment_seconds = 1;   // frames per segment = round(fps * segment_seconds)
  double scale = 0;             // metres per BVH unit; 0 detects
  std::string id = "mocap", name = "mocap";
  std::string mapping_text;     // optional mapping file contents
  ZfpSettings zfp;
};

struct FieldSize {
  uint64_t raw_bytes = 0;         // float32 values * 4
  uint64_t compressed_bytes = 0;  // zfp stream bytes (before base64)
};

struct ConvertReport {
  uint64_t frames = 0, segments = 0;
  double fps = 0, scale = 0;
  ErrorStats before_zfp, after_zfp;
  FieldSize fields[4];            // loc, boneRot, boneOff, boneLen (Field order)
  uint64_t json_bytes = 0;        // all segment files
};

// Parses nothing: converts a parsed clip into DIR/seg-00000.json ... and DIR/manifest.json
// (type "recorded"). DIR is created if missing. The after-zfp error decodes the written files
// with rigstream::decode_segment. Errors: mapping, io, count_mismatch (fps not a divisor).
Error convert_clip(const Clip& clip, const std::string& out_dir, const ConvertOptions& options,
                   ConvertReport& report);

}  // namespace bvh
}  // namespace tools
}  // namespace rigstream
