// Program assembly: code extraction from the answer, program-level checks (stages, names, grasp/release
// lists, keypoint indices), the reference's cached folder layout, and compilation of every constraint.
#include "lang/program.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "lang/compiler.hpp"
#include "lang/syntax.hpp"

namespace rekep::lang {

namespace fs = std::filesystem;
using syntax::Ex;
using syntax::Expr;
using syntax::St;
using syntax::Stmt;

std::string Diagnostic::format() const {
  std::ostringstream o;
  o << file << ":" << line << ":" << column << ": " << (warning ? "warning" : "error") << ": ";
  if (!function.empty()) o << "in " << function << ": ";
  o << message;
  std::string src = source_line;
  const auto b = src.find_first_not_of(" \t");
  if (b != std::string::npos) o << "  | " << src.substr(b);
  return o.str();
}

namespace {
std::string join(const std::vector<Diagnostic>& d) {
  std::string s;
  for (const Diagnostic& x : d) {
    if (!s.empty()) s.push_back('\n');
    s.append(x.format());
  }
  return s;
}
}  // namespace

LangError::LangError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join(diagnostics)), diags_(std::move(diagnostics)) {}

std::size_t Program::workspace_size() const {
  std::size_t n = 0;
  for (const Constraint* c : all()) n = std::max(n, c->tape.workspace_size());
  return n;
}

std::vector<const Constraint*> Program::all() const {
  std::vector<const Constraint*> r;
  for (const auto& st : stages)
    for (const ArmStage& a : st) {
      for (const Constraint& c : a.subgoal) r.push_back(&c);
      for (const Constraint& c : a.path) r.push_back(&c);
    }
  return r;
}

namespace {

// One parsed source text and the constraints it defines.
struct Unit {
  std::string file;
  int line_offset = 0;  // file line = module line + offset
  syntax::Module module;
  struct Fn {
    const Stmt* def;
    int stage;  // 0-based
    int arm;
    bool path;
  };
  std::vector<Fn> fns;
};

struct Builder {
  std::vector<Diagnostic> diags;
  std::vector<Diagnostic> warnings;

