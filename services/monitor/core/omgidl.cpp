#include "lunar/monitor/omgidl.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <type_traits>

namespace lunar::monitor::omgidl {
namespace {

__extension__ typedef __int128 Int128;
__extension__ typedef unsigned __int128 UInt128;

/// Constant expressions are evaluated in 128 bits and must stay within [INT64_MIN, UINT64_MAX].
constexpr Int128 kConstMin = -(static_cast<Int128>(1) << 63);
constexpr Int128 kConstMax = (static_cast<Int128>(1) << 64) - 1;
/// Flat layout entries of all structs of a schema together (arrays of structs are unrolled).
constexpr std::size_t kMaxOps = 4'000'000;
constexpr std::size_t kMaxDims = 32;
constexpr int kMaxExprDepth = 256;
constexpr int kMaxModuleDepth = 64;

enum class Kind : std::uint8_t {
  kBool,
  kChar,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat,
  kDouble,
  kEnum,
  kString,
  kSequence,
  kStruct,
  kDHeader,  ///< XCDR2's size header before an array of non-primitive elements (layout only)
};

/// Primitive in XCDR2's sense: arrays and sequences of it carry no DHEADER.
bool is_primitive(Kind k) {
  return k <= Kind::kEnum;
}

std::size_t primitive_size(Kind k) {
  switch (k) {
    case Kind::kBool:
    case Kind::kChar:
    case Kind::kInt8:
    case Kind::kUInt8:
      return 1;
    case Kind::kInt16:
    case Kind::kUInt16:
      return 2;
    case Kind::kInt64:
    case Kind::kUInt64:
    case Kind::kDouble:
      return 8;
    default:
      return 4;
  }
}

bool is_integer(Kind k) {
  return k >= Kind::kInt8 && k <= Kind::kUInt64;
}

struct Type {
  Kind kind = Kind::kInt32;
  std::uint32_t bound = 0;          // string<N>, sequence<T, N>: N (0: unbounded)
  std::uint32_t ref = 0;            // kEnum: enum index; kStruct: struct index; kSequence: element's index in types
  int depth = 0;                    // structs and sequences nested in it
  std::vector<std::uint32_t> dims;  // array dimensions, outermost first
};

struct Member {
  std::string name;
  Type type;
};

/// One entry of a struct's flat layout: count consecutive columns of the same leaf type.
struct Op {
  Kind kind;
  std::uint32_t count;
  std::uint32_t bound;  // as Type::bound
  std::uint32_t ref;    // as Type::ref
};

struct Struct {
  std::string name;
  std::vector<Member> members;
  std::vector<Op> ops;
  std::size_t columns = 0;
  std::uint64_t min_size = 0;  // serialized bytes at least, padding aside
  int depth = 1;
  std::string unsupported;  // why decode() refuses it ("" when it does not)
  bool complete = false;
};

struct Enum {
  std::string name;
  std::vector<std::string> names;
  std::vector<std::pair<std::int32_t, std::uint32_t>> by_value;  // (value, index in names), sorted
  bool dense = true;                                             // enumerator i has value i
  std::string unsupported;
};

}  // namespace

struct Schema::Data {
  std::vector<Struct> structs;
  std::vector<Enum> enums;
  std::vector<Type> types;                                         // elements of sequences (Type::ref of a kSequence)
  std::map<std::string, std::uint32_t, std::less<>> struct_index;  // complete structs by scoped name
};

namespace {

std::string to_string(Int128 v) {
  UInt128 u = v < 0 ? static_cast<UInt128>(-(v + 1)) + 1 : static_cast<UInt128>(v);
  std::string s;
  do {
    s.insert(s.begin(), static_cast<char>('0' + static_cast<int>(u % 10)));
    u /= 10;
  } while (u != 0);
  return v < 0 ? "-" + s : s;
}

std::uint64_t min_size(const Schema::Data& d, const Type& t) {
  std::uint64_t n = 4;  // enum, string or sequence length
  if (t.kind == Kind::kStruct) {
    n = d.structs[t.ref].min_size;
  } else if (is_primitive(t.kind)) {
    n = primitive_size(t.kind);
  }
  for (const std::uint32_t dim : t.dims) {
    n *= dim;
  }
  return n;
}

// ---- Lexer ----------------------------------------------------------------------------------------

enum class Tok : std::uint8_t { kEnd, kIdent, kNumber, kString, kChar, kPunct };

struct Token {
  Tok kind;
  std::string_view text;
  int line;
  int col;
};

struct ParseError {
  std::string message;
};

[[noreturn]] void fail_at(int line, int col, const std::string& what) {
  throw ParseError{"line " + std::to_string(line) + ", column " + std::to_string(col) + ": " + what};
}

bool is_ident_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_ident_char(char c) {
  return is_ident_start(c) || is_digit(c);
}

std::vector<Token> lex(std::string_view s) {
  std::vector<Token> out;
  int line = 1;
  std::size_t line_start = 0;
  bool line_begins = true;
  std::size_t i = 0;
  const auto col = [&](std::size_t p) { return static_cast<int>(p - line_start) + 1; };
  const auto at = [&](std::size_t p) { return p < s.size() ? s[p] : '\0'; };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      line_start = ++i;
      line_begins = true;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    if (c == '#' && line_begins) {  // a preprocessor line: not ours to interpret
      while (i < s.size() && s[i] != '\n') {
        ++i;
      }
      continue;
    }
    line_begins = false;
    const std::size_t begin = i;
    if (c == '/' && at(i + 1) == '/') {
      while (i < s.size() && s[i] != '\n') {
        ++i;
      }
      continue;
    }
    if (c == '/' && at(i + 1) == '*') {
      const std::size_t end = s.find("*/", i + 2);
      if (end == std::string_view::npos) {
        fail_at(line, col(begin), "comment '/*' never closed");
      }
      for (; i < end; ++i) {
        if (s[i] == '\n') {
          ++line;
          line_start = i + 1;
        }
      }
      i = end + 2;
      continue;
    }
    Tok kind = Tok::kPunct;
    if (is_ident_start(c)) {
      kind = Tok::kIdent;
      while (i < s.size() && is_ident_char(s[i])) {
        ++i;
      }
    } else if (is_digit(c) || (c == '.' && is_digit(at(i + 1)))) {
      kind = Tok::kNumber;
      const bool hex = c == '0' && (at(i + 1) == 'x' || at(i + 1) == 'X');
      while (i < s.size()) {
        const char x = s[i];
        const char prev = i > begin ? s[i - 1] : '\0';
        if (is_ident_char(x) || x == '.' || (!hex && (x == '+' || x == '-') && (prev == 'e' || prev == 'E'))) {
          ++i;
        } else {
          break;
        }
      }
    } else if (c == '"' || c == '\'') {
      kind = c == '"' ? Tok::kString : Tok::kChar;
      ++i;
      while (true) {
        if (i >= s.size() || s[i] == '\n') {
          fail_at(line, col(begin),
                  kind == Tok::kString ? "string literal never closed" : "character literal never closed");
        }
        if (s[i] == '\\') {
          i += 2;
          continue;
        }
        if (s[i++] == c) {
          break;
        }
      }
      i = std::min(i, s.size());
    } else if (c == ':' && at(i + 1) == ':') {
      i += 2;
    } else if (std::strchr("{}()[]<>;,=@:+-*/%|^&~", c) != nullptr) {
      ++i;
    } else {
      const unsigned code = static_cast<unsigned char>(c);
      fail_at(line, col(begin),
              code >= 0x20 && code < 0x7f ? std::string("unexpected character '") + c + "'"
                                          : "unexpected byte 0x" + std::string(1, "0123456789abcdef"[code >> 4]) +
                                                "0123456789abcdef"[code & 15]);
    }
    out.push_back(Token{kind, s.substr(begin, i - begin), line, col(begin)});
  }
  out.push_back(Token{Tok::kEnd, {}, line, col(i)});
  return out;
}

// ---- Parser ---------------------------------------------------------------------------------------

enum class SymKind : std::uint8_t { kModule, kStruct, kEnum, kEnumerator, kTypedef, kConst };

struct Symbol {
  SymKind kind;
  std::uint32_t index = 0;  // kStruct: in structs; kEnum: in enums; kTypedef: in typedefs
  Int128 value = 0;         // kConst (integer): its value
  bool integer = false;     // kConst: an integer constant
};

struct Annotations {
  enum class Ext : std::uint8_t { kNone, kFinal, kAppendable, kMutable } ext = Ext::kNone;
  bool optional = false;
  std::optional<Int128> value;
  std::optional<Int128> bit_bound;
};

const std::set<std::string_view, std::less<>>& keywords() {
  static const std::set<std::string_view, std::less<>> k = {
      "module", "struct", "enum",   "union",   "const", "typedef",   "sequence",  "string",   "wstring", "boolean",
      "octet",  "char",   "wchar",  "short",   "long",  "unsigned",  "float",     "double",   "int8",    "uint8",
      "int16",  "uint16", "int32",  "uint32",  "int64", "uint64",    "TRUE",      "FALSE",    "any",     "fixed",
      "native", "void",   "bitset", "bitmask", "map",   "interface", "exception", "valuetype"};
  return k;
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, Schema::Data& d) : toks_(std::move(tokens)), d_(d) {}

