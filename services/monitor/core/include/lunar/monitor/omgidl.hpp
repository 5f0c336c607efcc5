#pragma once
/// OMG IDL schemas of a recording (the text the monitor writes into MCAP's "omgidl" schemas) and
/// the CDR messages of their structs, decoded into flat columns for CSV export. Pure: no I/O, no
/// DDS, no clock, no threads.
///
/// The IDL subset: nested modules (reopened at will), @final structs (with single inheritance),
/// enums (@value allowed), integer consts (expressions of literals and other consts), typedefs,
/// the primitive types, string and string<N>, fixed arrays (multi-dimensional, sizes may be
/// consts), sequence<T> and sequence<T, N>, nested structs, scoped names resolved from the
/// innermost enclosing module outward. Other annotations (@key, @topic, @id, ...) are skipped.
/// A struct that is @appendable or @mutable, has an @optional member or uses an enum with a
/// @bit_bound other than 32 parses, but decode() refuses it; a struct without extensibility
/// annotation is read as @final (as Fast DDS 2 writes it). Unions, bitsets, bitmasks, wide
/// characters, any, fixed and long double are parse errors, and so is a struct that contains
/// itself (directly, through a sequence, or through a forward declaration).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lunar::monitor::omgidl {

/// A parsed IDL text: the structs it defines, each with a flat layout precomputed for decode().
/// Immutable once parsed; copies share the parsed data.
class Schema {
 public:
  /// Most leaf columns (array elements counted one by one) a struct may have.
  static constexpr std::size_t kMaxColumns = 1'000'000;
  /// Deepest nesting of structs and sequences in a type.
  static constexpr int kMaxDepth = 64;

  /// Parses IDL text; nullopt and *error = "line L, column C: expected ';' after member r_I_m" style
  /// on failure (error may be null).
  static std::optional<Schema> parse(std::string_view text, std::string* error);

  /// Whether a struct of this fully scoped name exists ("lunar::msg::TruthState"; a leading "::" allowed).
  bool has_struct(std::string_view type_name) const;

  /// Fully scoped names of every struct, in definition order.
  std::vector<std::string> struct_names() const;

  /// Flat column names of the struct: members in order, nested structs dotted ("header.sim_time_ns"),
  /// arrays indexed ("r_I_m[0]", "cov_rv[35]", "m[1][2]"); a sequence is ONE column ("samples").
  /// False and *error on unknown type.
  bool columns(std::string_view type_name, std::vector<std::string>& out, std::string* error) const;

  /// The columns (indices into columns()) of the struct's float and double members (array elements
  /// one by one; the elements of a sequence are inside its one column, not listed). False and
  /// *error on unknown type.
  bool floating_columns(std::string_view type_name, std::vector<std::size_t>& out, std::string* error) const;

  /// Decodes one CDR message (starting with its 4-byte encapsulation header: CDR_BE 00 00, CDR_LE 00 01,
  /// and XCDR2 PLAIN_CDR2 00 06 / 00 07 for final types, where 8-byte types align to 4 and arrays and
  /// sequences of strings, structs or sequences carry a DHEADER) into one string per column
  /// (values is resized to the column count; its strings' capacity is reused). Alignment is relative
  /// to the byte after the encapsulation header; bytes after the struct are ignored (padding).
  /// Numbers: integers in decimal, float/double in shortest round-trip form (std::to_chars), booleans
  /// "true"/"false", chars as the character, enums by enumerator name (an unknown value: its number),
  /// strings as they are (no quoting here), a sequence as its elements joined by ' ' inside [ ]
  /// (struct elements as {a b c}, array elements as [x y z]). False and *error = "byte 37 (header.source):
  /// string length 4000000000 runs past the message's end (120 bytes)" (byte offset within the whole
  /// message, then the column being read) on a short or malformed message: a bounded string or
  /// sequence longer than its bound, a boolean not 0/1 and a string without NUL terminator are errors.
  /// values' contents are unspecified after a failure.
  bool decode(std::string_view type_name, std::span<const std::uint8_t> cdr, std::vector<std::string>& values,
              std::string* error) const;

  /// Parsed form (defined in omgidl.cpp).
  struct Data;

 private:
  explicit Schema(std::shared_ptr<const Data> data) : data_(std::move(data)) {}

  std::shared_ptr<const Data> data_;
};

/// One CSV field (RFC 4180): quoted when it contains ',', '"', CR or LF (quotes doubled), else as is.
std::string csv_field(std::string_view s);

}  // namespace lunar::monitor::omgidl