  void error(const std::string& file, const std::string& fn, int line, int col, std::string msg,
             const std::string& src = "") {
    diags.push_back({file, fn, line, col, std::move(msg), src, false});
  }
  void error_at(const Unit& u, const std::string& fn, int line, int col, std::string msg) {
    std::string src;
    if (line >= 1 && static_cast<std::size_t>(line) <= u.module.lines.size())
      src = u.module.lines[static_cast<std::size_t>(line - 1)];
    error(u.file, fn, line + u.line_offset, col, std::move(msg), src);
  }
  // parse + static checks; false when the text has errors
  bool parse(Unit& u, std::string_view code) {
    try {
      u.module = syntax::parse(code);
    } catch (const syntax::SyntaxError& e) {
      std::string src;
      std::size_t b = 0;
      for (int l = 1; l < e.line && b != std::string_view::npos; ++l) {
        b = code.find('\n', b);
        if (b != std::string_view::npos) ++b;
      }
      if (b != std::string_view::npos) src = std::string(code.substr(b, code.find('\n', b) - b));
      error(u.file, "", e.line + u.line_offset, e.column, "syntax error: " + e.message, src);
      return false;
    }
    std::vector<Diagnostic> d = compiler::static_check(u.module, u.file);
    for (Diagnostic& x : d) x.line += u.line_offset;
    diags.insert(diags.end(), d.begin(), d.end());
    return d.empty();
  }
};

int last_line(const Stmt& s) {
  int l = std::max(s.line, s.value.line);
  for (const Stmt& b : s.body) l = std::max(l, last_line(b));
  for (const Stmt& b : s.orelse) l = std::max(l, last_line(b));
  return l;
}

std::string def_source(const Unit& u, const Stmt& def, int next_line) {
  const auto& L = u.module.lines;
  int end = std::min<int>(next_line - 1, static_cast<int>(L.size()));
  end = std::max(end, last_line(def));
  while (end > def.line) {
    const std::string& t = L[static_cast<std::size_t>(end - 1)];
    const auto b = t.find_first_not_of(" \t");
    if (b == std::string::npos || (t[b] == '#' && b == 0)) {
      --end;
      continue;
    }
    break;
  }
  std::string s;
  for (int l = def.line; l <= end; ++l) s += L[static_cast<std::size_t>(l - 1)] + "\n";
  return s;
}

std::string docstring(const Stmt& def) {
  if (!def.body.empty() && def.body[0].kind == St::Expr && def.body[0].value.kind == Ex::Str) {
    std::string d = def.body[0].value.name;
    const auto b = d.find_first_not_of(" \t\n");
    const auto e = d.find_last_not_of(" \t\n");
    return b == std::string::npos ? "" : d.substr(b, e - b + 1);
  }
  return "";
}

// An integer literal (possibly negated).
std::optional<std::int64_t> int_literal(const Expr& e) {
  if (e.kind == Ex::Int) return e.ival;
  if (e.kind == Ex::Unary && e.op == syntax::Operator::Neg && e.kids[0].kind == Ex::Int) return -e.kids[0].ival;
  if (e.kind == Ex::Unary && e.op == syntax::Operator::Pos && e.kids[0].kind == Ex::Int) return e.kids[0].ival;
  return std::nullopt;
}

struct ProgramHeader {
  int num_stages = 0;
  int num_arms = 1;
  std::vector<std::vector<int>> grasp, release;  // [stage][arm]
  std::vector<int> grasp_line, release_line;     // per stage (for messages)
  std::string file;
  int grasp_at = 0, release_at = 0;
};

const std::regex& name_pattern() {
  static const std::regex r("^(left_|right_)?stage([0-9]+)_(subgoal|path)_constraint([0-9]*)$");
  return r;
}

// Check the grasp/release lists against K and each other, compile every constraint, fill the program.
Program finish(Builder& b, std::vector<std::unique_ptr<Unit>>& units, const ProgramHeader& h,
               std::optional<int> keypoints) {
  if (keypoints && (*keypoints < 1 || *keypoints > compiler::kMaxKeypoints))
    b.error(h.file, "", 0, 0,
            "the number of keypoints must be in 1.." + std::to_string(compiler::kMaxKeypoints) + ", got " +
                std::to_string(*keypoints));
  if (!b.diags.empty()) throw LangError(b.diags);
  // release of a keypoint never grasped before (same arm, this stage or an earlier one)
  int max_listed = -1;
  for (int arm = 0; arm < h.num_arms; ++arm) {
    std::set<int> grasped;
    for (int s = 0; s < h.num_stages; ++s) {
      const int g = h.grasp[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)];
      const int r = h.release[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)];
      max_listed = std::max({max_listed, g, r});
      if (g >= 0) grasped.insert(g);
      if (r >= 0 && !grasped.count(r))
        b.error(h.file, "", h.release_at, 1,
                "release_keypoints: stage " + std::to_string(s + 1) +
                    (h.num_arms == 2 ? (arm ? " (right arm)" : " (left arm)") : "") + " releases keypoint " +
                    std::to_string(r) + ", which is not grasped in that stage or before");
    }
  }
  if (keypoints)
    for (int s = 0; s < h.num_stages; ++s)
      for (int arm = 0; arm < h.num_arms; ++arm)
        for (int which = 0; which < 2; ++which) {
          const int v = (which ? h.release : h.grasp)[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)];
          if (v >= *keypoints)
            b.error(h.file, "", which ? h.release_at : h.grasp_at, 1,
                    std::string(which ? "release_keypoints" : "grasp_keypoints") + ": stage " + std::to_string(s + 1) +
                        " names keypoint " + std::to_string(v) + ", out of range: " + std::to_string(*keypoints) +
                        " keypoints (indices 0.." + std::to_string(*keypoints - 1) + ")");
        }
  if (!b.diags.empty()) throw LangError(b.diags);

  auto compile_all = [&](int k, Program* out) -> int {
    int max_used = -1;
    for (auto& up : units) {
      Unit& u = *up;
      std::unique_ptr<compiler::ModuleCompiler> mc;
      try {
        mc = std::make_unique<compiler::ModuleCompiler>(u.module, k);
      } catch (const compiler::CompileError& e) {
        b.error_at(u, "", e.line, e.column, e.message);
        continue;
      }
      for (std::size_t i = 0; i < u.fns.size(); ++i) {
        const Unit::Fn& f = u.fns[i];
        std::vector<compiler::CompileError> warn;
        try {
          Tape t = mc->compile(*f.def, warn);
          if (out) {
            Constraint c;
            c.name = f.def->name;
            c.docstring = docstring(*f.def);
            int next = static_cast<int>(u.module.lines.size()) + 1;
            for (const Stmt& s : u.module.body)
              if (s.line > f.def->line) {
                next = s.line;
                break;
              }
            c.source = def_source(u, *f.def, next);
            c.file = u.file;
            c.line = f.def->line + u.line_offset;
            c.tape = std::move(t);
            ArmStage& as = out->stages[static_cast<std::size_t>(f.stage)][static_cast<std::size_t>(f.arm)];
            (f.path ? as.path : as.subgoal).push_back(std::move(c));
            for (const auto& w : warn) {
              Diagnostic d{u.file, f.def->name, w.line + u.line_offset, w.column, w.message, "", true};
              if (w.line >= 1 && static_cast<std::size_t>(w.line) <= u.module.lines.size())
                d.source_line = u.module.lines[static_cast<std::size_t>(w.line - 1)];
              out->warnings.push_back(std::move(d));
            }
          }
        } catch (const compiler::CompileError& e) {
          b.error_at(u, f.def->name, e.line, e.column, e.message);
        }
      }
      max_used = std::max(max_used, mc->max_keypoint_used());
    }
    return max_used;
  };

  int k = keypoints.value_or(0);
  if (!keypoints) {  // infer K from the indices used, compiling once against the largest K allowed
    const int used = compile_all(compiler::kMaxKeypoints, nullptr);
    if (!b.diags.empty()) throw LangError(b.diags);
    k = std::max(used, max_listed) + 1;
    k = std::max(k, 1);
  }
  Program p;
  p.num_stages = h.num_stages;
  p.num_arms = h.num_arms;
  p.num_keypoints = k;
  p.stages.assign(static_cast<std::size_t>(h.num_stages), std::vector<ArmStage>(static_cast<std::size_t>(h.num_arms)));
  for (int s = 0; s < h.num_stages; ++s)
    for (int arm = 0; arm < h.num_arms; ++arm) {
      p.stages[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)].grasp_keypoint =
          h.grasp[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)];
      p.stages[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)].release_keypoint =
          h.release[static_cast<std::size_t>(s)][static_cast<std::size_t>(arm)];
    }
  const int used = compile_all(k, &p);
  if (!b.diags.empty()) throw LangError(b.diags);
  p.num_keypoints_used = std::max(used, max_listed) + 1;
  // the explanation comments: whole-line comments outside function bodies
  for (auto& up : units) {
    std::vector<std::pair<int, int>> ranges;
    for (const Stmt& s : up->module.body)
      if (s.kind == St::Def) ranges.emplace_back(s.line, last_line(s));
    for (const auto& [line, text] : up->module.comments) {
      bool inside = false;
      for (const auto& [a, z] : ranges) inside |= line > a && line <= z;
      if (inside) continue;
      std::string t = text;
      const auto b0 = t.find_first_not_of("# ");
      p.comments.push_back(b0 == std::string::npos ? "" : t.substr(b0));
    }
  }
  return p;
}