  void run() { definitions(nullptr); }

 private:
  // -- tokens --
  const Token& peek(std::size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  const Token& next() {
    const Token& t = peek();
    if (pos_ + 1 < toks_.size()) {
      ++pos_;
    }
    return t;
  }
  bool is(std::string_view text, std::size_t k = 0) const {
    const Token& t = peek(k);
    return (t.kind == Tok::kPunct || t.kind == Tok::kIdent) && t.text == text;
  }
  bool accept(std::string_view text) {
    if (!is(text)) {
      return false;
    }
    next();
    return true;
  }
  static std::string found(const Token& t) {
    if (t.kind == Tok::kEnd) {
      return ", found the end of the text";
    }
    std::string text(t.text.substr(0, 40));
    return ", found " + (t.kind == Tok::kString || t.kind == Tok::kChar ? text : "'" + text + "'");
  }
  [[noreturn]] void fail(const Token& t, const std::string& what) const { fail_at(t.line, t.col, what); }
  /// "expected X": placed right after the previous token (where the missing text belongs).
  [[noreturn]] void fail_expected(const std::string& what) const {
    const Token& t = peek();
    if (pos_ > 0) {
      const Token& prev = toks_[pos_ - 1];
      fail_at(prev.line, prev.col + static_cast<int>(prev.text.size()), "expected " + what + found(t));
    }
    fail(t, "expected " + what + found(t));
  }
  void expect(std::string_view text, const std::string& context) {
    if (!accept(text)) {
      fail_expected("'" + std::string(text) + "' " + context);
    }
  }
  std::string identifier(const std::string& what) {
    const Token& t = peek();
    if (t.kind != Tok::kIdent || keywords().count(t.text) != 0) {
      fail_expected(what);
    }
    next();
    // An escaped identifier (_struct) stands for the name without its underscore.
    return std::string(t.text.size() > 1 && t.text[0] == '_' ? t.text.substr(1) : t.text);
  }

  // -- scopes and symbols --
  std::string qualify(const std::string& name) const {
    std::string full;
    for (const std::string& m : scope_) {
      full += m + "::";
    }
    return full + name;
  }
  void declare(const Token& at, const std::string& full, const Symbol& sym) {
    if (!symbols_.emplace(full, sym).second) {
      fail(at, "redefinition of '" + full + "'");
    }
  }
  /// A scoped name as written ("::a::B", "B::C"), resolved from the innermost module outward.
  std::pair<std::string, const Symbol*> scoped_name(const std::string& what) {
    std::string written;
    const bool absolute = accept("::");
    if (absolute) {
      written = "::";
    }
    std::string name = identifier(what);
    written += name;
    while (is("::")) {
      next();
      const std::string part = identifier("a name after '::'");
      name += "::" + part;
      written += "::" + part;
    }
    if (absolute) {
      const auto it = symbols_.find(name);
      return {written, it == symbols_.end() ? nullptr : &it->second};
    }
    for (std::size_t k = scope_.size() + 1; k-- > 0;) {
      std::string candidate;
      for (std::size_t i = 0; i < k; ++i) {
        candidate += scope_[i] + "::";
      }
      candidate += name;
      const auto it = symbols_.find(candidate);
      if (it != symbols_.end()) {
        return {written, &it->second};
      }
    }
    return {written, nullptr};
  }

  // -- annotations --
  Annotations annotations() {
    Annotations a;
    while (is("@")) {
      next();
      const Token& at = peek();
      std::string name = identifier("an annotation name after '@'");
      while (accept("::")) {
        name = identifier("an annotation name after '::'");
      }
      if (name == "final") {
        a.ext = Annotations::Ext::kFinal;
      } else if (name == "appendable") {
        a.ext = Annotations::Ext::kAppendable;
      } else if (name == "mutable") {
        a.ext = Annotations::Ext::kMutable;
      } else if (name == "optional") {
        a.optional = true;
      }
      if (!accept("(")) {
        continue;
      }
      if (name == "value" || name == "bit_bound") {
        const Int128 v = const_expr(false);
        (name == "value" ? a.value : a.bit_bound) = v;
        expect(")", "closing @" + name + "(");
      } else if (name == "extensibility") {
        const Token& kind = next();
        if (kind.text == "FINAL") {
          a.ext = Annotations::Ext::kFinal;
        } else if (kind.text == "APPENDABLE") {
          a.ext = Annotations::Ext::kAppendable;
        } else if (kind.text == "MUTABLE") {
          a.ext = Annotations::Ext::kMutable;
        } else {
          fail(kind, "expected FINAL, APPENDABLE or MUTABLE in @extensibility" + found(kind));
        }
        expect(")", "closing @extensibility(");
      } else {
        if (name == "optional" && is("FALSE")) {
          a.optional = false;
        }
        for (int open = 1; open > 0;) {  // arguments of other annotations: skipped
          const Token& t = next();
          if (t.kind == Tok::kEnd) {
            fail(at, "annotation @" + name + "( never closed");
          }
          open += t.kind == Tok::kPunct && t.text == "(" ? 1 : t.kind == Tok::kPunct && t.text == ")" ? -1 : 0;
        }
      }
    }
    return a;
  }

  // -- constant expressions --
  static void check_range(const Token& at, Int128 v) {
    if (v < kConstMin || v > kConstMax) {
      fail_at(at.line, at.col, "constant expression out of 64-bit range");
    }
  }
  /// Shifts are off inside template arguments, where '>>' closes two of them.
  Int128 const_expr(bool in_template) {
    if (++expr_depth_ > kMaxExprDepth) {
      fail(peek(), "constant expression nested too deeply");
    }
    Int128 v = xor_expr(in_template);
    while (is("|")) {
      const Token& op = next();
      v |= xor_expr(in_template);
      check_range(op, v);
    }
    --expr_depth_;
    return v;
  }
  Int128 xor_expr(bool t) {
    Int128 v = and_expr(t);
    while (is("^")) {
      const Token& op = next();
      v ^= and_expr(t);
      check_range(op, v);
    }
    return v;
  }
  Int128 and_expr(bool t) {
    Int128 v = shift_expr(t);
    while (is("&")) {
      next();
      v &= shift_expr(t);
    }
    return v;
  }
  bool shift_here(bool in_template) const {
    if (in_template) {
      return false;
    }
    const Token& a = peek();
    const Token& b = peek(1);
    return (is("<") || is(">")) && b.kind == Tok::kPunct && b.text == a.text && b.line == a.line && b.col == a.col + 1;
  }
  Int128 shift_expr(bool t) {
    Int128 v = add_expr(t);
    while (shift_here(t)) {
      const Token& op = next();
      next();
      const Token& rhs_at = peek();
      const Int128 n = add_expr(t);
      if (n < 0 || n > 63) {
        fail(rhs_at, "shift count " + to_string(n) + " is not in [0, 63]");
      }
      v = op.text == "<" ? v << static_cast<int>(n) : v >> static_cast<int>(n);
      check_range(op, v);
    }
    return v;
  }
  Int128 add_expr(bool t) {
    Int128 v = mul_expr(t);
    while (is("+") || is("-")) {
      const Token& op = next();
      const Int128 r = mul_expr(t);
      v = op.text == "+" ? v + r : v - r;
      check_range(op, v);
    }
    return v;
  }
  Int128 mul_expr(bool t) {
    Int128 v = unary_expr(t);
    while (is("*") || is("/") || is("%")) {
      const Token& op = next();
      const Int128 r = unary_expr(t);
      if (op.text == "*") {
        if (__builtin_mul_overflow(v, r, &v)) {
          fail(op, "constant expression out of 64-bit range");
        }
      } else if (r == 0) {
        fail(op, "division by zero in a constant expression");
      } else {
        v = op.text == "/" ? v / r : v % r;
      }
      check_range(op, v);
    }
    return v;
  }
  Int128 unary_expr(bool t) {
    if (is("-") || is("+") || is("~")) {
      if (++expr_depth_ > kMaxExprDepth) {
        fail(peek(), "constant expression nested too deeply");
      }
      const Token& op = next();
      const Int128 v = unary_expr(t);
      --expr_depth_;
      const Int128 r = op.text == "-" ? -v : op.text == "~" ? ~v : v;
      check_range(op, r);
      return r;
    }
    return primary_expr();
  }
  Int128 primary_expr() {
    const Token& t = peek();
    if (accept("(")) {
      const Int128 v = const_expr(false);
      expect(")", "closing '('");
      return v;
    }
    if (t.kind == Tok::kNumber) {
      next();
      return integer_literal(t);
    }
    if (t.kind == Tok::kIdent || is("::")) {
      const auto [name, sym] = scoped_name("an integer constant");
      if (sym == nullptr) {
        fail(t, "unknown constant '" + name + "'");
      }
      if (sym->kind != SymKind::kConst || !sym->integer) {
        fail(t, "'" + name + "' is not an integer constant");
      }
      return sym->value;
    }
    fail_expected("an integer constant");
  }
  static Int128 integer_literal(const Token& t) {
    std::string_view s = t.text;
    unsigned base = 10;
    if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
      base = 16;
      s.remove_prefix(2);
    } else if (s.size() > 1 && s[0] == '0') {
      base = 8;
      s.remove_prefix(1);
    }
    UInt128 v = 0;
    for (const char c : s) {
      unsigned digit = 99;
      if (c >= '0' && c <= '9') {
        digit = static_cast<unsigned>(c - '0');
      } else if (c >= 'a' && c <= 'f') {
        digit = static_cast<unsigned>(c - 'a' + 10);
      } else if (c >= 'A' && c <= 'F') {
        digit = static_cast<unsigned>(c - 'A' + 10);
      }
      if (digit >= base) {
        fail_at(t.line, t.col, "expected an integer constant, found '" + std::string(t.text) + "'");
      }
      v = v * base + digit;
      if (v > static_cast<UInt128>(kConstMax)) {
        fail_at(t.line, t.col, "integer literal " + std::string(t.text) + " does not fit 64 bits");
      }
    }
    return static_cast<Int128>(v);
  }
  std::uint32_t positive(const Token& at, Int128 v, Int128 max, const std::string& what) const {
    if (v < 1 || v > max) {
      fail(at, what + " " + to_string(v) + " is not in [1, " + to_string(max) + "]");
    }
    return static_cast<std::uint32_t>(v);
  }

