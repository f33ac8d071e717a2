// Internal to the parser: the lexer (indentation-aware, Python's tokenizer rules for the subset) and its tokens.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lang/syntax.hpp"

namespace rekep::lang::syntax::detail {

enum class Tk : std::uint8_t { Name, Number, String, Op, Newline, Indent, Dedent, End };

struct Token {
  Tk kind;
  std::string text;
  int line, column;
  bool is_int = false;
  std::int64_t ival = 0;
  double fval = 0;
};

[[noreturn]] inline void fail(int line, int col, std::string msg) { throw SyntaxError{line, col, std::move(msg)}; }

// The tokens of `s`: Newline, Indent and Dedent as Python makes them, End last; whole-line comments go to
// m.comments. Throws SyntaxError.
std::vector<Token> lex(std::string_view s, Module& m);

}  // namespace rekep::lang::syntax::detail
