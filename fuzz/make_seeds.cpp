// fuzz/make_seeds.cpp — writes seed inputs for every fuzz target: `fuzz_seeds OUT [SHARED_DATA]`.
//
// OUT/<target>/ receives inputs made here with the project's own encoder (small segments in
// every zfp mode and layout, their zfp streams and base64 texts, a small BVH clip, parameter
// choices for the differential target). With SHARED_DATA (../shared/data) it also adds, for a
// run only, the JSONTestSuite files to segment/ and the shared BVH clips cut short to bvh/;
// those are never committed (tools/fuzz.sh writes them into the build directory).
#include <dirent.h>
#include <zfp.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../native_tests/support/producer_segment.h"
#include "encoder.h"
#include "rigstream/base64.h"

using namespace rigstream;
using namespace rigstream::tools;

namespace {

std::string g_out;

void write(const std::string& target, const std::string& name, const std::string& bytes) {
  const std::string dir = g_out + "/" + target;
  mkdir(g_out.c_str(), 0755);
  mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
}

std::string bytes_text(const std::vector<uint8_t>& v) { return std::string(v.begin(), v.end()); }

RawRig rig_with(const std::string& id, uint32_t rot, uint32_t off, uint32_t len, size_t frames) {
  RawRig rig;
  rig.id = id;
  rig.type = rot == 20 ? "humanoid" : rot == 1 ? "ball" : "prop";
  rig.name = id + " name";
  rig.numRot = rot;
  rig.numOff = off;
  rig.numLen = len;
  for (size_t i = 0; i < frames * 3; ++i) rig.loc.push_back(0.5f * float(i % 3) + 0.01f * float(i));
  for (size_t i = 0; i < frames * rot; ++i) {
    const float t = 0.03f * float(i);
    const float q[4] = {0.1f * t, 0.2f, -0.1f * t, 0.97f};
    rig.boneRot.insert(rig.boneRot.end(), q, q + 4);
  }
  for (size_t i = 0; i < frames * off * 3; ++i) rig.boneOff.push_back(0.1f * float(i % 4));
  for (size_t i = 0; i < len; ++i) rig.boneLen.push_back(0.25f + 0.01f * float(i));
  return rig;
}

RawSegment small_segment(size_t frames) {
  RawSegment seg;
  seg.startFrame = 1000;
  seg.endFrame = 1000 + static_cast<int64_t>(frames) - 1;
  seg.rigs.push_back(rig_with("h1", 20, 4, 20, frames));
  seg.rigs.push_back(rig_with("ball", 1, 0, 0, frames));
  return seg;
}

// A zfp stream that is only a full header claiming `count` float values in 1D.
std::string header_only_stream(size_t count) {
  zfp_field* field = zfp_field_1d(nullptr, zfp_type_float, count);
  zfp_stream* zfp = zfp_stream_open(nullptr);
  zfp_stream_set_accuracy(zfp, 1e-3);
  std::vector<uint8_t> buffer(64);
  bitstream* stream = stream_open(buffer.data(), buffer.size());
  zfp_stream_set_bit_stream(zfp, stream);
  zfp_stream_rewind(zfp);
  zfp_write_header(zfp, field, ZFP_HEADER_FULL);
  zfp_stream_flush(zfp);
  buffer.resize(zfp_stream_compressed_size(zfp));
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(stream);
  return base64::encode(buffer.data(), buffer.size());
}

void segment_seeds() {
  struct Variant { const char* name; ZfpMode mode; bool f64; Layout layout; };
  const Variant variants[] = {
      {"accuracy", ZfpMode::accuracy, false, Layout::automatic},
      {"precision", ZfpMode::precision, false, Layout::flat_1d},
      {"rate", ZfpMode::rate, false, Layout::frames_2d},
      {"reversible", ZfpMode::reversible, false, Layout::joints_3d},
      {"accuracy-f64", ZfpMode::accuracy, true, Layout::automatic},
  };
  for (const Variant& v : variants) {
    ZfpSettings s;
    s.mode = v.mode;
    s.float64 = v.f64;
    s.layout = v.layout;
    write("segment", std::string("seg-") + v.name + ".json", encode_segment(small_segment(3), s));
  }
  RawSegment ranged = small_segment(4);
  RawRig late = rig_with("late", 7, 2, 3, 2);
  late.has_range = true;
  late.startFrame = 1001;
  late.endFrame = 1002;
  ranged.rigs.push_back(late);
  write("segment", "seg-rig-range.json", encode_segment(ranged, ZfpSettings{}));
  // Header-less extension: the stream's bits without zfp's header, parameters in JSON. A
  // one-block float field of zeros in accuracy mode is the single bit 0, padded to a word.
  write("segment", "seg-headerless.json",
        "{\"version\":\"0.3.0\",\"header\":{\"startFrame\":0,\"endFrame\":0,\"fps\":30,"
        "\"zfp\":{\"type\":\"float\",\"mode\":\"accuracy\",\"tolerance\":0.001}},"
        "\"rigs\":[{\"id\":\"b\",\"type\":\"ball\",\"numRot\":0,\"loc\":\"AAAAAAAAAAA=\"}]}");
  // The seed's "rot" alias of boneRot, and a later 0.3.x version.
  std::string alias = encode_segment(small_segment(2), ZfpSettings{});
  for (size_t at = alias.find("\"boneRot\""); at != std::string::npos; at = alias.find("\"boneRot\"", at))
    alias.replace(at, 9, "\"rot\"");
  alias.replace(alias.find("0.3.0"), 5, "0.3.17");
  write("segment", "seg-rot-alias.json", alias);
  // Under 1 KB: 2^20 frames whose loc header claims its 3 x 2^20 values, then 2^20 x 1000 x 4
  // boneRot values (limit_exceeded at rigs[0].boneRot, before anything is allocated).
  write("segment", "bad-billions.json",
        "{\"version\":\"0.3.0\",\"header\":{\"startFrame\":0,\"endFrame\":1048575,\"fps\":30},"
        "\"rigs\":[{\"id\":\"a\",\"numRot\":1000,\"loc\":\"" + header_only_stream(3u << 20) +
            "\",\"boneRot\":\"AAAA\"}]}");
  write("segment", "bad-deep.json", std::string(200, '[') + std::string(200, ']'));
  write("segment", "bad-unknown-nesting.json",
        "{\"version\":\"0.3.0\",\"x\":" + std::string(100, '{') + "}");
}

// The reference producer's output (docs/format.md, "Reference producer conventions"), made with
// libzfp directly: 1D double streams at accuracy 1e-4, sorted keys, fps 30.0, numLen 24, a rig
// range only where it differs; the same window with the APR build's NUL-terminated base64; and
// a window without rigs ("rigs": null).
void producer_seeds() {
  const producer::Segment window = producer::match_window(3000, 6);
  write("segment", "seg-producer.json", window.json());
  producer::Segment terminated = window;
  terminated.nul_terminators = 1;
  write("segment", "seg-producer-nul.json", terminated.json());
  write("segment", "seg-producer-rigs-null.json", producer::empty_window(3006, 6, 1).json());
}

void stream_seeds() {
  std::vector<float> values;
  for (int i = 0; i < 96; ++i) values.push_back(0.1f * float(i % 17) - 0.7f);
  struct Variant { const char* name; ZfpMode mode; bool f64; Layout layout; uint64_t components; };
  const Variant variants[] = {
      {"acc-1d", ZfpMode::accuracy, false, Layout::flat_1d, 3},
      {"prec-2d", ZfpMode::precision, false, Layout::frames_2d, 12},
      {"rate-3d", ZfpMode::rate, false, Layout::joints_3d, 12},
      {"rev-2d", ZfpMode::reversible, false, Layout::frames_2d, 8},
      {"acc-f64", ZfpMode::accuracy, true, Layout::frames_2d, 4},
  };
  for (const Variant& v : variants) {
    ZfpSettings s;
    s.mode = v.mode;
    s.float64 = v.f64;
    s.layout = v.layout;
    const std::vector<uint8_t> stream =
        compress_field(values.data(), values.size(), v.components, values.size() / v.components, s, 4);
    write("zfp_stream", std::string("full-") + v.name, std::string(1, '\0') + bytes_text(stream));
    write("base64", std::string("b64-") + v.name, base64::encode(stream.data(), stream.size()));
    if (v.f64)  // the reference producer's payloads: a NUL ends them (field payload rule)
      write("base64", "b64-producer-nul", base64::encode(stream.data(), stream.size()) + '\0');
  }
  // Header-less: selector 1, float, 40 values, each mode, then a few stream words.
  for (char mode = 0; mode < 4; ++mode)
    write("zfp_stream", std::string("headerless-") + char('0' + mode),
          std::string{1, 0, 40, 0, 0, 0, mode, 20} + std::string(16, '\x55'));
  write("base64", "b64-bad-padding", "QUJD=A==");
  write("base64", "b64-noncanonical", "QUI=");
}

void differential_seeds() {
  // Choice byte: bit 0 type, bits 1-2 dims-1, bits 3+ mode; then sizes, parameters, values.
  for (int mode = 0; mode < 5; ++mode)
    for (int dims = 0; dims < 4; ++dims)
      for (int type = 0; type < 2; ++type) {
        std::string seed(1, static_cast<char>(type | dims << 1 | mode << 3));
        seed += std::string{7, 5, 3, 2};                   // sizes
        seed += std::string{16, 0, 20, 1, 0, 9, 30, 0};    // parameter bytes
        seed += std::string{1, 11, 40, 30};                // raw-or-smooth, phase, freq, scale
        for (int i = 0; i < 64; ++i) seed += static_cast<char>(i * 37 + mode);
        write("zfp_differential", "choice-" + std::to_string(mode) + std::to_string(dims) +
                                      std::to_string(type), seed);
      }
}

void mutation_seeds() {
  write("segment_mutation", "unedited", std::string{0, 0, 0});
  for (int base = 0; base < 4; ++base) {
    write("segment_mutation", "payload-flip-" + std::to_string(base),
          std::string{static_cast<char>(base), 1, 0, 2, 40, 0, 1, 3});
    write("segment_mutation", "text-cut-" + std::to_string(base),
          std::string{static_cast<char>(base), 0, 1, 90, 1, 0, 0, 5, 0});
  }
}

const char* const kTinyBvh =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    " JOINT LeftUpLeg\n {\n  OFFSET 9 -2 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  JOINT LeftLeg\n  {\n   OFFSET 0 -40 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT LeftFoot\n   {\n    OFFSET 0 -40 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n     OFFSET 0 -3 12\n    }\n   }\n  }\n }\n"
    " JOINT RightUpLeg\n {\n  OFFSET -9 -2 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  JOINT RightLeg\n  {\n   OFFSET 0 -40 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT RightFoot\n   {\n    OFFSET 0 -40 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n     OFFSET 0 -3 12\n    }\n   }\n  }\n }\n"
    " JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  JOINT Neck\n  {\n   OFFSET 0 40 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT Head\n   {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n     OFFSET 0 15 0\n    }\n   }\n  }\n"
    "  JOINT LeftArm\n  {\n   OFFSET 18 38 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT LeftForeArm\n   {\n    OFFSET 28 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT LeftHand\n    {\n     OFFSET 25 0 0\n     CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "     End Site\n     {\n      OFFSET 8 0 0\n     }\n    }\n   }\n  }\n"
    "  JOINT RightArm\n  {\n   OFFSET -18 38 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "   JOINT RightForeArm\n   {\n    OFFSET -28 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    JOINT RightHand\n    {\n     OFFSET -25 0 0\n     CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "     End Site\n     {\n      OFFSET -8 0 0\n     }\n    }\n   }\n  }\n }\n}\n";

std::string tiny_motion(int frames) {
  std::string m = "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    m += "0 90 " + std::to_string(f);
    for (int c = 0; c < 3 + 13 * 3; ++c) m += " " + std::to_string((c * 7 + f) % 30 - 15);
    m += "\r\n";
  }
  return m;
}

void bvh_seeds() {
  write("bvh", "tiny-3-frames", std::string(1, '\0') + kTinyBvh + tiny_motion(3));
  write("bvh", "tiny-0-frames", std::string(1, '\0') + kTinyBvh + tiny_motion(0));
  write("bvh", "tiny-mapping", std::string(1, '\1') + kTinyBvh + tiny_motion(2) +
                                   std::string(1, '\0') + "pelvis = Hips\n# comment\nrToeBase -\n");
  write("bvh", "tiny-short-line", std::string(1, '\0') + kTinyBvh +
                                      "MOTION\nFrames: 2\nFrame Time: 0.01\n1 2 3\n");
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d))
      if (e->d_name[0] != '.') names.push_back(e->d_name);
    closedir(d);
  }
  return names;
}