  // -- types --
  Type type_spec(int depth) {
    const Token& t = peek();
    const auto simple = [&](Kind k) {
      next();
      Type r;
      r.kind = k;
      return r;
    };
    static const std::map<std::string_view, Kind> kSimple = {
        {"boolean", Kind::kBool}, {"octet", Kind::kUInt8},   {"char", Kind::kChar},   {"int8", Kind::kInt8},
        {"uint8", Kind::kUInt8},  {"short", Kind::kInt16},   {"int16", Kind::kInt16}, {"uint16", Kind::kUInt16},
        {"int32", Kind::kInt32},  {"uint32", Kind::kUInt32}, {"int64", Kind::kInt64}, {"uint64", Kind::kUInt64},
        {"float", Kind::kFloat},  {"double", Kind::kDouble}};
    if (t.kind == Tok::kIdent) {
      if (const auto it = kSimple.find(t.text); it != kSimple.end()) {
        return simple(it->second);
      }
      if (t.text == "long") {
        if (is("long", 1)) {
          next();
          return simple(Kind::kInt64);
        }
        if (is("double", 1)) {
          fail(t, "long double is not supported");
        }
        return simple(Kind::kInt32);
      }
      if (t.text == "unsigned") {
        next();
        if (is("short")) {
          return simple(Kind::kUInt16);
        }
        if (is("long")) {
          if (is("long", 1)) {
            next();
            return simple(Kind::kUInt64);
          }
          return simple(Kind::kUInt32);
        }
        fail_expected("'short' or 'long' after 'unsigned'");
      }
      if (t.text == "string") {
        next();
        Type r;
        r.kind = Kind::kString;
        if (accept("<")) {
          const Token& at = peek();
          r.bound = positive(at, const_expr(true), UINT32_MAX - 1, "string bound");
          expect(">", "closing string<");
        }
        return r;
      }
      if (t.text == "sequence") {
        next();
        if (depth >= Schema::kMaxDepth) {
          fail(t, "types nested deeper than " + std::to_string(Schema::kMaxDepth) + " levels");
        }
        expect("<", "after 'sequence'");
        Type element = type_spec(depth + 1);
        Type r;
        r.kind = Kind::kSequence;
        if (accept(",")) {
          const Token& at = peek();
          r.bound = positive(at, const_expr(true), UINT32_MAX, "sequence bound");
        }
        expect(">", "closing sequence<");
        r.depth = element.depth + 1;
        if (r.depth > Schema::kMaxDepth) {
          fail(t, "types nested deeper than " + std::to_string(Schema::kMaxDepth) + " levels");
        }
        r.ref = static_cast<std::uint32_t>(d_.types.size());
        d_.types.push_back(std::move(element));
        return r;
      }
      if (t.text == "wchar" || t.text == "wstring" || t.text == "any" || t.text == "fixed" || t.text == "map" ||
          t.text == "Object" || t.text == "ValueBase" || t.text == "void") {
        fail(t, "type '" + std::string(t.text) + "' is not supported");
      }
    }
    if (t.kind != Tok::kIdent && !is("::")) {
      fail_expected("a type");
    }
    const auto [name, sym] = scoped_name("a type");
    if (sym == nullptr) {
      fail(t, "unknown type '" + name + "'");
    }
    Type r;
    switch (sym->kind) {
      case SymKind::kStruct: {
        const Struct& s = d_.structs[sym->index];
        if (!s.complete) {
          fail(t, sym->index == current_struct_
                      ? "struct " + s.name + " contains itself"
                      : "struct " + s.name + " is used before its definition (recursive types are not supported)");
        }
        r.kind = Kind::kStruct;
        r.ref = sym->index;
        r.depth = s.depth;
        return r;
      }
      case SymKind::kEnum:
        r.kind = Kind::kEnum;
        r.ref = sym->index;
        return r;
      case SymKind::kTypedef:
        return typedefs_[sym->index];
      default:
        fail(t, "'" + name + "' is not a type");
    }
  }
  /// Array dimensions after a declarator's name, in front of those the type already has.
  Type declarator_dims(const Type& base, const Token& name_at) {
    Type t = base;
    std::vector<std::uint32_t> dims;
    while (is("[")) {
      next();
      const Token& at = peek();
      dims.push_back(positive(at, const_expr(false), static_cast<Int128>(Schema::kMaxColumns), "array size"));
      expect("]", "after array size");
    }
    if (dims.empty()) {
      return t;
    }
    dims.insert(dims.end(), base.dims.begin(), base.dims.end());
    std::uint64_t count = 1;
    for (const std::uint32_t dim : dims) {
      count *= dim;
      if (count > Schema::kMaxColumns) {
        fail(name_at, "array " + std::string(name_at.text) + " has more than " + std::to_string(Schema::kMaxColumns) +
                          " elements");
      }
    }
    if (dims.size() > kMaxDims) {
      fail(name_at,
           "array " + std::string(name_at.text) + " has more than " + std::to_string(kMaxDims) + " dimensions");
    }
    t.dims = std::move(dims);
    return t;
  }
  /// Why a type cannot be decoded ("" when it can).
  std::string unsupported(const Type& type) const {
    const Type* t = &type;
    while (t->kind == Kind::kSequence) {
      t = &d_.types[t->ref];
    }
    if (t->kind == Kind::kStruct) {
      return d_.structs[t->ref].unsupported;
    }
    return t->kind == Kind::kEnum ? d_.enums[t->ref].unsupported : std::string();
  }

