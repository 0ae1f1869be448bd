// rigstream info FILE|- : a summary for people — rigs, frame ranges, and per field the zfp stream
// (scalar type, shape, mode and parameters) with its compression ratio against raw float32.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "dump_cli.h"
#include "dump_format.h"
#include "rigstream/segment.h"

namespace rigstream {
namespace cli {
namespace {

std::string usage() {
  return std::string("usage: rigstream info [OPTIONS] FILE|-\n"
                     "Summarises a segment: rigs, frame ranges, zfp mode and compression per field.\n"
                     "options:\n") +
         tools::kDecodeOptionsUsage;
}

std::string shape_text(const zfp::Header& header) {
  std::string out;
  for (uint32_t d = 0; d < header.dims && d < 4; ++d) {
    if (d != 0) out += 'x';
    out += std::to_string(header.size[d]);
  }
  return out + " (" + std::to_string(header.dims) + "D)";
}

// The user-facing value behind each mode's parameters.
std::string params_text(const zfp::Header& header) {
  const zfp::Params& p = header.params;
  char buffer[160];
  switch (header.mode) {
    case zfp::Mode::fixed_rate: {
      const double block_values = std::pow(4.0, header.dims);
      std::snprintf(buffer, sizeof buffer, "rate %g bits/value (maxbits %u)", p.maxbits / block_values,
                    p.maxbits);
      break;
    }
    case zfp::Mode::fixed_precision:
      std::snprintf(buffer, sizeof buffer, "precision %u bit planes", p.maxprec);
      break;
    case zfp::Mode::fixed_accuracy:
      std::snprintf(buffer, sizeof buffer, "tolerance 2^%d = %g", p.minexp, std::ldexp(1.0, p.minexp));
      break;
    case zfp::Mode::reversible: std::snprintf(buffer, sizeof buffer, "lossless"); break;
    default:
      std::snprintf(buffer, sizeof buffer, "minbits %u maxbits %u maxprec %u minexp %d", p.minbits,
                    p.maxbits, p.maxprec, p.minexp);
  }
  std::string out = buffer;
  if (header.header_bits == 0) out += " (header-less stream, parameters from JSON)";
  return out;
}

double ratio(uint64_t raw, uint64_t compressed) {
  return compressed == 0 ? 0.0 : static_cast<double>(raw) / static_cast<double>(compressed);
}

struct Totals {
  uint64_t fields = 0, values = 0, compressed = 0;
};

void print_rig(size_t index, const Rig& rig, Totals& totals) {
  // Strings are printed JSON-escaped so that a hostile name cannot forge lines of the summary.
  std::string id, type, name;
  tools::append_json_string(id, rig.id);
  tools::append_json_string(type, rig.type);
  tools::append_json_string(name, rig.name);
  std::printf("rig %zu: id %s type %s name %s\n", index, id.c_str(), type.c_str(), name.c_str());
  std::printf("  frames %lld..%lld (%llu), numRot %u, numOff %u, numLen %u\n",
              static_cast<long long>(rig.startFrame), static_cast<long long>(rig.endFrame),
              static_cast<unsigned long long>(rig.frame_count()), rig.numRot, rig.numOff, rig.numLen);
  for (int f = 0; f < kFieldCount; ++f) {
    const FieldInfo& info = rig.info[f];
    const char* field = field_name(static_cast<Field>(f));
    if (!info.present) {
      std::printf("  %-8s absent\n", field);
      continue;
    }
    const uint64_t values = rig.fields[f].count;
    std::printf("  %-8s %-7s %-16s %-15s %-40s %8llu bytes  ratio %.2f\n", field,
                info.header.type == zfp::ScalarType::float64 ? "float64" : "float32",
                shape_text(info.header).c_str(), zfp::mode_name(info.header.mode),
                params_text(info.header).c_str(),
                static_cast<unsigned long long>(info.compressed_bytes),
                ratio(values * 4, info.compressed_bytes));
    ++totals.fields;
    totals.values += values;
    totals.compressed += info.compressed_bytes;
  }
}

void print_summary(const std::string& file, uint64_t json_bytes, const Segment& segment) {
  std::printf("file %s: %llu bytes of JSON\n", file.c_str(), static_cast<unsigned long long>(json_bytes));
  std::string version;
  tools::append_json_string(version, segment.version);
  std::printf("version %s, frames %lld..%lld (%llu), fps %g, %zu rigs\n", version.c_str(),
              static_cast<long long>(segment.startFrame), static_cast<long long>(segment.endFrame),
              static_cast<unsigned long long>(segment.endFrame - segment.startFrame) + 1, segment.fps,
              segment.rigs.size());
  Totals totals;
  for (size_t i = 0; i < segment.rigs.size(); ++i) print_rig(i, segment.rigs[i], totals);
  const uint64_t raw = totals.values * 4;
  std::printf("total: %llu fields, %llu values, %llu zfp bytes; raw float32 %llu bytes: "
              "ratio %.2f (zfp), %.2f (whole JSON)\n",
              static_cast<unsigned long long>(totals.fields),
              static_cast<unsigned long long>(totals.values),
              static_cast<unsigned long long>(totals.compressed), static_cast<unsigned long long>(raw),
              ratio(raw, totals.compressed), ratio(raw, json_bytes));
}

}  // namespace

int run_info(int argc, char** argv) {
  const std::string text = usage();
  DecodeOptions options;
  std::vector<std::string> files;
  if (int status = tools::parse_decoder_command(argc, argv, text, options, files); status >= 0) {
    return status;
  }
  if (files.size() != 1) return tools::usage_error("info takes exactly one FILE (or -)", text.c_str());

  std::string json;
  Result<Segment> segment = tools::load_segment(files[0], options, json);
  if (!segment) return 1;
  print_summary(files[0], json.size(), segment.value());
  return 0;
}

}  // namespace cli
}  // namespace rigstream
