#pragma once
// Little helpers for hemiface's binary model files (shape, AAM, ASM models): fixed-size
// values, length-prefixed strings and arrays, with read errors that name the file kind and
// the field ("AAM model truncated in texture modes") instead of returning garbage.
// Files are written in the machine's byte order; every model file starts with a magic
// string and a format version, checked by its reader.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <istream>
#include <map>
#include <ostream>
#include <string>

#include "framework/util/errors.h"

namespace hemiface {

class BinaryWriter {
 public:
  // `kind` names the file in errors ("shape model").
  BinaryWriter(std::ostream& out, std::string kind) : out_(out), kind_(std::move(kind)) {}

  template <typename T>
  void Value(const T& value) {
    out_.write(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void String(const std::string& s) {
    Value<int32_t>(static_cast<int32_t>(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  // Counts by name (e.g. failure reasons and their frames): the number of entries, then each
  // name and count.
  void Counts(const std::map<std::string, int64_t>& counts) {
    Value<int64_t>(static_cast<int64_t>(counts.size()));
    for (const auto& [name, count] : counts) {
      String(name);
      Value(count);
    }
  }
  // Any dense Eigen array, as its rows and columns then its values (column-major).
  template <typename Derived>
  void Matrix(const Eigen::DenseBase<Derived>& m) {
    using Scalar = typename Derived::Scalar;
    Value<int64_t>(m.rows());
    Value<int64_t>(m.cols());
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> plain = m;
    out_.write(reinterpret_cast<const char*>(plain.data()), static_cast<std::streamsize>(plain.size() * sizeof(Scalar)));
  }
  // The start of every model file: magic, format version, landmark scheme name.
  void Header(const std::string& magic, int32_t version, const std::string& scheme) {
    String(magic);
    Value<int32_t>(version);
    String(scheme);
  }
  // Throws Error(kOutput) if any write failed.
  void Finish() const {
    if (!out_) throw Error(ErrorKind::kOutput, "cannot write " + kind_);
  }

 private:
  std::ostream& out_;
  std::string kind_;
};

// Where a seekable stream ends (its read position left as it was), or -1 when the stream
// cannot tell (not seekable): the bound for sizes read from a file before allocating.
inline std::istream::pos_type StreamEnd(std::istream& in) {
  const std::istream::pos_type here = in.tellg();
  if (here < 0) return -1;
  in.seekg(0, std::ios::end);
  const std::istream::pos_type end = in.tellg();
  in.clear();
  in.seekg(here);
  return in ? end : std::istream::pos_type(-1);
}

class BinaryReader {
 public:
  // `error`: the kind of the errors it throws (a model file's by default; kData for state a
  // run saved, such as a checkpoint).
  BinaryReader(std::istream& in, std::string kind, ErrorKind error = ErrorKind::kModel)
      : in_(in), kind_(std::move(kind)), error_(error) {}

  // Throws an Error (of the constructor's kind) "<kind> truncated in <what> (N bytes needed, M left)" when the
  // stream holds fewer than `bytes` more bytes: called before allocating for a size read
  // from the file, so a corrupt count fails at once instead of allocating gigabytes. No-op
  // on a stream that cannot tell its length (not seekable).
  void Require(uint64_t bytes, const std::string& what) {
    const std::istream::pos_type end = StreamEnd(in_);
    if (end < 0) return;
    const std::istream::pos_type here = in_.tellg();
    const uint64_t left = static_cast<uint64_t>(end - here);
    if (bytes > left)
      throw Error(error_, kind_ + " truncated in " + what + " (" + std::to_string(bytes) + " bytes needed, " +
                                         std::to_string(left) + " left)");
  }

  // Each read throws an Error (of the constructor's kind) "<kind> truncated in <what>" at the end of the data.
  template <typename T>
  T Value(const std::string& what) {
    T value{};
    Bytes(reinterpret_cast<char*>(&value), sizeof(T), what);
    return value;
  }
  std::string String(const std::string& what, int32_t max_length) {
    const int32_t length = Value<int32_t>(what);
    if (length < 0 || length > max_length) Fail("bad " + what + " length");
    std::string s(static_cast<size_t>(length), '\0');
    Bytes(s.data(), static_cast<size_t>(length), what);
    return s;
  }
  // What BinaryWriter::Counts wrote: at most `max_entries` entries, names up to 64 KB.
  std::map<std::string, int64_t> Counts(const std::string& what, int64_t max_entries) {
    const int64_t entries = Value<int64_t>(what);
    if (entries < 0 || entries > max_entries) Fail("bad number of " + what);
    std::map<std::string, int64_t> counts;
    for (int64_t k = 0; k < entries; ++k) {
      std::string name = String(what, 1 << 16);
      counts[std::move(name)] = Value<int64_t>(what);
    }
    return counts;
  }
  // Throws unless the data ends here (state read back whole, nothing after it).
  void Finish() {
    if (in_.peek() != std::char_traits<char>::eof()) Fail("bytes left over");
  }
  // Reads what BinaryWriter::Header wrote and throws an Error (of the constructor's kind) unless it is `magic`,
  // `version` and `expected_scheme`: "not a hemiface <kind> (bad magic)", "<kind> format
  // version 3; this build reads version 1", "<kind> is for scheme 'x', not 'ibug68'".
  void Header(const std::string& magic, int32_t version, const std::string& expected_scheme) {
    Header(magic, version, version, expected_scheme);
  }
  // The same for a reader of versions `oldest` to `newest` ("... this build reads versions 1
  // to 2"); returns the file's version.
  int32_t Header(const std::string& magic, int32_t oldest, int32_t newest, const std::string& expected_scheme) {
    std::string found;
    try {
      found = String("magic", 64);
    } catch (const Error&) {
      // Too short, or a length no magic has: not one of our files at all.
    }
    if (found != magic) throw Error(error_, "not a hemiface " + kind_ + " (bad magic)");
    const int32_t found_version = Value<int32_t>("version");
    if (found_version < oldest || found_version > newest)
      throw Error(error_, kind_ + " format version " + std::to_string(found_version) + "; this build reads " +
                                         (oldest == newest ? "version " + std::to_string(newest)
                                                           : "versions " + std::to_string(oldest) + " to " + std::to_string(newest)));
    const std::string scheme = String("scheme", 256);
    if (scheme != expected_scheme)
      throw Error(error_, kind_ + " is for scheme '" + scheme + "', not '" + expected_scheme + "'");
    return found_version;
  }
  // Values that must all be finite.
  template <typename Scalar>
  void Finite(Scalar* data, Eigen::Index count, const std::string& what) {
    Bytes(reinterpret_cast<char*>(data), static_cast<size_t>(count) * sizeof(Scalar), what);
    for (Eigen::Index i = 0; i < count; ++i)
      if (!std::isfinite(data[i])) Fail("non-finite value in " + what);
  }
  // A matrix written by BinaryWriter::Matrix, checked against the expected size (-1: any,
  // up to `max_size` values).
  template <typename Scalar>
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> Matrix(const std::string& what, int64_t rows = -1,
                                                               int64_t cols = -1, int64_t max_size = int64_t{1} << 31) {
    const int64_t r = Value<int64_t>(what + " rows");
    const int64_t c = Value<int64_t>(what + " columns");
    if (r < 0 || c < 0 || (rows >= 0 && r != rows) || (cols >= 0 && c != cols) || (r > 0 && c > max_size / r))
      Fail("bad size of " + what + " (" + std::to_string(r) + " x " + std::to_string(c) + ")");
    Require(static_cast<uint64_t>(r * c) * sizeof(Scalar), what);
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> m(r, c);
    Finite(m.data(), m.size(), what);
    return m;
  }
  [[noreturn]] void Fail(const std::string& what) const { throw Error(error_, kind_ + ": " + what); }

 private:
  void Bytes(char* data, size_t count, const std::string& what) {
    if (!in_.read(data, static_cast<std::streamsize>(count))) throw Error(error_, kind_ + " truncated in " + what);
  }

  std::istream& in_;
  std::string kind_;
  ErrorKind error_;
};

}  // namespace hemiface