  // -- definitions --
  void definitions(const std::string* module) {
    while (true) {
      if (module != nullptr && is("}")) {
        return;
      }
      if (peek().kind == Tok::kEnd) {
        if (module != nullptr) {
          fail_expected("'}' closing module " + *module);
        }
        return;
      }
      const Annotations a = annotations();
      const Token& t = peek();
      if (t.kind == Tok::kIdent && t.text == "module") {
        module_dcl();
      } else if (t.kind == Tok::kIdent && t.text == "struct") {
        struct_dcl(a);
      } else if (t.kind == Tok::kIdent && t.text == "enum") {
        enum_dcl(a);
      } else if (t.kind == Tok::kIdent && t.text == "const") {
        const_dcl();
      } else if (t.kind == Tok::kIdent && t.text == "typedef") {
        typedef_dcl();
      } else if (t.kind == Tok::kIdent &&
                 (t.text == "union" || t.text == "bitset" || t.text == "bitmask" || t.text == "interface" ||
                  t.text == "valuetype" || t.text == "exception" || t.text == "native")) {
        fail(t, std::string(t.text) + " definitions are not supported");
      } else {
        fail(t, "expected a definition (module, struct, enum, const or typedef)" + found(t));
      }
    }
  }

  void module_dcl() {
    const Token& kw = next();
    const Token& at = peek();
    const std::string name = identifier("a module name after 'module'");
    const std::string full = qualify(name);
    if (const auto it = symbols_.find(full); it == symbols_.end()) {
      symbols_.emplace(full, Symbol{SymKind::kModule});
    } else if (it->second.kind != SymKind::kModule) {
      fail(at, "redefinition of '" + full + "'");
    }
    if (static_cast<int>(scope_.size()) >= kMaxModuleDepth) {
      fail(kw, "modules nested deeper than " + std::to_string(kMaxModuleDepth) + " levels");
    }
    expect("{", "after module " + full);
    scope_.push_back(name);
    definitions(&full);
    scope_.pop_back();
    next();  // '}'
    expect(";", "after module " + full);
  }

