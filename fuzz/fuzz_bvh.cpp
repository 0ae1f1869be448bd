// fuzz/fuzz_bvh.cpp — the BVH parser (tools/lib/bvh.h) on arbitrary text, then the steps that
// follow it in `rigstream bvh` on whatever parses: joint mapping, scale detection, retargeting.
//
// Invariants on a parsed clip: nodes list parents before children, the channel offsets of
// nodes with channels are consecutive and sum to channel_count, the motion holds frames * channel_count values, all
// within the limits; errors carry a code and a message. The first byte chooses whether the
// input ends with a mapping file (after a NUL byte) and is otherwise part of the text.
#include <string>
#include <vector>

#include "bvh.h"
#include "fuzz_input.h"

using namespace rigstream::tools;

namespace {

bvh::ParseLimits fuzz_limits() {
  bvh::ParseLimits limits;
  limits.max_nodes = 256;
  limits.max_frames = 2000;
  limits.max_values = 1u << 16;
  return limits;
}

void check_clip(const bvh::Clip& clip, const bvh::ParseLimits& limits) {
  fuzz::require(!clip.nodes.empty(), "a clip without nodes parsed");
  fuzz::require(clip.nodes.size() <= limits.max_nodes, "more nodes than the limit");
  fuzz::require(clip.frames <= limits.max_frames, "more frames than the limit");
  uint32_t channels = 0;
  for (size_t i = 0; i < clip.nodes.size(); ++i) {
    const bvh::Node& node = clip.nodes[i];
    fuzz::require(node.parent < static_cast<int>(i), "a node's parent comes after it");
    fuzz::require(i == 0 ? node.parent == -1 : node.parent >= 0, "a second root or an orphan");
    fuzz::require(node.channels.size() <= 6, "more than 6 channels on a node");
    fuzz::require(!node.end_site || node.channels.empty(), "an End Site with channels");
    if (!node.channels.empty())
      fuzz::require(node.first_channel == channels, "channel offsets are not consecutive");
    channels += static_cast<uint32_t>(node.channels.size());
  }
  fuzz::require(channels == clip.channel_count, "channel_count differs from the nodes' channels");
  fuzz::require(clip.motion.size() == clip.frames * clip.channel_count, "motion size differs");
  fuzz::require(clip.motion.size() <= limits.max_values, "more values than the limit");
}

// The rest of the conversion on a parsed clip, kept short (a few frames) so runs stay fast.
void follow_conversion(const bvh::Clip& clip, const std::string& mapping_text) {
  bvh::Mapping mapping;
  const bvh::Error e = bvh::resolve_mapping(clip, mapping_text, mapping);
  if (!e.ok()) {
    fuzz::require(e.code == bvh::ErrorCode::mapping, "resolve_mapping failed with another code",
                  e.message.c_str());
    return;
  }
  for (int slot = 0; slot < bvh::kSlotCount; ++slot)
    fuzz::require(mapping.node[slot] >= -1 && mapping.node[slot] < static_cast<int>(clip.nodes.size()),
                  "a mapped node outside the clip");
  if (clip.frames == 0 || clip.frames > 8) return;
  bvh::RetargetOptions options;
  options.scale = bvh::detect_scale(clip, mapping);
  const bvh::RigMotion motion = bvh::retarget(clip, mapping, options);
  fuzz::require(motion.loc.size() == motion.source_frames.size() * 3, "retarget loc size");
  fuzz::require(motion.rot.size() == motion.source_frames.size() * 80, "retarget rot size");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bvh::ParseLimits limits = fuzz_limits();
  if (size == 0) return 0;
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string mapping_text;
  if (data[0] & 1) {
    const size_t nul = text.find('\0');
    if (nul != std::string::npos) {
      mapping_text = text.substr(nul + 1);
      text.resize(nul);
    }
  }
  bvh::Clip clip;
  const bvh::Error e = bvh::parse(text, clip, limits);
  if (!e.ok()) {
    fuzz::require(e.code != bvh::ErrorCode::io && e.code != bvh::ErrorCode::mapping,
                  "parse failed with a code it cannot give", e.message.c_str());
    fuzz::require(!e.message.empty(), "parse error without a message");
    return 0;
  }
  check_clip(clip, limits);
  follow_conversion(clip, mapping_text);
  return 0;
}
