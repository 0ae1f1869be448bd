// libzfp as the test oracle: compress a field with a full header and decompress it again, with
// nothing of rigstream's own code in between.
#pragma once

#include <zfp.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace oracle {

struct ZfpConfig {
  enum class Kind { rate, precision, accuracy, reversible, expert };
  Kind kind = Kind::accuracy;
  double rate = 16;
  uint32_t precision = 20;
  double tolerance = 1e-4;
  uint32_t minbits = 1, maxbits = 16658, maxprec = 64;
  int32_t minexp = -1074;
};

inline std::string describe(const ZfpConfig& c) {
  switch (c.kind) {
    case ZfpConfig::Kind::rate: return "rate " + std::to_string(c.rate);
    case ZfpConfig::Kind::precision: return "precision " + std::to_string(c.precision);
    case ZfpConfig::Kind::accuracy: return "accuracy " + std::to_string(c.tolerance);
    case ZfpConfig::Kind::reversible: return "reversible";
    case ZfpConfig::Kind::expert:
      return "expert " + std::to_string(c.minbits) + "/" + std::to_string(c.maxbits) + "/" +
             std::to_string(c.maxprec) + "/" + std::to_string(c.minexp);
  }
  return "?";
}

inline zfp_field* make_field(zfp_type type, void* data, const std::vector<size_t>& dims) {
  switch (dims.size()) {
    case 1: return zfp_field_1d(data, type, dims[0]);
    case 2: return zfp_field_2d(data, type, dims[0], dims[1]);
    case 3: return zfp_field_3d(data, type, dims[0], dims[1], dims[2]);
    default: return zfp_field_4d(data, type, dims[0], dims[1], dims[2], dims[3]);
  }
}

inline void configure(zfp_stream* zfp, const ZfpConfig& c, zfp_type type, uint32_t ndims) {
  switch (c.kind) {
    case ZfpConfig::Kind::rate: zfp_stream_set_rate(zfp, c.rate, type, ndims, zfp_false); break;
    case ZfpConfig::Kind::precision: zfp_stream_set_precision(zfp, c.precision); break;
    case ZfpConfig::Kind::accuracy: zfp_stream_set_accuracy(zfp, c.tolerance); break;
    case ZfpConfig::Kind::reversible: zfp_stream_set_reversible(zfp); break;
    case ZfpConfig::Kind::expert:
      if (!zfp_stream_set_params(zfp, c.minbits, c.maxbits, c.maxprec, c.minexp))
        throw std::runtime_error("libzfp rejected expert parameters " + describe(c));
      break;
  }
}

// Compresses values (float or double, x fastest) with ZFP_HEADER_FULL; returns the stream bytes.
template <class T>
std::vector<uint8_t> compress(const std::vector<T>& values, const std::vector<size_t>& dims,
                              const ZfpConfig& config) {
  const zfp_type type = sizeof(T) == 4 ? zfp_type_float : zfp_type_double;
  zfp_field* field = make_field(type, const_cast<T*>(values.data()), dims);
  zfp_stream* zfp = zfp_stream_open(nullptr);
  configure(zfp, config, type, static_cast<uint32_t>(dims.size()));
  // libzfp's encoder can write past zfp_stream_maximum_size() when maxbits is below a block's
  // exponent header: leave room for every value at full precision.
  std::vector<uint8_t> buffer(zfp_stream_maximum_size(zfp, field) + values.size() * 2 * sizeof(T) + 4096);
  bitstream* stream = stream_open(buffer.data(), buffer.size());
  zfp_stream_set_bit_stream(zfp, stream);
  zfp_stream_rewind(zfp);
  if (!zfp_write_header(zfp, field, ZFP_HEADER_FULL)) throw std::runtime_error("zfp_write_header failed");
  const size_t size = zfp_compress(zfp, field);
  if (!size) throw std::runtime_error("zfp_compress failed");
  buffer.resize(size);
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(stream);
  return buffer;
}

// Decompresses a stream with a full header; `dims` receives the field's shape and `consumed`
// the bytes libzfp read (more than bytes.size() means libzfp ran past the end of the stream).
template <class T>
std::vector<T> decompress(const std::vector<uint8_t>& bytes, std::vector<size_t>* dims = nullptr,
                          size_t* consumed = nullptr) {
  std::vector<uint8_t> copy(bytes);
  copy.resize(copy.size() + 16);  // libzfp reads whole words and does no bounds checks
  bitstream* stream = stream_open(copy.data(), copy.size());
  zfp_stream* zfp = zfp_stream_open(stream);
  zfp_field* field = zfp_field_alloc();
  if (!zfp_read_header(zfp, field, ZFP_HEADER_FULL)) throw std::runtime_error("zfp_read_header failed");
  std::vector<size_t> shape;
  for (size_t n : {field->nx, field->ny, field->nz, field->nw})
    if (n) shape.push_back(n);
  std::vector<T> out(zfp_field_size(field, nullptr));
  const zfp_type want = sizeof(T) == 4 ? zfp_type_float : zfp_type_double;
  if (field->type != want) throw std::runtime_error("oracle: scalar type differs from requested");
  zfp_field_set_pointer(field, out.data());
  const size_t used = zfp_decompress(zfp, field);
  if (!used) throw std::runtime_error("zfp_decompress failed");
  if (dims) *dims = shape;
  if (consumed) *consumed = used;
  zfp_field_free(field);
  zfp_stream_close(zfp);
  stream_close(stream);
  return out;
}

}  // namespace oracle