// Locate the code: the ```python block with num_stages (or the only fenced block), else the whole text.
std::pair<std::string, int> extract_code(std::string_view text, Builder& b, const std::string& file) {
  std::vector<std::string> lines;
  {
    std::size_t s = 0;
    while (s <= text.size()) {
      std::size_t e = text.find('\n', s);
      if (e == std::string_view::npos) e = text.size();
      lines.emplace_back(text.substr(s, e - s));
      s = e + 1;
    }
  }
  struct Block {
    int start;  // 0-based index of the first code line
    std::string lang, code;
    bool closed = false;
  };
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string t = lines[i];
    const auto p = t.find_first_not_of(" \t");
    if (p == std::string::npos || t.compare(p, 3, "```") != 0) continue;
    Block bl;
    bl.start = static_cast<int>(i) + 1;
    bl.lang = t.substr(p + 3);
    bl.lang.erase(
        std::remove_if(bl.lang.begin(), bl.lang.end(), [](char c) { return c == ' ' || c == '\r' || c == '\t'; }),
        bl.lang.end());
    std::size_t j = i + 1;
    for (; j < lines.size(); ++j) {
      const auto q = lines[j].find_first_not_of(" \t");
      if (q != std::string::npos && lines[j].compare(q, 3, "```") == 0) {
        bl.closed = true;
        break;
      }
      bl.code += lines[j] + "\n";
    }
    blocks.push_back(std::move(bl));
    i = j;
  }
  if (blocks.empty()) return {std::string(text), 0};
  std::vector<const Block*> with_stages, python;
  for (const Block& bl : blocks) {
    if (bl.code.find("num_stages") != std::string::npos) with_stages.push_back(&bl);
    if (bl.lang == "python" || bl.lang == "py" || bl.lang == "Python") python.push_back(&bl);
  }
  const Block* pick = nullptr;
  if (with_stages.size() == 1)
    pick = with_stages[0];
  else if (with_stages.size() > 1)
    b.error(file, "", with_stages[1]->start, 1,
            "the answer has " + std::to_string(with_stages.size()) + " code blocks defining num_stages; expected one");
  else if (python.size() == 1)
    pick = python[0];
  else if (blocks.size() == 1)
    pick = &blocks[0];
  else
    b.error(file, "", 1, 1,
            "the answer has " + std::to_string(blocks.size()) + " code blocks and none defines num_stages");
  if (!pick) throw LangError(b.diags);
  return {pick->code, pick->start};
}

