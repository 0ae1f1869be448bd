// fuzz/fuzz_segment_mutation.cpp — valid segments made by the project's encoder, then cut and
// corrupted where the fuzzer says.
//
// The pristine segment (a humanoid with offsets and lengths, a ball, a rig with its own frame
// range; accuracy, precision, rate and reversible streams) decodes. The fuzzer's bytes are a list
// of edits: some change the binary zfp payload of one field and re-encode it as base64 (so the
// zfp decoder sees corrupt streams, not just base64 errors); the others cut, flip, overwrite,
// delete or duplicate bytes of the JSON text. The result must decode consistently or fail with a
// documented code (fuzz/segment_checks.h), the same with a SegmentDecoder reused across inputs
// and with the whole text parsed (payloads not cut);
// an empty edit list must decode to the pristine values.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "encoder.h"
#include "rigstream/base64.h"
#include "segment_checks.h"

using namespace rigstream;

namespace {

tools::RawRig make_rig(const char* id, uint32_t rot, uint32_t off, uint32_t len, int64_t frames) {
  tools::RawRig rig;
  rig.id = id;
  rig.type = rot == 20 ? "humanoid" : "ball";
  rig.name = id;
  rig.numRot = rot;
  rig.numOff = off;
  rig.numLen = len;
  const auto n = static_cast<size_t>(frames);
  for (size_t i = 0; i < n * 3; ++i) rig.loc.push_back(0.01f * float(i) - 0.5f);
  for (size_t i = 0; i < n * rot; ++i) {
    const float angle = 0.05f * float(i % 97);
    const float q[4] = {0.1f * angle, -0.2f * angle, 0.05f, 1.0f - 0.01f * angle};
    rig.boneRot.insert(rig.boneRot.end(), q, q + 4);
  }
  for (size_t i = 0; i < n * off * 3; ++i) rig.boneOff.push_back(0.1f + 0.001f * float(i % 13));
  for (size_t i = 0; i < len; ++i) rig.boneLen.push_back(0.2f + 0.01f * float(i));
  return rig;
}

// The same three rigs encoded in one zfp mode.
std::string encoded_with(tools::ZfpMode mode) {
  tools::RawSegment seg;
  seg.startFrame = 100;
  seg.endFrame = 105;
  seg.rigs.push_back(make_rig("p1", 20, 4, 20, 6));
  seg.rigs.push_back(make_rig("ball", 1, 0, 0, 6));
  tools::RawRig late = make_rig("late", 20, 0, 0, 3);
  late.has_range = true;
  late.startFrame = 102;
  late.endFrame = 104;
  seg.rigs.push_back(late);
  tools::ZfpSettings settings;
  settings.mode = mode;
  return tools::encode_segment(seg, settings);
}

// Where one base64 payload sits in the text.
struct Payload {
  size_t begin = 0, end = 0;  // the characters between the quotes
};

std::vector<Payload> find_payloads(const std::string& text) {
  std::vector<Payload> found;
  for (const char* key : {"\"loc\"", "\"boneRot\"", "\"boneOff\"", "\"boneLen\""}) {
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      size_t p = at + std::strlen(key);
      while (p < text.size() && (text[p] == ' ' || text[p] == ':')) ++p;
      if (p >= text.size() || text[p] != '"') continue;
      const size_t close = text.find('"', p + 1);
      if (close != std::string::npos) found.push_back({p + 1, close});
    }
  }
  return found;
}

struct Base {
  std::string text;
  std::vector<Payload> payloads;
  Segment decoded;
};

Base make_base(tools::ZfpMode mode) {
  Base b;
  b.text = encoded_with(mode);
  b.payloads = find_payloads(b.text);
  Result<Segment> r = decode_segment(reinterpret_cast<const uint8_t*>(b.text.data()), b.text.size(),
                                     fuzz::fuzz_options());
  fuzz::require(r.ok() && b.payloads.size() == 8, "the pristine segment does not decode",
                r.ok() ? "" : r.error().to_string().c_str());
  b.decoded = r.take();
  return b;
}

const std::vector<Base>& bases() {
  static const std::vector<Base> all = {make_base(tools::ZfpMode::accuracy),
                                        make_base(tools::ZfpMode::precision),
                                        make_base(tools::ZfpMode::rate),
                                        make_base(tools::ZfpMode::reversible)};
  return all;
}

void edit_bytes(fuzz::Input& in, std::vector<uint8_t>& bytes) {
  if (bytes.empty()) return;
  const size_t at = in.u16() % bytes.size();
  switch (in.byte() % 4) {
    case 0: bytes.resize(at); break;
    case 1: bytes[at] ^= static_cast<uint8_t>(1u << (in.byte() % 8)); break;
    case 2: bytes[at] = in.byte(); break;
    default: bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), in.byte()); break;
  }
}

// Replaces payload `index` with a re-encoding of its zfp bytes after one binary edit.
void edit_payload(fuzz::Input& in, std::vector<std::string>& payloads) {
  const size_t index = in.byte() % payloads.size();
  std::vector<uint8_t> bytes;
  const std::string& text = payloads[index];
  if (base64::decode(text.data(), text.size(), bytes).code != ErrorCode::ok) return;
  edit_bytes(in, bytes);
  payloads[index] = base64::encode(bytes.data(), bytes.size());
}

std::string assemble(const Base& base, const std::vector<std::string>& payloads) {
  std::string out;
  size_t from = 0;
  // Payloads were found key by key; splice them back in text order.
  std::vector<size_t> order(payloads.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return base.payloads[a].begin < base.payloads[b].begin; });
  for (size_t i : order) {
    out.append(base.text, from, base.payloads[i].begin - from);
    out += payloads[i];
    from = base.payloads[i].end;
  }
  out.append(base.text, from, std::string::npos);
  return out;
}

void edit_text(fuzz::Input& in, std::string& text) {
  if (text.empty()) return;
  const size_t at = in.u32() % text.size();
  const size_t span = 1 + in.byte() % 64;
  switch (in.byte() % 5) {
    case 0: text.resize(at); break;
    case 1: text[at] = static_cast<char>(text[at] ^ (1u << (in.byte() % 8))); break;
    case 2: text[at] = static_cast<char>(in.byte()); break;
    case 3: text.erase(at, span); break;
    default: text.insert(at, text.substr(at, span)); break;
  }
}

bool same_floats(const FloatBuffer& a, const FloatBuffer& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const DecodeOptions options = fuzz::fuzz_options();
  fuzz::Input in(data, size);
  const Base& base = bases()[in.byte() % bases().size()];
  std::vector<std::string> payloads;
  for (const Payload& p : base.payloads) payloads.push_back(base.text.substr(p.begin, p.end - p.begin));
  const uint32_t payload_edits = in.byte() % 4, text_edits = in.byte() % 4;
  for (uint32_t i = 0; i < payload_edits; ++i) edit_payload(in, payloads);
  std::string text = assemble(base, payloads);
  for (uint32_t i = 0; i < text_edits; ++i) edit_text(in, text);

  Result<Segment> result =
      decode_segment(reinterpret_cast<const uint8_t*>(text.data()), text.size(), options);
  if (text == base.text)
    fuzz::require(result.ok() && same_floats(result.value().arena, base.decoded.arena),
                  "the unedited segment decodes differently");
  fuzz::check_result(result, options.limits);
  fuzz::check_cut_agrees(reinterpret_cast<const uint8_t*>(text.data()), text.size(), options,
                         static_cast<uint8_t>(payload_edits + text_edits));
  static SegmentDecoder reused(options);
  fuzz::check_same_outcome(
      result, reused.decode(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  return 0;
}