  void struct_dcl(const Annotations& a) {
    next();  // 'struct'
    const Token& at = peek();
    const std::string full = qualify(identifier("a struct name after 'struct'"));
    const auto it = symbols_.find(full);
    if (it != symbols_.end() &&
        (it->second.kind != SymKind::kStruct || (d_.structs[it->second.index].complete && !is(";")))) {
      fail(at, "redefinition of '" + full + "'");
    }
    std::uint32_t index = 0;
    if (it != symbols_.end()) {
      index = it->second.index;
    } else {
      index = static_cast<std::uint32_t>(d_.structs.size());
      d_.structs.emplace_back().name = full;
      symbols_.emplace(full, Symbol{SymKind::kStruct, index});
    }
    if (accept(";")) {  // forward declaration
      return;
    }
    Struct s;
    s.name = full;
    if (a.ext == Annotations::Ext::kAppendable || a.ext == Annotations::Ext::kMutable) {
      s.unsupported = std::string(a.ext == Annotations::Ext::kAppendable ? "@appendable" : "@mutable") + " struct " +
                      full + ": only @final structs are decoded";
    }
    current_struct_ = index;
    std::set<std::string, std::less<>> member_names;
    if (accept(":")) {
      const Token& base_at = peek();
      const Type base = type_spec(0);
      if (base.kind != Kind::kStruct || !base.dims.empty()) {
        fail(base_at, "the base of struct " + full + " is not a struct");
      }
      const Struct& b = d_.structs[base.ref];
      s.members = b.members;
      for (const Member& m : s.members) {
        member_names.insert(m.name);
      }
      if (s.unsupported.empty() && !b.unsupported.empty()) {
        s.unsupported = "base " + b.name + ": " + b.unsupported;
      }
    }
    expect("{", "after struct " + full);
    while (!is("}")) {
      if (peek().kind == Tok::kEnd) {
        fail_expected("'}' closing struct " + full);
      }
      const Annotations ma = annotations();
      const Type base = type_spec(0);
      while (true) {
        const Token& name_at = peek();
        const std::string name = identifier("a member name");
        Type type = declarator_dims(base, name_at);
        if (!member_names.insert(name).second) {
          std::string what = "duplicate member '";
          what.append(name).append("' in struct ").append(full);
          fail(name_at, what);
        }
        if (s.unsupported.empty() && ma.optional) {
          s.unsupported.append("member ").append(name).append(" is @optional");
        }
        if (const std::string why = unsupported(type); s.unsupported.empty() && !why.empty()) {
          s.unsupported.append("member ").append(name).append(": ").append(why);
        }
        s.members.push_back(Member{name, std::move(type)});
        if (accept(",")) {
          continue;
        }
        expect(";", "after member " + name);
        break;
      }
    }
    next();  // '}'
    current_struct_ = UINT32_MAX;
    if (s.members.empty()) {
      fail(at, "struct " + full + " has no members");
    }
    layout(s, at);
    expect(";", "after struct " + full);
    s.complete = true;
    d_.structs[index] = std::move(s);
    d_.struct_index.emplace(full, index);
  }

  void push_op(Struct& s, const Op& op) {
    if (!s.ops.empty() && op.kind != Kind::kDHeader) {
      Op& last = s.ops.back();
      if (last.kind == op.kind && last.bound == op.bound && last.ref == op.ref) {
        last.count += op.count;
        return;
      }
    }
    s.ops.push_back(op);
    ++total_ops_;
  }
  /// The flat layout: one op per run of same-typed columns, nested structs inlined.
  void layout(Struct& s, const Token& at) {
    for (const Member& m : s.members) {
      std::uint64_t count = 1;
      for (const std::uint32_t dim : m.type.dims) {
        count *= dim;
      }
      const Struct* sub = m.type.kind == Kind::kStruct ? &d_.structs[m.type.ref] : nullptr;
      const std::uint64_t columns = count * (sub != nullptr ? sub->columns : 1);
      if (s.columns + columns > Schema::kMaxColumns) {
        fail(at, "struct " + s.name + " has more than " + std::to_string(Schema::kMaxColumns) +
                     " columns (array elements counted one by one)");
      }
      s.columns += static_cast<std::size_t>(columns);
      s.min_size += min_size(d_, m.type);
      s.depth = std::max(s.depth, m.type.depth + 1);
      if (s.depth > Schema::kMaxDepth) {
        fail(at, "struct " + s.name + " nests types deeper than " + std::to_string(Schema::kMaxDepth) + " levels");
      }
      if (!m.type.dims.empty() && !is_primitive(m.type.kind)) {
        push_op(s, Op{Kind::kDHeader, 1, 0, 0});
      }
      if (sub == nullptr) {
        push_op(s, Op{m.type.kind, static_cast<std::uint32_t>(count), m.type.bound, m.type.ref});
        continue;
      }
      if (total_ops_ + count * sub->ops.size() > kMaxOps) {
        fail(at, "the schema's structs flatten to more than " + std::to_string(kMaxOps) + " layout entries");
      }
      for (std::uint64_t i = 0; i < count; ++i) {
        for (const Op& op : sub->ops) {
          push_op(s, op);
        }
      }
    }
  }

