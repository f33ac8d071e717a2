// `rekep bench lang`: the corpus's constraint functions evaluated through our tapes (value, value+gradient)
// and through CPython + NumPy (Debian's python3-numpy, as a subprocess: the benchmark is the only place
// Python runs), per function and overall. Figures: tape_ns, tape_grad_ns, python_ns, ratio (python/tape).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "bench.hpp"
#include "commands.hpp"
#include "lang/program.hpp"

#ifndef REKEP_SOURCE_DIR
#define REKEP_SOURCE_DIR "."
#endif

namespace rekep::app {

namespace {

namespace fs = std::filesystem;

struct LangBenchOptions {
  std::string corpus = std::string(REKEP_SOURCE_DIR) + "/tests/data/lang/corpus/good";
  std::string python = "/usr/bin/python3";
  int iterations = 20000;  // tape calls per function per repeat
  int python_iterations = 2000;
};

// Times each function of the spec through CPython + NumPy; prints {"file/function": ns_per_call}.
const char* kPythonTimer = R"PY(
import json, sys, time, warnings
import numpy as np
spec = json.load(open(sys.argv[1]))
out = {}
warnings.simplefilter("ignore")
for f in spec["files"]:
    env = {"np": np, "get_grasping_cost_by_keypoint_idx": lambda i: 1}
    exec(compile(f["code"], f["file"], "exec"), env)
    rng = np.random.default_rng(0)
    inputs = [(rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, (f["k"], 3))) for _ in range(16)]
    for name in f["functions"]:
        fn = env[name]
        n = spec["iterations"]
        best = None
        for rep in range(3):
            t0 = time.perf_counter_ns()
            for i in range(n):
                ee, kp = inputs[i & 15]
                fn(ee, kp)
            dt = (time.perf_counter_ns() - t0) / n
            best = dt if best is None else min(best, dt)
        out[f["file"] + "/" + name] = best
print(json.dumps(out))
)PY";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The code Python should run: the same block rekep compiles.
std::string code_of(const std::string& text) {
  static const std::regex block("```[^\\n]*\\n([\\s\\S]*?)```");
  for (std::sregex_iterator it(text.begin(), text.end(), block), end; it != end; ++it)
    if ((*it)[1].str().find("num_stages") != std::string::npos) return (*it)[1].str();
  return text;
}

std::string shell_quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) r += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return r + "'";
}

struct Row {
  std::string id;
  std::size_t ops;
  double value_ns, grad_ns, python_ns = -1;
};

