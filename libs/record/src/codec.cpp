#include "amdtdc/record/codec.hpp"

#include <bit>
#include <string>
#include <type_traits>

#include "internal/fields.hpp"

namespace amdtdc::record {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Byte by byte rather than memcpy: the file is little-endian whatever the host is.
template <typename U>
void PutLe(Bytes& out, U u) {
  for (std::size_t i = 0; i < sizeof(U); ++i)
    out.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
}

struct Encoder {
  Bytes& out;

  template <typename T>
  void operator()(const char*, const T& x) {
    Put(x);
  }
  void Put(bool b) { out.push_back(b ? 1 : 0); }
  void Put(double d) { PutLe(out, std::bit_cast<std::uint64_t>(d)); }
  template <typename T>
  requires std::is_integral_v<T>
  void Put(T i) { PutLe(out, static_cast<std::make_unsigned_t<T>>(i)); }
  template <typename E>
  requires std::is_enum_v<E>
  void Put(E e) { Put(static_cast<std::underlying_type_t<E>>(e)); }
  void Put(const std::string& s) {
    Put(static_cast<std::uint32_t>(s.size()));
    out.insert(out.end(), s.begin(), s.end());
  }
  void Put(const transport::ServiceHealthMsg& h) { internal::Fields(h, *this); }
  template <typename T>
  void Put(const std::vector<T>& v) {
    Put(static_cast<std::uint32_t>(v.size()));
    for (const T& x : v) Put(x);
  }
};

struct Decoder {
  std::span<const std::uint8_t> in;
  std::size_t pos = 0;
  bool ok = true;

  template <typename T>
  void operator()(const char*, T& x) {
    if (ok) ok = Get(x);
  }
  template <typename U>
  bool GetLe(U& u) {
    if (in.size() - pos < sizeof(U)) return false;
    u = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i)
      u |= static_cast<U>(static_cast<U>(in[pos + i]) << (8 * i));
    pos += sizeof(U);
    return true;
  }
  bool Get(bool& b) {
    std::uint8_t u = 0;
    if (!GetLe(u) || u > 1) return false;
    b = u == 1;
    return true;
  }
  bool Get(double& d) {
    std::uint64_t u = 0;
    if (!GetLe(u)) return false;
    d = std::bit_cast<double>(u);
    return true;
  }
  template <typename T>
  requires std::is_integral_v<T>
  bool Get(T& i) {
    std::make_unsigned_t<T> u = 0;
    if (!GetLe(u)) return false;
    i = static_cast<T>(u);
    return true;
  }
  template <typename E>
  requires std::is_enum_v<E>
  bool Get(E& e) {
    std::uint8_t u = 0;
    if (!GetLe(u) || u > internal::EnumMax(E{})) return false;
    e = static_cast<E>(u);
    return true;
  }
  bool Get(std::string& s) {
    std::uint32_t n = 0;
    if (!GetLe(n) || in.size() - pos < n) return false;
    s.assign(reinterpret_cast<const char*>(in.data() + pos), n);
    pos += n;
    return true;
  }
  bool Get(transport::ServiceHealthMsg& h) {
    internal::Fields(h, *this);
    return ok;
  }
  template <typename T>
  bool Get(std::vector<T>& v) {
    std::uint32_t n = 0;
    // Every element takes at least one byte: a corrupt count cannot make us allocate more
    // than the record holds.
    if (!GetLe(n) || in.size() - pos < n) return false;
    v.resize(n);
    for (T& x : v) {
      if (!Get(x)) return false;
    }
    return true;
  }
};

template <typename Msg>
void EncodeFields(const Msg& m, Bytes& out) {
  internal::Fields(m, Encoder{out});
}

template <typename Msg>
bool DecodeFields(std::span<const std::uint8_t> bytes, Msg& m) {
  Decoder d{bytes};
  internal::Fields(m, d);
  return d.ok && d.pos == bytes.size();
}

}  // namespace

void Encode(const transport::PlantOutputMsg& m, Bytes& out) { EncodeFields(m, out); }
void Encode(const transport::MeasurementMsg& m, Bytes& out) { EncodeFields(m, out); }
void Encode(const transport::CommandMsg& m, Bytes& out) { EncodeFields(m, out); }
void Encode(const transport::StatusMsg& m, Bytes& out) { EncodeFields(m, out); }
void Encode(const transport::HeartbeatMsg& m, Bytes& out) { EncodeFields(m, out); }
void Encode(const transport::EventMsg& m, Bytes& out) { EncodeFields(m, out); }
void Encode(const transport::DirectiveMsg& m, Bytes& out) { EncodeFields(m, out); }

bool Decode(std::span<const std::uint8_t> b, transport::PlantOutputMsg& m) {
  return DecodeFields(b, m);
}
bool Decode(std::span<const std::uint8_t> b, transport::MeasurementMsg& m) {
  return DecodeFields(b, m);
}
bool Decode(std::span<const std::uint8_t> b, transport::CommandMsg& m) {
  return DecodeFields(b, m);
}
bool Decode(std::span<const std::uint8_t> b, transport::StatusMsg& m) { return DecodeFields(b, m); }
bool Decode(std::span<const std::uint8_t> b, transport::HeartbeatMsg& m) {
  return DecodeFields(b, m);
}
bool Decode(std::span<const std::uint8_t> b, transport::EventMsg& m) { return DecodeFields(b, m); }
bool Decode(std::span<const std::uint8_t> b, transport::DirectiveMsg& m) {
  return DecodeFields(b, m);
}

}  // namespace amdtdc::record