  void enum_dcl(const Annotations& a) {
    next();  // 'enum'
    const Token& at = peek();
    const std::string full = qualify(identifier("an enum name after 'enum'"));
    const auto index = static_cast<std::uint32_t>(d_.enums.size());
    declare(at, full, Symbol{SymKind::kEnum, index});
    Enum e;
    e.name = full;
    if (a.bit_bound && *a.bit_bound != 32) {
      e.unsupported =
          "enum " + full + " has @bit_bound(" + to_string(*a.bit_bound) + "): only 32-bit enums are decoded";
    }
    expect("{", "after enum " + full);
    Int128 value = 0;
    while (true) {
      const Annotations ea = annotations();
      const Token& name_at = peek();
      const std::string name = identifier("an enumerator name");
      if (ea.value) {
        value = *ea.value;
      }
      if (value < INT32_MIN || value > INT32_MAX) {
        fail(name_at, "enumerator " + name + " = " + to_string(value) + " does not fit 32 bits");
      }
      declare(name_at, qualify(name), Symbol{SymKind::kEnumerator});
      e.by_value.emplace_back(static_cast<std::int32_t>(value), static_cast<std::uint32_t>(e.names.size()));
      e.dense = e.dense && value == static_cast<Int128>(e.names.size());
      e.names.push_back(name);
      ++value;
      if (accept(",")) {
        if (is("}")) {
          break;
        }
        continue;
      }
      if (is("}")) {
        break;
      }
      fail_expected("',' or '}' after enumerator " + name);
    }
    next();  // '}'
    std::stable_sort(e.by_value.begin(), e.by_value.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    d_.enums.push_back(std::move(e));
    expect(";", "after enum " + full);
  }

  void const_dcl() {
    next();  // 'const'
    const Token& type_at = peek();
    const Type type = type_spec(0);
    const Token& at = peek();
    const std::string name = identifier("a constant name");
    expect("=", "after const " + name);
    Symbol sym{SymKind::kConst};
    if (type.dims.empty() && is_integer(type.kind)) {
      const Token& value_at = peek();
      const Int128 v = const_expr(false);
      const std::size_t bits = 8 * primitive_size(type.kind);
      const bool is_signed = type.kind == Kind::kInt8 || type.kind == Kind::kInt16 || type.kind == Kind::kInt32 ||
                             type.kind == Kind::kInt64;
      const Int128 lo = is_signed ? -(static_cast<Int128>(1) << (bits - 1)) : 0;
      const Int128 hi = is_signed ? (static_cast<Int128>(1) << (bits - 1)) - 1 : (static_cast<Int128>(1) << bits) - 1;
      if (v < lo || v > hi) {
        fail(value_at,
             "const " + name + " = " + to_string(v) + " does not fit its type (" + std::string(type_at.text) + ")");
      }
      sym.integer = true;
      sym.value = v;
    } else {  // strings, floats, booleans, enumerators: not usable as sizes, so not evaluated
      while (!is(";") && peek().kind != Tok::kEnd) {
        next();
      }
    }
    expect(";", "after const " + name);
    declare(at, qualify(name), sym);
  }

  void typedef_dcl() {
    next();  // 'typedef'
    const Type base = type_spec(0);
    while (true) {
      const Token& at = peek();
      const std::string name = identifier("a type name");
      Type t = declarator_dims(base, at);
      declare(at, qualify(name), Symbol{SymKind::kTypedef, static_cast<std::uint32_t>(typedefs_.size())});
      typedefs_.push_back(std::move(t));
      if (accept(",")) {
        continue;
      }
      expect(";", "after typedef " + name);
      return;
    }
  }

  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  Schema::Data& d_;
  std::map<std::string, Symbol, std::less<>> symbols_;
  std::vector<Type> typedefs_;
  std::vector<std::string> scope_;
  std::uint32_t current_struct_ = UINT32_MAX;
  std::size_t total_ops_ = 0;
  int expr_depth_ = 0;
};

// ---- Decoder --------------------------------------------------------------------------------------

template <class T>
void append_number(std::string& out, T v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

template <class U>
U byteswap(U v) {
  if constexpr (sizeof(U) == 2) {
    return __builtin_bswap16(v);
  } else if constexpr (sizeof(U) == 4) {
    return __builtin_bswap32(v);
  } else if constexpr (sizeof(U) == 8) {
    return __builtin_bswap64(v);
  } else {
    return v;
  }
}

class Reader {
 public:
  Reader(const Schema::Data& d, std::span<const std::uint8_t> cdr, bool swap, bool xcdr2)
      : d_(d), p_(cdr.data()), n_(cdr.size()), swap_(swap), xcdr2_(xcdr2), max_align_(xcdr2 ? 4 : 8) {}

  /// Appends the text of one leaf (anything but a struct) to out.
  bool leaf(Kind kind, std::uint32_t bound, std::uint32_t ref, std::string& out) {
    switch (kind) {
      case Kind::kBool: {
        std::uint8_t v = 0;
        if (!read(v, "boolean")) {
          return false;
        }
        if (v > 1) {
          return fail(start_, "boolean " + std::to_string(v) + " is neither 0 nor 1");
        }
        out += v != 0 ? "true" : "false";
        return true;
      }
      case Kind::kChar: {
        std::uint8_t v = 0;
        if (!read(v, "char")) {
          return false;
        }
        if (v != 0) {
          out += static_cast<char>(v);
        }
        return true;
      }
      case Kind::kInt8:
        return number<std::uint8_t, std::int8_t>(out, "int8");
      case Kind::kUInt8:
        return number<std::uint8_t, std::uint8_t>(out, "uint8");
      case Kind::kInt16:
        return number<std::uint16_t, std::int16_t>(out, "int16");
      case Kind::kUInt16:
        return number<std::uint16_t, std::uint16_t>(out, "uint16");
      case Kind::kInt32:
        return number<std::uint32_t, std::int32_t>(out, "int32");
      case Kind::kUInt32:
        return number<std::uint32_t, std::uint32_t>(out, "uint32");
      case Kind::kInt64:
        return number<std::uint64_t, std::int64_t>(out, "int64");
      case Kind::kUInt64:
        return number<std::uint64_t, std::uint64_t>(out, "uint64");
      case Kind::kFloat:
        return number<std::uint32_t, float>(out, "float");
      case Kind::kDouble:
        return number<std::uint64_t, double>(out, "double");
      case Kind::kEnum:
        return enumerator(d_.enums[ref], out);
      case Kind::kString:
        return string(bound, out);
      case Kind::kSequence:
        return sequence(bound, ref, out);
      case Kind::kStruct:
      case Kind::kDHeader:
        break;
    }
    return fail(pos_, "internal error: no leaf");
  }

  /// XCDR2's size header in front of an array or sequence of non-primitive elements (checked, skipped).
  bool dheader() {
    if (!xcdr2_) {
      return true;
    }
    std::uint32_t size = 0;
    if (!read(size, "DHEADER")) {
      return false;
    }
    if (size > n_ - pos_) {
      return fail(start_, "DHEADER " + std::to_string(size) + " runs past the message's end" + end_text());
    }
    return true;
  }

  std::size_t fail_offset() const { return fail_offset_; }
  const std::string& what() const { return what_; }

 private:
  bool fail(std::size_t at, std::string what) {
    fail_offset_ = at;
    what_ = std::move(what);
    return false;
  }
  std::string end_text() const { return " (" + std::to_string(n_) + " bytes)"; }

  template <class U>
  bool read(U& v, const char* what) {
    const std::size_t align = std::min(sizeof(U), max_align_);
    const std::size_t start = pos_ + (align - (pos_ - 4) % align) % align;
    if (start > n_ || n_ - start < sizeof(U)) {
      return fail(start <= n_ ? start : pos_,
                  std::to_string(sizeof(U)) + "-byte " + what + " runs past the message's end" + end_text());
    }
    std::memcpy(&v, p_ + start, sizeof(U));
    if (swap_) {
      v = byteswap(v);
    }
    start_ = start;
    pos_ = start + sizeof(U);
    return true;
  }

  template <class U, class T>
  bool number(std::string& out, const char* what) {
    U raw = 0;
    if (!read(raw, what)) {
      return false;
    }
    if constexpr (std::is_floating_point_v<T>) {
      append_number(out, std::bit_cast<T>(raw));
    } else if constexpr (sizeof(T) == 1) {
      append_number(out, static_cast<int>(static_cast<T>(raw)));
    } else {
      append_number(out, static_cast<T>(raw));
    }
    return true;
  }

  bool enumerator(const Enum& e, std::string& out) {
    std::uint32_t raw = 0;
    if (!read(raw, "enum")) {
      return false;
    }
    const auto v = static_cast<std::int32_t>(raw);
    if (e.dense) {
      if (v >= 0 && static_cast<std::size_t>(v) < e.names.size()) {
        out += e.names[static_cast<std::size_t>(v)];
        return true;
      }
    } else {
      const auto it = std::lower_bound(e.by_value.begin(), e.by_value.end(), v,
                                       [](const auto& entry, std::int32_t x) { return entry.first < x; });
      if (it != e.by_value.end() && it->first == v) {
        out += e.names[it->second];
        return true;
      }
    }
    append_number(out, v);
    return true;
  }

  bool string(std::uint32_t bound, std::string& out) {
    std::uint32_t length = 0;
    if (!read(length, "string length")) {
      return false;
    }
    if (length == 0) {  // some writers send "" without its terminator
      return true;
    }
    if (length > n_ - pos_) {
      return fail(start_, "string length " + std::to_string(length) + " runs past the message's end" + end_text());
    }
    if (bound != 0 && length - 1 > bound) {
      return fail(start_, "string of " + std::to_string(length - 1) + " characters exceeds its bound of " +
                              std::to_string(bound));
    }
    if (p_[pos_ + length - 1] != 0) {
      return fail(start_, "string of length " + std::to_string(length) + " has no NUL terminator");
    }
    out.append(reinterpret_cast<const char*>(p_ + pos_), length - 1);
    pos_ += length;
    return true;
  }

  bool sequence(std::uint32_t bound, std::uint32_t element, std::string& out) {
    const Type& e = d_.types[element];
    if ((!e.dims.empty() || !is_primitive(e.kind)) && !dheader()) {
      return false;
    }
    std::uint32_t length = 0;
    if (!read(length, "sequence length")) {
      return false;
    }
    if (bound != 0 && length > bound) {
      return fail(start_,
                  "sequence length " + std::to_string(length) + " exceeds its bound of " + std::to_string(bound));
    }
    if (length > (n_ - pos_) / min_size(d_, e)) {
      return fail(start_, "sequence length " + std::to_string(length) + " runs past the message's end" + end_text());
    }
    out += '[';
    for (std::uint32_t i = 0; i < length; ++i) {
      if (i != 0) {
        out += ' ';
      }
      if (!value(e, 0, out)) {
        return false;
      }
    }
    out += ']';
    return true;
  }

  /// One element of a sequence: arrays as [x y z], structs as {a b c}.
  bool value(const Type& t, std::size_t dim, std::string& out) {
    if (dim < t.dims.size()) {
      if (dim == 0 && !is_primitive(t.kind) && !dheader()) {
        return false;
      }
      out += '[';
      for (std::uint32_t i = 0; i < t.dims[dim]; ++i) {
        if (i != 0) {
          out += ' ';
        }
        if (!value(t, dim + 1, out)) {
          return false;
        }
      }
      out += ']';
      return true;
    }
    if (t.kind != Kind::kStruct) {
      return leaf(t.kind, t.bound, t.ref, out);
    }
    out += '{';
    const Struct& s = d_.structs[t.ref];
    for (std::size_t i = 0; i < s.members.size(); ++i) {
      if (i != 0) {
        out += ' ';
      }
      if (!value(s.members[i].type, 0, out)) {
        return false;
      }
    }
    out += '}';
    return true;
  }

  const Schema::Data& d_;
  const std::uint8_t* p_;
  std::size_t n_;
  bool swap_;
  bool xcdr2_;
  std::size_t max_align_;
  std::size_t pos_ = 4;    // after the encapsulation header
  std::size_t start_ = 0;  // where the last value read began
  std::size_t fail_offset_ = 0;
  std::string what_;
};

void add_columns(const Schema::Data& d, const Type& t, std::size_t dim, std::string& name,
                 std::vector<std::string>& out);

void add_struct_columns(const Schema::Data& d, const Struct& s, std::string& prefix, std::vector<std::string>& out) {
  for (const Member& m : s.members) {
    const std::size_t size = prefix.size();
    prefix += m.name;
    add_columns(d, m.type, 0, prefix, out);
    prefix.resize(size);
  }
}

void add_columns(const Schema::Data& d, const Type& t, std::size_t dim, std::string& name,
                 std::vector<std::string>& out) {
  if (dim < t.dims.size()) {
    for (std::uint32_t i = 0; i < t.dims[dim]; ++i) {
      const std::size_t size = name.size();
      name += '[';
      append_number(name, i);
      name += ']';
      add_columns(d, t, dim + 1, name, out);
      name.resize(size);
    }
  } else if (t.kind == Kind::kStruct) {
    name += '.';
    add_struct_columns(d, d.structs[t.ref], name, out);
  } else {
    out.push_back(name);
  }
}

/// The name columns() gives column index of s, without building the others.
std::string column_name(const Schema::Data& d, const Struct& s, std::size_t index) {
  std::string name;
  const Struct* level = &s;
  while (level != nullptr) {
    const Struct* inner = nullptr;
    for (const Member& m : level->members) {
      std::uint64_t count = 1;
      for (const std::uint32_t dim : m.type.dims) {
        count *= dim;
      }
      const std::uint64_t each = m.type.kind == Kind::kStruct ? d.structs[m.type.ref].columns : 1;
      if (index >= count * each) {
        index -= static_cast<std::size_t>(count * each);
        continue;
      }
      name += m.name;
      std::uint64_t element = index / each;
      index %= each;
      std::uint64_t stride = count;
      for (const std::uint32_t dim : m.type.dims) {
        stride /= dim;
        name += '[';
        append_number(name, element / stride);
        name += ']';
        element %= stride;
      }
      if (m.type.kind == Kind::kStruct) {
        name += '.';
        inner = &d.structs[m.type.ref];
      }
      break;
    }
    level = inner;
  }
  return name;
}

std::string_view unscoped(std::string_view name) {
  return name.size() >= 2 && name.substr(0, 2) == "::" ? name.substr(2) : name;
}

const Struct* find_struct(const Schema::Data& d, std::string_view name) {
  const auto it = d.struct_index.find(unscoped(name));
  return it == d.struct_index.end() ? nullptr : &d.structs[it->second];
}

bool set_error(std::string* error, std::string message) {
  if (error != nullptr) {
    *error = std::move(message);
  }
  return false;
}

}  // namespace

std::optional<Schema> Schema::parse(std::string_view text, std::string* error) {
  auto d = std::make_shared<Data>();
  try {
    Parser(lex(text), *d).run();
  } catch (const ParseError& e) {
    set_error(error, e.message);
    return std::nullopt;
  }
  return Schema(std::move(d));
}

bool Schema::has_struct(std::string_view type_name) const {
  return find_struct(*data_, type_name) != nullptr;
}

std::vector<std::string> Schema::struct_names() const {
  std::vector<std::string> names;
  for (const Struct& s : data_->structs) {
    if (s.complete) {
      names.push_back(s.name);
    }
  }
  return names;
}

bool Schema::columns(std::string_view type_name, std::vector<std::string>& out, std::string* error) const {
  out.clear();
  const Struct* s = find_struct(*data_, type_name);
  if (s == nullptr) {
    return set_error(error, "unknown struct '" + std::string(type_name) + "'");
  }
  out.reserve(s->columns);
  std::string prefix;
  add_struct_columns(*data_, *s, prefix, out);
  return true;
}

bool Schema::floating_columns(std::string_view type_name, std::vector<std::size_t>& out, std::string* error) const {
  out.clear();
  const Struct* s = find_struct(*data_, type_name);
  if (s == nullptr) {
    return set_error(error, "unknown struct '" + std::string(type_name) + "'");
  }
  std::size_t column = 0;
  for (const Op& op : s->ops) {
    if (op.kind == Kind::kDHeader) {
      continue;
    }
    for (std::uint32_t i = 0; i < op.count; ++i, ++column) {
      if (op.kind == Kind::kFloat || op.kind == Kind::kDouble) {
        out.push_back(column);
      }
    }
  }
  return true;
}

bool Schema::decode(std::string_view type_name, std::span<const std::uint8_t> cdr, std::vector<std::string>& values,
                    std::string* error) const {
  const Struct* s = find_struct(*data_, type_name);
  if (s == nullptr) {
    return set_error(error, "unknown struct '" + std::string(type_name) + "'");
  }
  if (!s->unsupported.empty()) {
    return set_error(error, s->name + " cannot be decoded: " + s->unsupported);
  }
  if (cdr.size() < 4) {
    return set_error(error, "byte 0: a message of " + std::to_string(cdr.size()) +
                                " bytes is shorter than its 4-byte encapsulation header");
  }
  const unsigned id = static_cast<unsigned>(cdr[0]) << 8 | cdr[1];
  if (id != 0x0000 && id != 0x0001 && id != 0x0006 && id != 0x0007) {
    static const char* const kNames[] = {"CDR_BE",     "CDR_LE",     "PL_CDR_BE", "PL_CDR_LE", "CDR2_BE", "CDR2_LE",
                                         "PL_CDR2_BE", "PL_CDR2_LE", "D_CDR2_BE", "D_CDR2_LE", "XML",     "XML"};
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%04x", id);
    return set_error(error, std::string("byte 0: encapsulation ") + hex +
                                (id < std::size(kNames) ? std::string(" (") + kNames[id] + ")" : std::string()) +
                                " is not supported: only plain CDR of final types (CDR_BE/LE 0x0000/0x0001, "
                                "PLAIN_CDR2 BE/LE 0x0006/0x0007)");
  }
  const bool big_endian = (id & 1U) == 0;
  Reader r(*data_, cdr, big_endian != (std::endian::native == std::endian::big), id >= 0x0006);
  values.resize(s->columns);
  std::size_t column = 0;
  for (const Op& op : s->ops) {
    bool ok = true;
    if (op.kind == Kind::kDHeader) {
      ok = r.dheader();
    } else {
      for (std::uint32_t i = 0; ok && i < op.count; ++i, ++column) {
        std::string& v = values[column];
        v.clear();
        ok = r.leaf(op.kind, op.bound, op.ref, v);
      }
      column -= ok ? 0 : 1;
    }
    if (!ok) {
      return set_error(
          error, "byte " + std::to_string(r.fail_offset()) + " (" + column_name(*data_, *s, column) + "): " + r.what());
    }
  }
  return true;
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    return std::string(s);
  }
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char c : s) {
    if (c == '"') {
      out += '"';
    }
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace lunar::monitor::omgidl
