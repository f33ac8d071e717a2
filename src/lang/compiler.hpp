// Internal: static checks of a parsed module and the compiler of its functions into tapes.
// Compilation is symbolic execution: every value is either a compile-time constant or a static-shape array of
// tape nodes, loops are unrolled (their bounds are constants), helpers inlined, `if` on input-dependent values
// becomes a select. The cost of a tape is thus known, and bounded, at compile time.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lang/program.hpp"
#include "lang/syntax.hpp"

namespace rekep::lang::compiler {

// Bounds that make every program's compile time and evaluation cost small and known.
inline constexpr int kMaxKeypoints = 64;           // K
inline constexpr std::size_t kMaxElements = 4096;  // elements of any one array or list
inline constexpr std::size_t kMaxNodes = 200000;   // operations in one tape
inline constexpr std::size_t kMaxSteps = 200000;   // statements + loop iterations executed while compiling
inline constexpr int kMaxCallDepth = 32;
inline constexpr int kMaxListDepth = 200;                // lists of lists of ...
inline constexpr std::size_t kMaxListValues = 65536;     // values inside one list, nested lists included
inline constexpr int kMaxSplits = 100;                   // input-dependent `if`s that return, one inside another
inline constexpr std::size_t kMaxSourceBytes = 1 << 20;  // an answer, or one file of a folder

struct CompileError {
  int line, column;
  std::string message;
};

// Every forbidden construct of the module (imports other than numpy, dunders, exec/eval/open/..., unsupported
// attributes and statements, recursion), located; `file` fills Diagnostic::file.
std::vector<Diagnostic> static_check(const syntax::Module& m, const std::string& file);

class ModuleCompiler {
 public:
  // Evaluates the module's top-level statements (imports, constants, defs) for K keypoints; throws CompileError.
  ModuleCompiler(const syntax::Module& m, int num_keypoints);
  ~ModuleCompiler();
  ModuleCompiler(const ModuleCompiler&) = delete;
  ModuleCompiler& operator=(const ModuleCompiler&) = delete;

  // Compiles one top-level def taking (end_effector, keypoints); throws CompileError. `warnings` receives
  // non-fatal findings (an `if` compiled as a select).
  Tape compile(const syntax::Stmt& def, std::vector<CompileError>& warnings);

  // Highest keypoint row read by the tapes compiled so far (-1 when none), grasp indices included.
  int max_keypoint_used() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rekep::lang::compiler
