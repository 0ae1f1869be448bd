// `rigstream bvh`: BVH motion capture clip(s) -> rig segment stream(s) with a manifest, and the
// accuracy / size report of docs/motion.md.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bvh.h"
#include "commands.h"

namespace {

namespace bvh = rigstream::tools::bvh;

const char kUsage[] =
    "usage: rigstream bvh CLIP.bvh... --out DIR [options]\n"
    "  one clip is written to DIR, several to DIR/<clip name>/ (segments + manifest.json)\n"
    "  --fps N          output frame rate, must divide the clip's (default 30; 0 = the clip's)\n"
    "  --segment S      seconds per segment (default 1)\n"
    "  --tolerance T    zfp accuracy mode, absolute error bound (default 1e-4)\n"
    "  --precision P    zfp precision mode, bit planes\n"
    "  --rate R         zfp rate mode, bits per value\n"
    "  --reversible     zfp lossless mode\n"
    "  --scale M        metres per BVH unit (default: detected from the leg length)\n"
    "  --id ID --name NAME   rig id and name (default: the clip's file name)\n"
    "  --mapping FILE   joint mapping lines 'rigJoint = bvhJoint' (docs/motion.md)\n"
    "  --report         print the accuracy / size table (markdown) on stdout\n";

int usage(const char* message) {
  if (message) std::fprintf(stderr, "rigstream: %s\n", message);
  std::fputs(kUsage, stderr);
  return 2;
}

bool parse_number(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0';
}

std::string stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.rfind('.');
  return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

void print_report_header() {
  std::printf("| clip | frames | fps | scale m/unit | mean cm (raw) | max cm (raw) | mean cm (zfp) | max cm (zfp) "
              "| bytes/rig-frame (zfp) | bytes/rig-frame (JSON) | ratio loc | ratio boneRot | ratio boneOff | ratio boneLen | ratio all |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
}

double ratio(const bvh::FieldSize& f) {
  return f.compressed_bytes ? double(f.raw_bytes) / double(f.compressed_bytes) : 0.0;
}

void print_report_row(const std::string& name, const bvh::ConvertReport& r) {
  uint64_t raw = 0, compressed = 0;
  for (const auto& f : r.fields) { raw += f.raw_bytes; compressed += f.compressed_bytes; }
  const double frames = double(r.frames);
  std::printf("| %s | %llu | %g | %.6g | %.4f | %.4f | %.4f | %.4f | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
              name.c_str(), static_cast<unsigned long long>(r.frames), r.fps, r.scale, r.before_zfp.mean_cm,
              r.before_zfp.max_cm, r.after_zfp.mean_cm, r.after_zfp.max_cm, double(compressed) / frames,
              double(r.json_bytes) / frames, ratio(r.fields[0]), ratio(r.fields[1]), ratio(r.fields[2]),
              ratio(r.fields[3]), compressed ? double(raw) / double(compressed) : 0.0);
}

}  // namespace

int rigstream::cli::run_bvh(int argc, char** argv) {
  std::vector<std::string> clips;
  std::string out_dir, mapping_file, id, name;
  bvh::ConvertOptions options;
  bool report = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto value = [&](const char*& v) {
      if (i + 1 >= argc) return false;
      v = argv[++i];
      return true;
    };
    const char* v = nullptr;
    double number = 0;
    if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (!std::strcmp(a, "--out")) {
      if (!value(v)) return usage("--out needs a directory");
      out_dir = v;
    } else if (!std::strcmp(a, "--mapping")) {
      if (!value(v)) return usage("--mapping needs a file");
      mapping_file = v;
    } else if (!std::strcmp(a, "--id")) {
      if (!value(v)) return usage("--id needs a value");
      id = v;
    } else if (!std::strcmp(a, "--name")) {
      if (!value(v)) return usage("--name needs a value");
      name = v;
    } else if (!std::strcmp(a, "--report")) {
      report = true;
    } else if (!std::strcmp(a, "--reversible")) {
      options.zfp.mode = rigstream::tools::ZfpMode::reversible;
    } else if (!std::strcmp(a, "--fps") || !std::strcmp(a, "--segment") || !std::strcmp(a, "--tolerance") ||
               !std::strcmp(a, "--precision") || !std::strcmp(a, "--rate") || !std::strcmp(a, "--scale")) {
      if (!value(v) || !parse_number(v, number) || number < 0 || !std::isfinite(number))
        return usage((std::string(a) + " needs a non-negative number").c_str());
      if (!std::strcmp(a, "--fps")) options.fps = number;
      else if (!std::strcmp(a, "--segment")) {
        if (number <= 0) return usage("--segment must be > 0");
        options.segment_seconds = number;
      } else if (!std::strcmp(a, "--tolerance")) {
        if (number <= 0) return usage("--tolerance must be > 0");
        options.zfp.mode = rigstream::tools::ZfpMode::accuracy;
        options.zfp.tolerance = number;
      } else if (!std::strcmp(a, "--precision")) {
        if (number < 1 || number > 64) return usage("--precision must be 1..64");
        options.zfp.mode = rigstream::tools::ZfpMode::precision;
        options.zfp.precision = static_cast<uint32_t>(number);
      } else if (!std::strcmp(a, "--rate")) {
        if (number <= 0) return usage("--rate must be > 0");
        options.zfp.mode = rigstream::tools::ZfpMode::rate;
        options.zfp.rate = number;
      } else {
        options.scale = number;
      }
    } else if (a[0] == '-' && a[1] != '\0') {
      return usage((std::string("unknown option ") + a).c_str());
    } else {
      clips.push_back(a);
    }
  }
  if (clips.empty()) return usage("a BVH clip is required");
  if (out_dir.empty()) return usage("--out DIR is required");
  if (!mapping_file.empty()) {
    std::ifstream in(mapping_file);
    if (!in) {
      std::fprintf(stderr, "rigstream: error: %s: cannot open the mapping file\n", mapping_file.c_str());
      return 1;
    }
    std::ostringstream text;
    text << in.rdbuf();
    options.mapping_text = text.str();
  }
  if (report) print_report_header();
  for (const std::string& clip_path : clips) {
    bvh::Clip clip;
    bvh::Error e = bvh::load(clip_path, clip);
    if (e.ok()) {
      bvh::ConvertOptions o = options;
      o.id = id.empty() ? stem(clip_path) : id;
      o.name = name.empty() ? stem(clip_path) : name;
      const std::string dir = clips.size() == 1 ? out_dir : out_dir + "/" + stem(clip_path);
      bvh::ConvertReport r;
      e = bvh::convert_clip(clip, dir, o, r);
      if (e.ok() && report) print_report_row(stem(clip_path), r);
      if (e.ok() && !report)
        std::fprintf(stderr, "rigstream: %s: %llu frames, %llu segments -> %s (joint error mean %.3f cm, max %.3f cm)\n",
                     clip_path.c_str(), static_cast<unsigned long long>(r.frames),
                     static_cast<unsigned long long>(r.segments), dir.c_str(), r.after_zfp.mean_cm, r.after_zfp.max_cm);
    }
    if (!e.ok()) {
      std::fprintf(stderr, "rigstream: error: %s: %s\n", clip_path.c_str(), e.to_string().c_str());
      return 1;
    }
  }
  return 0;
}
