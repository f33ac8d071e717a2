// The lexer: indentation (Indent/Dedent from leading whitespace, none inside brackets), names, numbers,
// strings (prefixes, triple quotes, escapes), operators; f-strings and non-decimal literals are refused.
#include "lang/syntax_lexer.hpp"

#include <cerrno>
#include <cstdlib>

namespace rekep::lang::syntax::detail {

namespace {

bool is_name_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

class Lexer {
 public:
  Lexer(std::string_view s, Module& m) : s_(s), m_(m) {}

  std::vector<Token> run() {
    std::vector<int> indents{0};
    bool line_start = true;
    while (true) {
      if (line_start && depth_ == 0) {
        int width = 0;
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) {
          width = s_[pos_] == '\t' ? (width / 8 + 1) * 8 : width + 1;
          advance();
        }
        if (pos_ < s_.size() && (s_[pos_] == '\r' || s_[pos_] == '\f')) {
          advance();
          continue;
        }
        if (pos_ >= s_.size() || s_[pos_] == '\n' || s_[pos_] == '#') {
          if (pos_ < s_.size() && s_[pos_] == '#') {
            const int l = line_;
            const std::size_t b = pos_ + 1;
            while (pos_ < s_.size() && s_[pos_] != '\n') advance();
            std::string c(s_.substr(b, pos_ - b));
            while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
            m_.comments.emplace_back(l, c);
          }
          if (pos_ >= s_.size()) break;
          advance();  // blank line: no tokens
          continue;
        }
        if (width > indents.back()) {
          indents.push_back(width);
          emit(Tk::Indent, "");
        } else {
          while (width < indents.back()) {
            indents.pop_back();
            emit(Tk::Dedent, "");
          }
          if (width != indents.back()) fail(line_, col_, "unindent does not match any outer indentation level");
        }
        line_start = false;
      }
      if (pos_ >= s_.size()) break;
      const char c = s_[pos_];
      if (c == '\n') {
        if (depth_ == 0) {
          emit(Tk::Newline, "");
          line_start = true;
        }
        advance();
        continue;
      }
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f') {
        advance();
        continue;
      }
      if (c == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n') advance();
        continue;
      }
      if (c == '\\') {
        std::size_t p = pos_ + 1;
        if (p < s_.size() && s_[p] == '\r') ++p;
        if (p < s_.size() && s_[p] == '\n') {
          while (pos_ <= p) advance();
          continue;
        }
        fail(line_, col_, "unexpected character after line continuation character");
      }
      if (is_name_start(c)) {
        // string prefixes r, b, u, f (any case, up to two letters) directly followed by a quote
        std::size_t p = pos_;
        while (p < s_.size() && p - pos_ < 2 && std::string_view("rRbBuUfF").find(s_[p]) != std::string_view::npos) ++p;
        if (p > pos_ && p < s_.size() && (s_[p] == '\'' || s_[p] == '"')) {
          const bool fstr = s_.substr(pos_, p - pos_).find_first_of("fF") != std::string_view::npos;
          const int l = line_, co = col_;
          while (pos_ < p) advance();
          string_token(l, co);
          if (fstr) fail(l, co, "f-strings are not supported");
          continue;
        }
        const int l = line_, co = col_;
        const std::size_t b = pos_;
        while (pos_ < s_.size() && (is_name_start(s_[pos_]) || is_digit(s_[pos_]))) advance();
        toks_.push_back({Tk::Name, std::string(s_.substr(b, pos_ - b)), l, co});
        continue;
      }
      if (static_cast<unsigned char>(c) >= 0x80) fail(line_, col_, "non-ASCII character in code");
      if (is_digit(c) || (c == '.' && pos_ + 1 < s_.size() && is_digit(s_[pos_ + 1]))) {
        number();
        continue;
      }
      if (c == '\'' || c == '"') {
        string_token(line_, col_);
        continue;
      }
      op();
    }
    if (!toks_.empty() && toks_.back().kind != Tk::Newline && toks_.back().kind != Tk::Dedent) emit(Tk::Newline, "");
    if (depth_ > 0) fail(line_, col_, "unexpected end of code: unclosed bracket");
    while (indents.size() > 1) {
      indents.pop_back();
      emit(Tk::Dedent, "");
    }
    emit(Tk::End, "");
    return std::move(toks_);
  }