// An answer (or a folder's file) larger than kMaxSourceBytes is refused before it is parsed.
void check_source_size(const std::string& file, std::size_t bytes) {
  if (bytes > compiler::kMaxSourceBytes)
    throw LangError({{file, "", 1, 1,
                      std::to_string(bytes) + " bytes: more than the limit of " +
                          std::to_string(compiler::kMaxSourceBytes) + " bytes for an answer or a constraint file",
                      "", false}});
}

std::optional<const Stmt*> find_assign(const syntax::Module& m, const std::string& name) {
  const Stmt* r = nullptr;
  for (const Stmt& s : m.body)
    if (s.kind == St::Assign)
      for (const Expr& t : s.targets)
        if (t.kind == Ex::Name && t.name == name) r = &s;  // the last assignment wins, as in Python
  if (!r) return std::nullopt;
  return r;
}

}  // namespace

Program parse_answer(std::string_view text, std::optional<int> keypoints, const std::string& file) {
  check_source_size(file, text.size());
  Builder b;
  auto [code, offset] = extract_code(text, b, file);
  auto unit = std::make_unique<Unit>();
  unit->file = file;
  unit->line_offset = offset;
  if (!b.parse(*unit, code)) throw LangError(b.diags);
  const syntax::Module& m = unit->module;
  Unit& u = *unit;

  ProgramHeader h;
  h.file = file;
  // num_stages
  auto ns = find_assign(m, "num_stages");
  if (!ns) {
    b.error(file, "", offset + 1, 1, "missing `num_stages = N` (the number of stages, an integer)");
  } else {
    const Stmt& s = **ns;
    auto v = int_literal(s.value);
    if (!v)
      b.error_at(u, "", s.line, s.value.column, "num_stages must be an integer literal");
    else if (*v < 1 || *v > 100)
      b.error_at(u, "", s.line, s.value.column, "num_stages must be between 1 and 100, got " + std::to_string(*v));
    else
      h.num_stages = static_cast<int>(*v);
  }
  // the constraint functions
  std::map<std::string, const Stmt*> seen;
  int arms_seen = 0;  // bit 1: unprefixed, bit 2: left_/right_
  for (const Stmt& s : m.body) {
    if (s.kind != St::Def) continue;
    if (seen.count(s.name)) {
      b.error_at(u, s.name, s.line, s.column,
                 "function '" + s.name + "' is defined twice (first at line " +
                     std::to_string(seen[s.name]->line + offset) + ")");
      continue;
    }
    seen[s.name] = &s;
    std::smatch mt;
    const bool stage_like = std::regex_search(s.name, std::regex("^(left_|right_)?stage[0-9]"));
    if (!std::regex_match(s.name, mt, name_pattern())) {
      if (stage_like)
        b.error_at(u, s.name, s.line, s.column,
                   "function name '" + s.name +
                       "' does not follow stage<k>_subgoal_constraint<j> / stage<k>_path_constraint<j>");
      continue;  // a helper
    }
    const std::string prefix = mt[1];
    arms_seen |= prefix.empty() ? 1 : 2;
    const int stage = std::stoi(mt[2].str().substr(0, 6));
    if (s.params.size() != 2 || s.num_defaults != 0)
      b.error_at(u, s.name, s.line, s.column,
                 "a constraint takes exactly two parameters (end_effector, keypoints), '" + s.name + "' takes " +
                     std::to_string(s.params.size()));
    if (h.num_stages > 0 && (stage < 1 || stage > h.num_stages))
      b.error_at(u, s.name, s.line, s.column,
                 "function for stage " + std::to_string(stage) + " but num_stages = " + std::to_string(h.num_stages));
    u.fns.push_back({&s, stage - 1, prefix == "right_" ? 1 : 0, mt[3] == "path"});
  }
  if (arms_seen == 3)
    b.error(file, "", offset + 1, 1,
            "the program mixes single-arm (stageN_...) and bimanual (left_/right_stageN_...) constraints");
  h.num_arms = arms_seen == 2 ? 2 : 1;
  // grasp / release lists
  for (int which = 0; which < 2; ++which) {
    const std::string name = which ? "release_keypoints" : "grasp_keypoints";
    auto& list = which ? h.release : h.grasp;
    auto a = find_assign(m, name);
    if (!a) {
      b.error(file, "", offset + static_cast<int>(m.lines.size()), 1,
              "missing `" + name + " = [...]` (one entry per stage, -1 for none" +
                  (h.num_arms == 2 ? "; bimanual: one [left, right] pair per stage)" : ")"));
      continue;
    }
    const Stmt& s = **a;
    (which ? h.release_at : h.grasp_at) = s.line + offset;
    if (s.value.kind != Ex::List && s.value.kind != Ex::Tuple) {
      b.error_at(u, "", s.line, s.value.column, name + " must be a list literal");
      continue;
    }
    for (const Expr& e : s.value.kids) {
      std::vector<int> entry;
      if (h.num_arms == 2) {
        if ((e.kind != Ex::List && e.kind != Ex::Tuple) || e.kids.size() != 2) {
          b.error_at(u, "", e.line, e.column, name + ": a bimanual program needs one [left, right] pair per stage");
          continue;
        }
        for (const Expr& x : e.kids) {
          auto v = int_literal(x);
          if (!v || *v < -1 || *v >= compiler::kMaxKeypoints) {
            b.error_at(u, "", x.line, x.column, name + " entries must be keypoint indices or -1");
            entry.push_back(-1);
          } else {
            entry.push_back(static_cast<int>(*v));
          }
        }
      } else {
        auto v = int_literal(e);
        if (!v || *v < -1 || *v >= compiler::kMaxKeypoints) {
          b.error_at(u, "", e.line, e.column, name + " entries must be integer keypoint indices or -1");
          entry.push_back(-1);
        } else {
          entry.push_back(static_cast<int>(*v));
        }
      }
      list.push_back(entry);
    }
    if (h.num_stages > 0 && static_cast<int>(s.value.kids.size()) != h.num_stages)
      b.error_at(u, "", s.line, s.value.column,
                 name + " has " + std::to_string(s.value.kids.size()) +
                     " entries but num_stages = " + std::to_string(h.num_stages));
  }
  if (!b.diags.empty()) throw LangError(b.diags);
  std::vector<std::unique_ptr<Unit>> units;
  units.push_back(std::move(unit));
  return finish(b, units, h, keypoints);
}

