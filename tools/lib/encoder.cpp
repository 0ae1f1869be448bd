// The libzfp side of the tools: one zfp stream per field, with a full header, in the layout that
// compresses best; and the segment JSON around the base64 text of those streams.
#include "encoder.h"

#include <zfp.h>

#include <memory>

#include "dump_format.h"
#include "rigstream/base64.h"

namespace rigstream {
namespace tools {
namespace {

// A zfp field shape: dims used sizes, x fastest.
struct Shape {
  uint32_t dims = 1;
  size_t size[3] = {1, 1, 1};
};

struct StreamCloser {
  void operator()(zfp_stream* s) const { zfp_stream_close(s); }
};
struct FieldCloser {
  void operator()(zfp_field* f) const { zfp_field_free(f); }
};
struct BitstreamCloser {
  void operator()(bitstream* b) const { stream_close(b); }
};

zfp_field* make_field(void* data, zfp_type type, const Shape& shape) {
  switch (shape.dims) {
    case 1: return zfp_field_1d(data, type, shape.size[0]);
    case 2: return zfp_field_2d(data, type, shape.size[0], shape.size[1]);
    default: return zfp_field_3d(data, type, shape.size[0], shape.size[1], shape.size[2]);
  }
}

void apply_mode(zfp_stream* zfp, const ZfpSettings& settings, zfp_type type, uint32_t dims) {
  switch (settings.mode) {
    case ZfpMode::accuracy: zfp_stream_set_accuracy(zfp, settings.tolerance); break;
    case ZfpMode::precision: zfp_stream_set_precision(zfp, settings.precision); break;
    case ZfpMode::rate: zfp_stream_set_rate(zfp, settings.rate, type, dims, zfp_false); break;
    case ZfpMode::reversible: zfp_stream_set_reversible(zfp); break;
  }
}

// Compresses `data` (float or double, already in zfp order) with one shape; empty on failure,
// including a shape the zfp header cannot describe.
std::vector<uint8_t> compress_shape(const void* data, zfp_type type, const Shape& shape,
                                    const ZfpSettings& settings) {
  std::unique_ptr<zfp_field, FieldCloser> field(make_field(const_cast<void*>(data), type, shape));
  std::unique_ptr<zfp_stream, StreamCloser> zfp(zfp_stream_open(nullptr));
  if (!field || !zfp || zfp_field_metadata(field.get()) == ZFP_META_NULL) return {};
  apply_mode(zfp.get(), settings, type, shape.dims);

  std::vector<uint8_t> buffer(zfp_stream_maximum_size(zfp.get(), field.get()) + 64);
  std::unique_ptr<bitstream, BitstreamCloser> bits(stream_open(buffer.data(), buffer.size()));
  if (!bits) return {};
  zfp_stream_set_bit_stream(zfp.get(), bits.get());
  zfp_stream_rewind(zfp.get());
  if (zfp_write_header(zfp.get(), field.get(), ZFP_HEADER_FULL) == 0) return {};
  const size_t bytes = zfp_compress(zfp.get(), field.get());
  if (bytes == 0) return {};
  buffer.resize(bytes);
  return buffer;
}

// The shapes to try for a layout request, in order of preference.
std::vector<Shape> candidate_shapes(uint64_t count, uint64_t components, uint64_t frames,
                                    uint32_t joint_width, Layout layout) {
  Shape flat;
  flat.size[0] = count;
  const bool grouped = components > 1 && frames > 1 && components * frames == count &&
                       count / frames == components;
  Shape two;
  two.dims = 2;
  two.size[0] = components;
  two.size[1] = frames;
  const bool has_joints = grouped && joint_width > 0 && components % joint_width == 0 &&
                          components / joint_width > 1;
  Shape three;
  three.dims = 3;
  three.size[0] = joint_width;
  three.size[1] = has_joints ? components / joint_width : 1;
  three.size[2] = frames;

  switch (layout) {
    case Layout::flat_1d: return {flat};
    case Layout::frames_2d: return grouped ? std::vector<Shape>{two, flat} : std::vector<Shape>{flat};
    case Layout::joints_3d:
      if (has_joints) return {three, two, flat};
      return grouped ? std::vector<Shape>{two, flat} : std::vector<Shape>{flat};
    case Layout::automatic: break;
  }
  std::vector<Shape> all{flat};
  if (grouped) all.push_back(two);
  if (has_joints) all.push_back(three);
  return all;
}

}  // namespace

std::vector<uint8_t> compress_field(const float* values, uint64_t count, uint64_t components,
                                    uint64_t frames, const ZfpSettings& settings,
                                    uint32_t joint_width) {
  if (count == 0 || values == nullptr) return {};
  std::vector<double> widened;
  const void* data = values;
  zfp_type type = zfp_type_float;
  if (settings.float64) {
    widened.assign(values, values + count);
    data = widened.data();
    type = zfp_type_double;
  }
  const std::vector<Shape> shapes = candidate_shapes(count, components, frames, joint_width,
                                                     settings.layout);
  const bool keep_smallest = settings.layout == Layout::automatic;
  std::vector<uint8_t> best;
  for (const Shape& shape : shapes) {
    std::vector<uint8_t> stream = compress_shape(data, type, shape, settings);
    if (stream.empty()) continue;  // shape not representable: try the next one
    if (!keep_smallest) return stream;
    if (best.empty() || stream.size() < best.size()) best = std::move(stream);
  }
  return best;
}

namespace {

void append_field(std::string& out, const char* key, const std::vector<float>& values,
                  uint64_t components, uint64_t frames, uint32_t joint_width,
                  const ZfpSettings& settings) {
  if (values.empty()) return;
  const std::vector<uint8_t> stream =
      compress_field(values.data(), values.size(), components, frames, settings, joint_width);
  out += ",\"";
  out += key;
  out += "\":\"";
  out += base64::encode(stream.data(), stream.size());
  out += '"';
}

void append_rig(std::string& out, const RawSegment& segment, const RawRig& rig,
                const ZfpSettings& settings) {
  const int64_t start = rig.has_range ? rig.startFrame : segment.startFrame;
  const int64_t end = rig.has_range ? rig.endFrame : segment.endFrame;
  const uint64_t frames = end >= start ? static_cast<uint64_t>(end - start) + 1 : 0;
  out += "{\"id\":";
  append_json_string(out, rig.id);
  out += ",\"type\":";
  append_json_string(out, rig.type);
  out += ",\"name\":";
  append_json_string(out, rig.name);
  if (rig.has_range) {
    out += ",\"startFrame\":";
    append_json_int(out, rig.startFrame);
    out += ",\"endFrame\":";
    append_json_int(out, rig.endFrame);
  }
  append_field(out, "loc", rig.loc, 3, frames, 0, settings);
  append_field(out, "boneRot", rig.boneRot, uint64_t{4} * rig.numRot, frames, 4, settings);
  append_field(out, "boneOff", rig.boneOff, uint64_t{3} * rig.numOff, frames, 3, settings);
  append_field(out, "boneLen", rig.boneLen, rig.numLen, 1, 0, settings);
  out += ",\"numRot\":";
  append_json_int(out, rig.numRot);
  if (rig.numOff != 0) {
    out += ",\"numOff\":";
    append_json_int(out, rig.numOff);
  }
  if (rig.numLen != 0) {
    out += ",\"numLen\":";
    append_json_int(out, rig.numLen);
  }
  out += '}';
}

}  // namespace

std::string encode_segment(const RawSegment& segment, const ZfpSettings& settings) {
  std::string out = "{\"version\":";
  append_json_string(out, segment.version);
  out += ",\"header\":{\"startFrame\":";
  append_json_int(out, segment.startFrame);
  out += ",\"endFrame\":";
  append_json_int(out, segment.endFrame);
  out += ",\"fps\":";
  append_json_double(out, segment.fps);
  out += "},\"rigs\":[";
  for (size_t i = 0; i < segment.rigs.size(); ++i) {
    out += i == 0 ? "\n" : ",\n";
    append_rig(out, segment, segment.rigs[i], settings);
  }
  out += "\n]}\n";
  return out;
}

}  // namespace tools
}  // namespace rigstream