// A BVH clip cut to its hierarchy and first `frames` motion lines, with Frames: rewritten.
std::string cut_bvh(const std::string& text, int frames) {
  const size_t time = text.find("Frame Time:");
  if (time == std::string::npos) return text.substr(0, 4096);
  size_t end = text.find('\n', time);
  for (int i = 0; i < frames && end != std::string::npos; ++i) end = text.find('\n', end + 1);
  std::string cut = text.substr(0, end == std::string::npos ? text.size() : end + 1);
  const size_t count = cut.find("Frames:");
  if (count != std::string::npos) {
    const size_t line_end = cut.find('\n', count);
    cut.replace(count, line_end - count, "Frames: " + std::to_string(frames));
  }
  return cut;
}

void shared_seeds(const std::string& shared) {
  const std::string suite = shared + "/json-test-suite";
  for (const std::string& name : names_in(suite))
    if (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0)
      write("segment", "jts-" + name, read_all(suite + "/" + name));
  const std::string mocap = shared + "/mocap";
  for (const std::string& name : names_in(mocap)) {
    if (name.size() < 4 || name.compare(name.size() - 4, 4, ".bvh") != 0) continue;
    const std::string text = read_all(mocap + "/" + name);
    write("bvh", "cut3-" + name, std::string(1, '\0') + cut_bvh(text, 3));
    write("bvh", "head-" + name, std::string(1, '\0') + text.substr(0, 3000));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: fuzz_seeds OUT_DIR [SHARED_DATA_DIR]\n");
    return 2;
  }
  g_out = argv[1];
  segment_seeds();
  producer_seeds();
  stream_seeds();
  differential_seeds();
  mutation_seeds();
  bvh_seeds();
  if (argc == 3) shared_seeds(argv[2]);
  return 0;
}