namespace {
std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw LangError({{p.string(), "", 0, 0, "cannot read the file", "", false}});
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

namespace {
const std::regex& constraint_file_re() {
  static const std::regex re("^(left_|right_)?stage([0-9]+)_(subgoal|path)_constraints\\.txt$");
  return re;
}
}  // namespace

Program load_folder(const std::string& folder, std::optional<int> keypoints) {
  FolderFiles files;
  files["metadata.json"] = read_file(fs::path(folder) / "metadata.json");
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, constraint_file_re())) {
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(e.path(), ec);
      if (!ec) check_source_size(e.path().string(), size);  // before reading a file too large to be an answer
      files[name] = read_file(e.path());
    }
  }
  return parse_folder(files, folder, keypoints);
}

Program parse_folder(const FolderFiles& files, const std::string& folder, std::optional<int> keypoints) {
  Builder b;
  const fs::path dir(folder);
  const fs::path meta_path = dir / "metadata.json";
  ProgramHeader h;
  h.file = meta_path.string();
  nlohmann::json meta;
  const auto meta_text = files.find("metadata.json");
  if (meta_text == files.end()) throw LangError({{h.file, "", 0, 0, "cannot read the file", "", false}});
  try {
    meta = nlohmann::json::parse(meta_text->second);
  } catch (const nlohmann::json::exception& e) {
    throw LangError({{h.file, "", 0, 0, std::string("invalid JSON: ") + e.what(), "", false}});
  }
  auto err = [&](const std::string& msg) { b.error(h.file, "", 1, 1, msg); };
  if (!meta.is_object()) throw LangError({{h.file, "", 1, 1, "metadata must be a JSON object", "", false}});
  if (!meta.contains("num_stages") || !meta["num_stages"].is_number_integer())
    err("missing or non-integer \"num_stages\"");
  else
    h.num_stages = meta["num_stages"].get<int>();
  if (h.num_stages < 0 || h.num_stages > 100) err("\"num_stages\" must be between 1 and 100");
  if (!keypoints && meta.contains("num_keypoints")) {
    if (!meta["num_keypoints"].is_number_integer())
      err("\"num_keypoints\" must be an integer");
    else
      keypoints = meta["num_keypoints"].get<int>();
  }
  bool bimanual = false;
  for (const auto& [name, text] : files)
    if (name.rfind("left_stage", 0) == 0 || name.rfind("right_stage", 0) == 0) bimanual = true;
  h.num_arms = bimanual ? 2 : 1;
  for (int which = 0; which < 2; ++which) {
    const std::string name = which ? "release_keypoints" : "grasp_keypoints";
    auto& list = which ? h.release : h.grasp;
    if (!meta.contains(name) || !meta[name].is_array()) {
      err("missing \"" + name + "\" list");
      continue;
    }
    for (const auto& e : meta[name]) {
      std::vector<int> entry;
      if (bimanual) {
        if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() || !e[1].is_number_integer()) {
          err("\"" + name + "\": a bimanual program needs one [left, right] pair of integers per stage");
          entry = {-1, -1};
        } else {
          entry = {e[0].get<int>(), e[1].get<int>()};
        }
      } else if (!e.is_number_integer()) {
        err("\"" + name + "\" entries must be integers");
        entry = {-1};
      } else {
        entry = {e.get<int>()};
      }
      for (int v : entry)
        if (v < -1 || v >= compiler::kMaxKeypoints)
          err("\"" + name + "\" entry " + std::to_string(v) + " is not a keypoint index or -1");
      list.push_back(entry);
    }
    if (static_cast<int>(list.size()) != h.num_stages)
      err("\"" + name + "\" has " + std::to_string(list.size()) +
          " entries but num_stages = " + std::to_string(h.num_stages));
  }
  if (!b.diags.empty()) throw LangError(b.diags);
  // constraint files; a stage file beyond num_stages is an error
  std::vector<std::unique_ptr<Unit>> units;
  for (const auto& [fname, code] : files) {  // in name order (a std::map)
    std::smatch mt;
    if (!std::regex_match(fname, mt, constraint_file_re())) continue;
    const fs::path p = dir / fname;
    const std::string prefix = mt[1];
    if (bimanual && prefix.empty()) {
      b.error(p.string(), "", 1, 1, "a bimanual folder needs left_/right_ prefixed constraint files");
      continue;
    }
    const int stage = std::stoi(mt[2].str().substr(0, 6));
    if (stage < 1 || stage > h.num_stages) {
      b.error(p.string(), "", 1, 1,
              "file for stage " + std::to_string(stage) + " but num_stages = " + std::to_string(h.num_stages));
      continue;
    }
    auto u = std::make_unique<Unit>();
    u->file = p.string();
    check_source_size(u->file, code.size());
    if (!b.parse(*u, code)) continue;
    for (const Stmt& s : u->module.body) {
      if (s.kind != St::Def) continue;
      if (s.params.size() != 2 || s.num_defaults != 0) {
        b.error_at(*u, s.name, s.line, s.column, "a constraint takes exactly two parameters (end_effector, keypoints)");
        continue;
      }
      u->fns.push_back({&s, stage - 1, prefix == "right_" ? 1 : 0, mt[3] == "path"});
    }
    units.push_back(std::move(u));
  }
  if (!b.diags.empty()) throw LangError(b.diags);
  // sort so that stage order follows the stage number, sub-goal before path (finish keeps the per-file order)
  return finish(b, units, h, keypoints);
}

Program load_program(const std::string& path, std::optional<int> keypoints) {
  if (path == "-") {
    std::string text(std::istreambuf_iterator<char>(std::cin), {});
    return parse_answer(text, keypoints, "<stdin>");
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) return load_folder(path, keypoints);
  return parse_answer(read_file(path), keypoints, path);
}

}  // namespace rekep::lang