BenchReport run_lang_bench(const LangBenchOptions& o) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(o.corpus)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error("bench lang: no answers in " + o.corpus);
  std::vector<Row> rows;
  nlohmann::json spec = {{"iterations", o.python_iterations}, {"files", nlohmann::json::array()}};
  std::mt19937 rng(0);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  volatile double sink = 0;
  for (const fs::path& f : files) {
    const std::string text = read_text(f);
    std::smatch m;
    std::optional<int> k;
    if (std::regex_search(text, m, std::regex("keypoints:\\s*([0-9]+)"))) k = std::stoi(m[1]);
    const lang::Program p = lang::parse_answer(text, k, f.filename().string());
    const int K = p.num_keypoints;
    std::vector<std::vector<double>> inputs(16, std::vector<double>(static_cast<std::size_t>(3 + 3 * K)));
    for (auto& in : inputs)
      for (double& x : in) x = u(rng);
    lang::Workspace ws(p.workspace_size());
    const std::vector<char> held(static_cast<std::size_t>(K), 0);
    std::vector<double> g(static_cast<std::size_t>(3 + 3 * K));
    nlohmann::json names = nlohmann::json::array();
    for (const lang::Constraint* c : p.all()) {
      auto time_it = [&](bool grad) {
        std::vector<double> reps;
        for (int r = 0; r < 5; ++r) {
          const auto t0 = std::chrono::steady_clock::now();
          for (int i = 0; i < o.iterations; ++i) {
            const std::vector<double>& in = inputs[static_cast<std::size_t>(i & 15)];
            sink = sink + (grad ? c->tape.gradient(in.data(), in.data() + 3, held, ws, g.data(), g.data() + 3)
                                : c->tape.value(in.data(), in.data() + 3, held, ws));
          }
          reps.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                         o.iterations);
        }
        return median(reps);
      };
      rows.push_back({f.filename().string() + "/" + c->name, c->tape.num_nodes(), time_it(false), time_it(true)});
      names.push_back(c->name);
    }
    spec["files"].push_back({{"file", f.filename().string()}, {"code", code_of(text)}, {"k", K}, {"functions", names}});
  }
  // CPython + NumPy, if present
  std::string python_note;
  {
    char spec_path[] = "/tmp/rekep_bench_lang_XXXXXX";
    const int fd = mkstemp(spec_path);
    char script_path[] = "/tmp/rekep_bench_lang_py_XXXXXX";
    const int fd2 = mkstemp(script_path);
    if (fd < 0 || fd2 < 0) throw std::runtime_error("bench lang: cannot create a temporary file in /tmp");
    close(fd);
    close(fd2);
    std::ofstream(spec_path) << spec.dump();
    std::ofstream(script_path) << kPythonTimer;
    std::string out;
    bool ok = false;
    if (access(o.python.c_str(), X_OK) == 0) {
      const std::string cmd =
          shell_quote(o.python) + " " + shell_quote(script_path) + " " + shell_quote(spec_path) + " 2>&1";
      if (FILE* pipe = popen(cmd.c_str(), "r")) {
        char buf[4096];
        std::size_t n;
        while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
        ok = pclose(pipe) == 0;
      }
    }
    std::remove(spec_path);
    std::remove(script_path);
    if (ok) {
      try {
        const nlohmann::json times = nlohmann::json::parse(out);
        for (Row& r : rows)
          if (times.contains(r.id)) r.python_ns = times[r.id].get<double>();
      } catch (const nlohmann::json::exception&) {
        ok = false;
      }
    }
    if (!ok)
      python_note = "CPython + NumPy not available (" + o.python +
                    (out.empty() ? ": not found" : ": " + out.substr(0, 200)) + "); tape figures only\n";
  }
  double tv = 0, tg = 0, tp = 0;
  bool have_python = python_note.empty();
  for (const Row& r : rows) {
    tv += r.value_ns;
    tg += r.grad_ns;
    tp += r.python_ns;
    have_python &= r.python_ns > 0;
  }
  const double n = static_cast<double>(rows.size());
  BenchReport rep;
  rep.figures = {
      {"functions", rows.size()}, {"tape_ns", tv / n}, {"tape_grad_ns", tg / n}, {"grad_over_value", tg / tv}};
  if (have_python) {
    rep.figures["python_ns"] = tp / n;
    rep.figures["ratio"] = tp / tv;
  } else {
    rep.figures["python_ns"] = nullptr;
    rep.figures["ratio"] = nullptr;
  }
  std::ostringstream t;
  t << std::fixed << std::setprecision(1);
  t << std::left << std::setw(58) << "function" << std::right << std::setw(6) << "ops" << std::setw(11) << "value ns"
    << std::setw(11) << "grad ns" << std::setw(12) << "python ns" << std::setw(9) << "ratio"
    << "\n";
  for (const Row& r : rows) {
    t << std::left << std::setw(58) << r.id.substr(0, 57) << std::right << std::setw(6) << r.ops << std::setw(11)
      << r.value_ns << std::setw(11) << r.grad_ns;
    if (r.python_ns > 0) t << std::setw(12) << r.python_ns << std::setw(8) << r.python_ns / r.value_ns << "x";
    t << "\n";
  }
  t << "overall (" << rows.size() << " functions, mean per call): value " << tv / n << " ns, value+gradient " << tg / n
    << " ns (" << std::setprecision(2) << tg / tv << "x the value)";
  if (have_python) t << std::setprecision(1) << ", CPython+NumPy " << tp / n << " ns, " << tp / tv << "x faster";
  t << "\n" << python_note;
  rep.table = t.str();
  return rep;
}

}  // namespace

void add_lang_bench(BenchRegistry& r) {
  auto o = std::make_shared<LangBenchOptions>();
  CLI::App* b = r.add("lang", "constraint tapes vs CPython+NumPy on the corpus (ns per call, value and gradient)",
                      [o] { return run_lang_bench(*o); });
  b->add_option("--corpus", o->corpus, "folder of answers (default: the project's tests/data/lang/corpus/good)");
  b->add_option("--python", o->python, "the CPython with numpy to compare with (default /usr/bin/python3)");
  b->add_option("--iterations", o->iterations, "tape calls per function and repeat")->check(CLI::PositiveNumber);
  b->add_option("--python-iterations", o->python_iterations, "Python calls per function and repeat")
      ->check(CLI::PositiveNumber);
}

}  // namespace rekep::app
