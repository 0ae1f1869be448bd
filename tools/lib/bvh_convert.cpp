// BVH clip -> segment stream with manifest, and the accuracy / size report (tools/lib/bvh.h).
#include <cmath>

#include "bvh.h"
#include "rigstream/segment.h"
#include "simulate.h"

namespace rigstream {
namespace tools {
namespace bvh {
namespace {

template <class T>
std::vector<T> slice(const std::vector<T>& v, size_t from, size_t count) {
  return std::vector<T>(v.begin() + static_cast<std::ptrdiff_t>(from),
                        v.begin() + static_cast<std::ptrdiff_t>(from + count));
}

// Frames of the BVH per output frame; 0 when the target rate does not divide the BVH's.
uint64_t frame_step(double source_fps, double target_fps) {
  if (target_fps <= 0) return 1;
  const double ratio = source_fps / target_fps;
  if (!(ratio < 1e9)) return 0;  // absurd frame times would overflow the cast below
  const double step = std::round(ratio);
  if (step < 1 || std::fabs(ratio - step) > 0.01 * ratio) return 0;
  return static_cast<uint64_t>(step);
}

}  // namespace

Error convert_clip(const Clip& clip, const std::string& out_dir, const ConvertOptions& options,
                   ConvertReport& report) {
  report = ConvertReport{};
  if (clip.frames == 0) return Error{ErrorCode::count_mismatch, 0, "the clip has no frames"};
  Mapping mapping;
  Error e = resolve_mapping(clip, options.mapping_text, mapping);
  if (!e.ok()) return e;
  const double source_fps = 1.0 / clip.frame_time;
  const uint64_t step = frame_step(source_fps, options.fps);
  if (step == 0)
    return Error{ErrorCode::count_mismatch, 0, "--fps " + std::to_string(options.fps) +
                 " does not divide the clip's rate (" + std::to_string(source_fps) + " fps)"};
  RetargetOptions ro;
  ro.scale = options.scale > 0 ? options.scale : detect_scale(clip, mapping);
  ro.frame_step = step;
  const RigMotion motion = retarget(clip, mapping, ro);
  const size_t frames = motion.source_frames.size();
  report.fps = options.fps > 0 ? options.fps : source_fps;
  report.scale = ro.scale;
  report.frames = frames;
  report.before_zfp = measure(motion, motion.loc.data(), motion.rot.data(), motion.off.data(), motion.len.data());

  std::string error;
  if (!make_directories(out_dir, error)) return Error{ErrorCode::io, 0, error};
  const double seg_seconds = options.segment_seconds > 0 ? options.segment_seconds : 1.0;
  const size_t per_segment = std::max<size_t>(1, static_cast<size_t>(std::lround(report.fps * seg_seconds)));
  Manifest manifest;
  manifest.fps = report.fps;
  std::vector<float> loc, rot, off;  // decoded back, for the after-zfp error
  std::vector<float> len;
  for (size_t first = 0, index = 0; first < frames; first += per_segment, ++index) {
    const size_t count = std::min(per_segment, frames - first);
    RawSegment seg;
    seg.startFrame = static_cast<int64_t>(first);
    seg.endFrame = static_cast<int64_t>(first + count - 1);
    seg.fps = report.fps;
    RawRig rig;
    rig.id = options.id;
    rig.type = "humanoid";
    rig.name = options.name;
    rig.numRot = 20; rig.numOff = 4; rig.numLen = 20;
    rig.loc = slice(motion.loc, 3 * first, 3 * count);
    rig.boneRot = slice(motion.rot, 80 * first, 80 * count);
    rig.boneOff = slice(motion.off, 12 * first, 12 * count);
    rig.boneLen = motion.len;
    seg.rigs.push_back(std::move(rig));
    const std::string json = encode_segment(seg, options.zfp);
    const std::string uri = segment_uri(index);
    if (!write_file_atomic(out_dir + "/" + uri, json, error)) return Error{ErrorCode::io, 0, error};
    report.json_bytes += json.size();
    ++report.segments;
    manifest.segments.push_back({uri, seg.startFrame, seg.endFrame});

    auto decoded = decode_segment(reinterpret_cast<const uint8_t*>(json.data()), json.size());
    if (!decoded.ok() || decoded.value().rigs.size() != 1)
      return Error{ErrorCode::io, 0, "the written segment " + uri + " does not decode: " + decoded.error().to_string()};
    const Segment& s = decoded.value();
    const Rig& r = s.rigs[0];
    for (int f = 0; f < kFieldCount; ++f) {
      report.fields[f].raw_bytes += 4 * r.fields[f].count;
      report.fields[f].compressed_bytes += r.info[f].compressed_bytes;
    }
    auto append = [&s](std::vector<float>& to, const FieldRange& range) {
      to.insert(to.end(), s.data(range), s.data(range) + range.count);
    };
    append(loc, r.field(Field::loc));
    append(rot, r.field(Field::boneRot));
    append(off, r.field(Field::boneOff));
    if (len.empty()) append(len, r.field(Field::boneLen));  // first segment's lengths, as a player would
  }
  if (loc.size() != 3 * frames || rot.size() != 80 * frames || off.size() != 12 * frames || len.size() != 20)
    return Error{ErrorCode::count_mismatch, 0, "decoded segments hold the wrong number of values"};
  report.after_zfp = measure(motion, loc.data(), rot.data(), off.data(), len.data());
  if (!write_file_atomic(out_dir + "/manifest.json", manifest_json(manifest), error))
    return Error{ErrorCode::io, 0, error};
  return Error{};
}

}  // namespace bvh
}  // namespace tools
}  // namespace rigstream