 private:
  std::string_view s_;
  Module& m_;
  std::size_t pos_ = 0;
  int line_ = 1, col_ = 1, depth_ = 0;
  std::vector<Token> toks_;

  void advance() {
    if (s_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }
  void emit(Tk k, std::string t) { toks_.push_back({k, std::move(t), line_, col_}); }

  void string_token(int l, int co) {
    const char q = s_[pos_];
    const bool triple = pos_ + 2 < s_.size() && s_[pos_ + 1] == q && s_[pos_ + 2] == q;
    const std::size_t n = triple ? 3 : 1;
    for (std::size_t i = 0; i < n; ++i) advance();
    std::string value;
    while (true) {
      if (pos_ >= s_.size()) fail(l, co, "unterminated string literal");
      const char c = s_[pos_];
      if (!triple && c == '\n') fail(l, co, "unterminated string literal");
      if (c == '\\' && pos_ + 1 < s_.size()) {
        advance();
        const char e = s_[pos_];
        value += e == 'n' ? '\n' : e == 't' ? '\t' : e;
        advance();
        continue;
      }
      if (c == q && (!triple || (pos_ + 2 < s_.size() && s_[pos_ + 1] == q && s_[pos_ + 2] == q))) {
        for (std::size_t i = 0; i < n; ++i) advance();
        break;
      }
      value += c;
      advance();
    }
    Token t{Tk::String, std::move(value), l, co};
    toks_.push_back(std::move(t));
  }

  void number() {
    const int l = line_, co = col_;
    std::string digits;
    bool is_float = false;
    auto take_digits = [&] {
      while (pos_ < s_.size() && (is_digit(s_[pos_]) || s_[pos_] == '_')) {
        if (s_[pos_] != '_') digits += s_[pos_];
        advance();
      }
    };
    if (s_[pos_] == '0' && pos_ + 1 < s_.size() &&
        std::string_view("xXoObB").find(s_[pos_ + 1]) != std::string_view::npos)
      fail(l, co, "hexadecimal, octal and binary literals are not supported");
    take_digits();
    if (pos_ < s_.size() && s_[pos_] == '.') {
      is_float = true;
      digits += '.';
      advance();
      take_digits();
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      is_float = true;
      digits += 'e';
      advance();
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) {
        digits += s_[pos_];
        advance();
      }
      const std::size_t before = digits.size();
      take_digits();
      if (digits.size() == before) fail(l, co, "invalid decimal literal");
    }
    if (pos_ < s_.size() && (is_name_start(s_[pos_])))
      fail(l, co, "invalid number literal (complex or suffixed numbers are not supported)");
    Token t{Tk::Number, digits, l, co};
    if (is_float) {
      errno = 0;
      t.fval = std::strtod(digits.c_str(), nullptr);
    } else {
      t.is_int = true;
      std::int64_t v = 0;
      for (char d : digits) {
        if (v > (INT64_MAX - (d - '0')) / 10) fail(l, co, "integer literal too large");
        v = v * 10 + (d - '0');
      }
      t.ival = v;
    }
    toks_.push_back(std::move(t));
  }

  void op() {
    static const char* ops[] = {"**=", "//=", ">>=", "<<=", "...", "**", "//", "==", "!=", "<=", ">=", "+=",
                                "-=",  "*=",  "/=",  "%=",  "@=",  "&=", "|=", "^=", "->", ":=", "<<", ">>"};
    const int l = line_, co = col_;
    for (const char* o : ops) {
      const std::string_view ov(o);
      if (s_.substr(pos_, ov.size()) == ov) {
        for (std::size_t i = 0; i < ov.size(); ++i) advance();
        toks_.push_back({Tk::Op, std::string(ov), l, co});
        return;
      }
    }
    const char c = s_[pos_];
    if (std::string_view("+-*/%@<>=()[]{},:.;&|^~").find(c) == std::string_view::npos)
      fail(l, co, std::string("invalid character '") + c + "'");
    if (c == '(' || c == '[' || c == '{') ++depth_;
    if (c == ')' || c == ']' || c == '}') {
      if (--depth_ < 0) fail(l, co, std::string("unmatched '") + c + "'");
    }
    advance();
    toks_.push_back({Tk::Op, std::string(1, c), l, co});
  }
};

}  // namespace

std::vector<Token> lex(std::string_view s, Module& m) { return Lexer(s, m).run(); }

}  // namespace rekep::lang::syntax::detail
