// slp/nl/nl_problem.cpp — NlProblem through the AMPL Solver Library.
//
// ASL's headers define many lower-case macros (n_var, filename, X0, real,
// ...), so they are included last and this file refers to ASL's fields
// through asl->i.*_ directly.
#include "slp/nl/nl_problem.h"

#include <cerrno>
#include <cfenv>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <system_error>

#include "arith.h"  // Arith_Kind_ASL (no lower-case macros)

#if defined(__SANITIZE_ADDRESS__) && !defined(SLP_NO_LSAN_SUPPRESSIONS)
// ASL's readers allocate scratch memory with mymalloc_ASL and free it on
// their normal exit only; after an error jump (a corrupt or truncated file,
// which NlProblem turns into NlError) a few hundred bytes stay allocated
// inside ASL. Not ours to free: tell LeakSanitizer. Weak, so a program's
// own suppression list takes precedence.
extern "C" __attribute__((weak)) const char* __lsan_default_suppressions() {
  return "leak:mymalloc_ASL\nleak:myralloc_ASL\n";
}
// ...and without a "Suppressions used" table on stderr, which would break
// the one-message-on-error contract of programs built on this library.
extern "C" __attribute__((weak)) const char* __lsan_default_options() {
  return "print_suppressions=0";
}
#endif

namespace slp::nl {
namespace {

namespace fs = std::filesystem;

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// ---------------------------------------------------------------------------
// Header check. jac0dim() calls exit(1) on a malformed header (badints,
// unknown format, bad sizes) without looking at err_jmp, so the ten header
// lines are checked here first, split into lines the way ASL's read_line
// does and parsed with ASL's own Sscanf and the same formats (glibc's sscanf
// differs: ASL skips control characters as blanks, its %D takes no '+'). The
// sizes are also checked against the file length so a corrupt count cannot
// make ASL attempt a huge allocation (which would also exit). As a last
// resort, mainexit_ASL is overridden below to jump back instead of exiting
// while jac0dim runs.
// ---------------------------------------------------------------------------

// ASL's scanf (libamplsolver exports it; no header declares it).
extern "C" int Sscanf(char* s, const char* fmt, ...);

// read_line_ASL keeps at most this many characters of a line.
constexpr std::size_t kAslLineChars = 79;

struct Header {
  int n_var = 0, n_con = 0, n_obj = 0, n_ranges = 0, n_eqn = 0, n_lcon = 0;
  int nlc = 0, nlo = 0, n_cc = 0, nlcc = 0, ndcc = 0, nzlb = 0;
  int nlnc = 0, lnc = 0;
  int nlvc = 0, nlvo = 0, nlvb = -1;
  int nwv = 0, nfunc = 0, arith = 0, flags = 0;
  int nbv = 0, niv = 0, nlvbi = 0, nlvci = 0, nlvoi = 0;
  long nzc = 0, nzo = 0;
  int maxrow = 0, maxcol = 0;
  int comb = 0, comc = 0, como = 0, comc1 = 0, como1 = 0;
  // Summaries used after asl.h's macros are in force.
  int logical_rows = 0;
  int complementarities = 0;
  bool text = false;  // 'g'/'G' header; 'b', 'h', 'z' are binary variants
};

[[noreturn]] void HeaderError(const std::string& path, int line,
                              const std::string& what) {
  throw NlError(path + ": not a valid AMPL .nl file (header line " +
                std::to_string(line) + ": " + what + ")");
}

Header CheckHeader(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw NlError(path + ": cannot open for reading");
  Header h;
  std::string line;
  int line_no = 0;
  // As read_line_ASL: a line ends at '\n' or at a run of '\r' (taking one
  // '\n' after it, if any); only its first kAslLineChars characters are
  // kept; the end of the file inside a line is an error.
  auto next = [&]() -> char* {
    ++line_no;
    line.clear();
    constexpr auto kEof = std::ifstream::traits_type::eof();
    for (;;) {
      const auto c = in.get();
      if (c == kEof) {
        HeaderError(path, line_no, "file ends inside the 10-line header");
      }
      if (c == '\n') break;
      if (c == '\r') {
        auto d = in.get();
        while (d == '\r') d = in.get();
        if (d == kEof) {
          in.clear();  // The next line then sees the end again.
        } else if (d != '\n') {
          in.unget();
        }
        break;
      }
      if (line.size() < kAslLineChars) line.push_back(static_cast<char>(c));
    }
    return line.data();
  };
  auto need = [&](int got, int wanted) {
    if (got < wanted) {
      HeaderError(path, line_no,
                  "expected " + std::to_string(wanted) + " integers, got " +
                      std::to_string(got < 0 ? 0 : got));
    }
  };

  char* s = next();
  const char first = s[0];
  if (std::strchr("gGbBhHzZ", s[0]) == nullptr || s[0] == '\0') {
    HeaderError(path, 1,
                "must start with 'g' (text) or 'b' (binary), found " +
                    (s[0] ? std::string("'") + s[0] + "'"
                          : std::string("an empty line")));
  }
  {
    char* end = nullptr;
    errno = 0;
    long k = std::strtol(s + 1, &end, 10);
    if (errno != 0 || k < 0 || k > 9) {
      HeaderError(path, 1, "option count must be 0..9");
    }
  }
  s = next();
  need(Sscanf(s, " %d %d %d %d %d %d", &h.n_var, &h.n_con, &h.n_obj,
                   &h.n_ranges, &h.n_eqn, &h.n_lcon),
       3);
  s = next();
  need(Sscanf(s, " %d %d %d %d %d %d", &h.nlc, &h.nlo, &h.n_cc, &h.nlcc,
                   &h.ndcc, &h.nzlb),
       2);
  s = next();
  need(Sscanf(s, " %d %d", &h.nlnc, &h.lnc), 2);
  s = next();
  need(Sscanf(s, " %d %d %d", &h.nlvc, &h.nlvo, &h.nlvb), 2);
  s = next();
  int k = Sscanf(s, " %d %d %d %d", &h.nwv, &h.nfunc, &h.arith, &h.flags);
  need(k, 2);
  if (k >= 3 && h.arith != 0 && h.arith != Arith_Kind_ASL &&
      h.arith + Arith_Kind_ASL != 3) {
    HeaderError(path, line_no, "unrecognised arithmetic kind " +
                                   std::to_string(h.arith));
  }
  s = next();
  if (h.nlvb < 0) {
    need(Sscanf(s, " %d %d", &h.nbv, &h.niv), 2);
  } else {
    need(Sscanf(s, " %d %d %d %d %d", &h.nbv, &h.niv, &h.nlvbi, &h.nlvci,
                     &h.nlvoi),
         5);
  }
  s = next();
  {
    // ASL's %D reads a size_t; a negative count wraps to a huge one, which
    // the conversion below turns back into a negative long (rejected).
    std::size_t nzc = 0, nzo = 0;
    need(Sscanf(s, " %D %D", &nzc, &nzo), 2);
    h.nzc = static_cast<long>(nzc);
    h.nzo = static_cast<long>(nzo);
  }
  s = next();
  need(Sscanf(s, " %d %d", &h.maxrow, &h.maxcol), 2);
  s = next();
  need(Sscanf(s, " %d %d %d %d %d", &h.comb, &h.comc, &h.como, &h.comc1,
                   &h.como1),
       5);

  // Consistency: ASL trusts these counts; a corrupt value could make it
  // index out of range or allocate absurd amounts.
  auto bad = [&](const std::string& what) {
    throw NlError(path + ": not a valid AMPL .nl file (inconsistent header: " +
                  what + ")");
  };
  const auto size = static_cast<long double>(file_size);
  if (h.n_var <= 0) bad("number of variables must be positive");
  if (h.n_con < 0 || h.n_obj < 0) bad("negative row or objective count");
  if (h.n_lcon < 0 || h.n_ranges < 0) bad("negative count");
  if (h.nlc < 0 || h.nlc > h.n_con) bad("nonlinear rows exceed rows");
  if (h.nlo < 0 || h.nlo > h.n_obj) bad("nonlinear objectives exceed objectives");
  if (h.n_cc < 0 || h.nlcc < 0) bad("negative complementarity count");
  if (static_cast<long>(h.n_cc) + h.nlcc > h.n_con) bad("complementarities exceed rows");
  // In long: two counts near INT_MAX overflowed int here (UBSan, fuzz_nl).
  if (h.nlnc < 0 || h.lnc < 0 || static_cast<long>(h.nlnc) + h.lnc > h.n_con) bad("network rows");
  if (h.nlvc < 0 || h.nlvo < 0 || h.nlvc > h.n_var || h.nlvo > h.n_var) {
    bad("nonlinear variables exceed variables");
  }
  if (h.nlvb > h.nlvc || h.nlvb > h.nlvo) bad("nonlinear variable counts");
  if (h.nwv < 0 || h.nfunc < 0) bad("negative count");
  if (h.nwv > h.n_var) bad("network variables exceed variables");
  // Imported (external) functions would need their library (funcadd);
  // a huge count also made fg_read_ASL segfault (fuzz_nl).
  if (h.nfunc > 0) {
    throw NlError(path + ": the model uses " + std::to_string(h.nfunc) +
                  " imported (external) function(s), which this reader does not load");
  }
  if (h.nbv < 0 || h.niv < 0 || h.nlvbi < 0 || h.nlvci < 0 || h.nlvoi < 0 ||
      static_cast<long>(h.nbv) + h.niv + h.nlvbi + h.nlvci + h.nlvoi >
          h.n_var) {
    bad("integer variable counts");
  }
  if (h.nzc < 0 || h.nzo < 0) bad("negative nonzero count");
  if (static_cast<long double>(h.nzc) >
      static_cast<long double>(h.n_var) * h.n_con) {
    bad("more Jacobian nonzeros than entries");
  }
  if (static_cast<long double>(h.nzo) >
      static_cast<long double>(h.n_var) * h.n_obj) {
    bad("more gradient nonzeros than entries");
  }
  if (h.comb < 0 || h.comc < 0 || h.como < 0 || h.comc1 < 0 || h.como1 < 0) {
    bad("negative common-expression count");
  }
  if (h.maxrow < 0 || h.maxcol < 0) bad("negative name length");
  // Each variable, row, nonzero and common expression takes at least one
  // byte of the file in either format.
  const long double items = static_cast<long double>(h.n_var) + h.n_con +
                            h.n_obj + h.nzc + h.nzo + h.comb + h.comc +
                            h.como + h.comc1 + h.como1;
  if (items > size) {
    throw NlError(path + ": truncated or corrupt AMPL .nl file (the header "
                  "declares more data than the file holds)");
  }
  h.logical_rows = h.n_lcon;
  h.complementarities = h.n_cc + h.nlcc;
  h.text = first == 'g' || first == 'G';
  return h;
}

// ---------------------------------------------------------------------------
// Body check (text format only). fg_read trusts several indices of the body:
// a variable reference "v<k>" in an expression is accepted up to
// k == n_var + ncom (one past the end of var_e: obj1val_ASL / con1val_ASL
// then read an expression node out of the constraint table and crash), the
// linear terms of a V segment and the variable numbers of J and G lines are
// not checked at all (goff_comp_ASL and cexp_read index arrays with them),
// and an "f<i>" function index is not checked against nfunc. The body is
// therefore walked here first, line by line and segment by segment exactly
// as fg_read walks it (edag_peek / read_line / ascanf, the opcode
// arities from ASL's own op_type table), and an out-of-range index becomes
// NlError naming the line and segment.
//
// Variable numbering (Gay, "Writing .nl files"): 0 .. n_var-1 are the
// variables; the ncom = comb+comc+como+comc1+como1 defined (common)
// variables are numbered n_var .. n_var+ncom-1, "V<i> <l> <k>" defining
// variable i from l linear terms in ordinary variables plus an expression.
//
// The body is split into lines by read_line (as the header) and parsed by
// ASL's ascanf, mirrored below (ASL's Sscanf, used for the header, is a
// different parser and knows no "%lf").
//
// Wherever the walk meets something ASL itself rejects (a line that does not
// parse, a count out of range, the end of the file inside a segment) it stops
// and leaves the file to fg_read, so ASL's own message is kept for those.
// Binary files ('b', 'h', 'z' headers) are not walked: their body is
// fixed-width records read by bscanf, not lines; fg_read's unchecked
// indices are the same there and remain unguarded (documented limitation).
// ---------------------------------------------------------------------------

// ASL's table of opcode kinds (libamplsolver exports it as op_type_ASL; 83
// entries, N_OPS in this ASL version).
extern "C" char op_type_ASL[];
constexpr int kAslNumOps = 83;
// OP1POW (x ^ c) and OPCPOW (c ^ x) are ASL-internal: fg_read makes them
// from OPPOW when one side is a number. In a file, op_type reads them with
// one operand (kind 1) and the evaluator then takes the constant from the
// missing second one: a NULL dereference in obj1val (found by fuzz_nl).
constexpr int kOp1Pow = 76;
constexpr int kOpCPow = 78;

class BodyCheck {
 public:
  BodyCheck(const std::string& path, const Header& h)
      : path_(path),
        h_(h),
        ncom_(static_cast<long>(h.comb) + h.comc + h.como + h.comc1 + h.como1),
        in_(std::fopen(path.c_str(), "rb")) {
    if (in_ == nullptr) throw NlError(path + ": cannot open for reading");
  }
  ~BodyCheck() { std::fclose(in_); }
  BodyCheck(const BodyCheck&) = delete;
  BodyCheck& operator=(const BodyCheck&) = delete;

  void Run() {
    try {
      for (int i = 0; i < 10; ++i) Line();  // the header (CheckHeader)
      Segments();
    } catch (const Defer&) {
      // Left to fg_read, which reports it.
    }
  }

 private:
  struct Defer {};  // ASL rejects the file at this point itself

  [[noreturn]] void Reject(long line, const std::string& segment,
                           const std::string& what) const {
    throw NlError(path_ + ": not a valid AMPL .nl file (line " +
                  std::to_string(line) + ", " + segment + " segment: " + what +
                  ")");
  }

  std::string VariableRange() const {
    return "the model has " + std::to_string(h_.n_var) + " variables (0.." +
           std::to_string(h_.n_var - 1) + ") and " + std::to_string(ncom_) +
           " defined variables";
  }

  // edag_peek: the first character of the next line.
  int Peek() {
    const int c = std::getc(in_);
    peeked_ = true;
    return c;
  }

  // read_line: the rest of the line after a Peek (at most 78 characters
  // kept), else the whole line (79); the line must end with '\n' or a run
  // of '\r' (plus one '\n').
  char* Line() {
    const std::size_t keep = peeked_ ? kAslLineChars - 1 : kAslLineChars;
    peeked_ = false;
    buf_.clear();
    for (;;) {
      const int c = std::getc(in_);
      if (c == EOF) throw Defer{};
      if (c == '\n') break;
      if (c == '\r') {
        int d = std::getc(in_);
        while (d == '\r') d = std::getc(in_);
        if (d != EOF && d != '\n') std::ungetc(d, in_);
        break;
      }
      if (buf_.size() < keep) buf_.push_back(static_cast<char>(c));
    }
    ++line_;
    return buf_.data();
  }

  // The body is parsed by ascanf, not Sscanf: fields are separated by
  // blanks (' ' only), an integer is an optional '-' and digits (truncated
  // to int), "%lf" is strtod, "%127s" copies the rest of the field; the
  // count of fields converted is returned. Only the formats used below.
  static bool Integer(char*& s, int& out) {
    bool negative = false;
    if (*s == '-') {
      negative = true;
      ++s;
    }
    if (*s < '0' || *s > '9') return false;
    unsigned long x = 0;
    while (*s >= '0' && *s <= '9') x = 10 * x + static_cast<unsigned long>(*s++ - '0');
    if (negative) x = 0 - x;
    out = static_cast<int>(static_cast<long>(x));
    return true;
  }
  // "%d", "%d %d", "%d %d %d".
  int ScanInts(int* a, int* b = nullptr, int* c = nullptr) {
    char* s = Line();
    int* out[3] = {a, b, c};
    int got = 0;
    for (int* p : out) {
      if (p == nullptr) break;
      while (*s == ' ') ++s;
      if (!Integer(s, *p)) break;
      ++got;
    }
    return got;
  }
  // "%d %lf" and "%d %d %lf": the integers must convert; the number is not
  // needed here (and some ASL versions do not check it), so it always
  // counts.
  int ScanIntsAndNumber(int integers, int* a, int* b = nullptr) {
    char* s = Line();
    int* out[2] = {a, b};
    for (int k = 0; k < integers; ++k) {
      while (*s == ' ') ++s;
      if (!Integer(s, *out[k])) return k;
    }
    return integers + 1;
  }

  void Segments() {
    bool k_seen = false;
    for (;;) {
      const long line = line_;
      const int c = Peek();
      if (c == EOF) return;
      switch (c) {
        case 'C': {
          int k = -1;
          ScanInts(&k);
          if (k < 0 || k >= h_.n_con) throw Defer{};
          Expression("C" + std::to_string(k));
          break;
        }
        case 'L': {
          int k = -1;
          ScanInts(&k);
          if (k < 0 || k >= h_.n_lcon) throw Defer{};
          Expression("L" + std::to_string(k));
          break;
        }
        case 'O': {
          int k = -1, sense = 0;
          if (ScanInts(&k, &sense) != 2 || k < 0 || k >= h_.n_obj) {
            throw Defer{};
          }
          Expression("O" + std::to_string(k));
          break;
        }
        case 'V': {
          int k = 0, nlin = 0, j = 0;
          if (ScanInts(&k, &nlin, &j) != 3) throw Defer{};
          const std::string seg = "V" + std::to_string(k);
          if (k < h_.n_var || k >= h_.n_var + ncom_) {
            Reject(line, seg,
                   "defines variable " + std::to_string(k) +
                       ", but defined variables are numbered " +
                       std::to_string(h_.n_var) + ".." +
                       std::to_string(h_.n_var + ncom_ - 1) + "; " +
                       VariableRange());
          }
          for (int t = 0; t < nlin; ++t) {
            const long term_line = line_;
            int i = 0;
            if (ScanIntsAndNumber(1, &i) != 2) throw Defer{};
            if (i < 0 || i >= h_.n_var) {
              Reject(term_line, seg,
                     "linear term in variable " + std::to_string(i) +
                         ", which does not exist; " + VariableRange());
            }
          }
          Expression(seg);
          break;
        }
        case 'F': Line(); break;
        case 'S': {
          int kind = 0, n = 0;
          // "%d %d %127s": the name is not needed.
          if (ScanInts(&kind, &n) != 2 || n <= 0) {
            throw Defer{};
          }
          for (int t = 0; t < n; ++t) Line();
          break;
        }
        case 'r':
        case 'b': {
          Line();
          const int count = c == 'r' ? h_.n_con : h_.n_var;
          for (int t = 0; t < count; ++t) {
            const int d = Peek();
            if (d < '0' || d > '5') throw Defer{};
            Line();
          }
          break;
        }
        case 'k':
        case 'K': {
          int j = -1;
          if (ScanInts(&j) < 1 || j != h_.n_var - 1) throw Defer{};
          k_seen = true;
          long total = 0, previous = 0;
          for (int t = 0; t < j; ++t) {
            const long value_line = line_;
            int u = 0;
            if (ScanInts(&u) < 1) throw Defer{};
            total = c == 'K' ? total + u : u;
            if (total < previous || total > h_.nzc) {
              Reject(value_line, std::string(1, static_cast<char>(c)),
                     "column start " + std::to_string(total) +
                         " out of order or beyond the " +
                         std::to_string(h_.nzc) + " Jacobian nonzeros");
            }
            previous = total;
          }
          break;
        }
        case 'x':
        case 'd': {
          int k = -1;
          if (ScanInts(&k) < 1 || k < 0 ||
              k > (c == 'x' ? h_.n_var : h_.n_con)) {
            throw Defer{};
          }
          for (int t = 0; t < k; ++t) Line();
          break;
        }
        case 'J':
        case 'G': {
          int j = -1, k = 0;
          if (ScanInts(&j, &k) != 2 || j < 0 ||
              j >= (c == 'J' ? h_.n_con : h_.n_obj) || k <= 0) {
            throw Defer{};
          }
          const std::string seg = std::string(1, static_cast<char>(c)) +
                                  std::to_string(j);
          for (int t = 0; t < k; ++t) {
            const long entry_line = line_;
            int i = -1, goff = 0;
            const int integers = c == 'J' && !k_seen ? 2 : 1;
            if (ScanIntsAndNumber(integers, &i, &goff) != integers + 1) {
              throw Defer{};
            }
            if (i < 0 || i >= h_.n_var) {
              Reject(entry_line, seg,
                     "entry for variable " + std::to_string(i) +
                         ", which does not exist; the model has " +
                         std::to_string(h_.n_var) + " variables (0.." +
                         std::to_string(h_.n_var - 1) + ")");
            }
          }
          break;
        }
        default:
          throw Defer{};
      }
    }
  }

  // One expression as eread reads it, without recursion: `pending` counts
  // the operands still to come.
  void Expression(const std::string& seg) {
    long pending = 1;
    while (pending > 0) {
      --pending;
      const long line = line_;
      const int c = Peek();
      switch (c) {
        case 'v': {
          int k = -1;
          if (ScanInts(&k) != 1 || k < 0) throw Defer{};
          if (k >= h_.n_var + ncom_) {
            Reject(line, seg,
                   "reference v" + std::to_string(k) +
                       " to a variable that does not exist; " +
                       VariableRange());
          }
          break;
        }
        case 'n':
        case 's':
        case 'l':
          Line();
          break;
        case 'h':
          String();
          break;
        case 'f': {
          int i = -1, nargs = -1;
          if (ScanInts(&i, &nargs) != 2) throw Defer{};
          if (i < 0 || i >= h_.nfunc) {
            Reject(line, seg,
                   "call of function " + std::to_string(i) + ", but the "
                   "header declares " + std::to_string(h_.nfunc) +
                       " functions");
          }
          if (nargs < 0) {
            Reject(line, seg,
                   "function call with " + std::to_string(nargs) +
                       " arguments");
          }
          pending += nargs;
          break;
        }
        case 'o': {
          int k = -1;
          if (ScanInts(&k) != 1 || k < 0 || k >= kAslNumOps) throw Defer{};
          if (k == kOp1Pow || k == kOpCPow) {
            Reject(line, seg,
                   "opcode " + std::to_string(k) + " (a power with a constant " +
                       (k == kOp1Pow ? "exponent" : "base") +
                       ") is ASL-internal and never written by AMPL");
          }
          const int kind = op_type_ASL[k];
          switch (kind) {
            case 1: pending += 1; break;  // unary
            case 2: pending += 2; break;  // binary
            case 5: pending += 3; break;  // if-then-else
            case 3: {                     // min, max
              int count = -1;
              ScanInts(&count);
              if (count <= 0) throw Defer{};
              pending += count;
              break;
            }
            case 4: {  // piecewise linear: 2n-1 constants, then the argument
              int count = -1;
              ScanInts(&count);
              if (count <= 1) throw Defer{};
              for (long t = 2L * count - 1; t > 0; --t) {
                const int d = Peek();
                if (d != 'n' && d != 's' && d != 'l') throw Defer{};
                Line();
              }
              pending += 1;
              break;
            }
            case 6:     // sumlist
            case 11: {  // count
              int count = 0;
              ScanInts(&count);
              if (count <= 2 && (kind == 6 || count < 1)) throw Defer{};
              pending += count;
              break;
            }
            default:
              throw Defer{};
          }
          break;
        }
        default:
          throw Defer{};
      }
    }
  }

  // aholread: h<len>:<len characters>, then a '\n'.
  void String() {
    peeked_ = false;
    int c = std::getc(in_);
    if (c < '1' || c > '9') throw Defer{};
    long left = c - '0';
    while ((c = std::getc(in_)) != ':') {
      if (c < '0' || c > '9' || left > 100000000L) throw Defer{};
      left = 10 * left + (c - '0');
    }
    for (;;) {
      c = std::getc(in_);
      if (c == EOF) throw Defer{};
      if (c == '\n') {
        ++line_;
        if (left == 0) break;
      }
      if (--left < 0) throw Defer{};
    }
  }

  const std::string& path_;
  const Header& h_;
  const long ncom_;
  std::FILE* in_;
  std::string buf_;
  bool peeked_ = false;
  long line_ = 1;  // the line the next character belongs to
};

std::string StemOf(const std::string& stub) {
  return fs::path(stub).filename().string();
}

// Set while jac0dim or fg_read runs: the mainexit_ASL override below jumps
// here instead of ending the process.
thread_local std::jmp_buf* g_mainexit_jump = nullptr;

}  // namespace
}  // namespace slp::nl

// libamplsolver's mainexit_ASL is at_exit_ASL(); exit(n), and jac0dim calls
// it (through the PLT, so this definition interposes) for every header
// error, ignoring err_jmp, as do some of fg_read's number readers. Inside
// GuardedJac0dim / GuardedFgRead it jumps back instead; elsewhere it does
// what ASL does. Weak: with a static libamplsolver.a, ASL's own definition
// wins and the header check above is the only guard.
extern "C" void at_exit_ASL(void);
extern "C" __attribute__((weak)) void mainexit_ASL(int n) {
  if (std::jmp_buf* jump = slp::nl::g_mainexit_jump; jump != nullptr) {
    slp::nl::g_mainexit_jump = nullptr;
    std::longjmp(*jump, n > 0 ? n : 1);
  }
  at_exit_ASL();
  std::exit(n);
}

// ASL's reader sets the x87 control word to 53-bit precision
// (fpinit_ASL), for the whole process: every later long double operation
// then rounds like a double. The engine sums the LP's row bounds in long
// double (lp_subproblem.cpp), so after one .nl model had been read a path
// solve in the same process took another course (a replay test went from
// ET 1238.09 to 1213.60). The reader restores the caller's environment.
class FloatingPointEnvironmentGuard {
 public:
  FloatingPointEnvironmentGuard() { std::fegetenv(&saved_); }
  ~FloatingPointEnvironmentGuard() { std::fesetenv(&saved_); }
  FloatingPointEnvironmentGuard(const FloatingPointEnvironmentGuard&) = delete;
  FloatingPointEnvironmentGuard& operator=(const FloatingPointEnvironmentGuard&) = delete;

 private:
  std::fenv_t saved_;
};

// ASL's headers come after the code above: they define lower-case macros
// (n_var, nlc, filename, exit, ...) that would rewrite it.
// clang-format off
#include "asl.h"
#include "nlp.h"  // ASL_fg: expression trees, to check every segment arrived
// clang-format on

namespace slp::nl {
namespace {

// ---------------------------------------------------------------------------
// ASL calls guarded by setjmp. Only C data lives in these frames, so the
// longjmp from inside ASL skips no C++ destructor.
// ---------------------------------------------------------------------------
// jac0dim's exits: read_line_ASL's (end of file) goes through exit_ASL,
// which honours err_jmp1; the header errors call mainexit_ASL directly
// (the override above, g_mainexit_jump; CheckHeader should have caught
// them). A jump out of jac0dim leaks the FILE it opened (ASL keeps it in a
// local only).
FILE* GuardedJac0dim(ASL* asl, const char* stub, int* error) {
  Jmp_buf jb;
  asl->i.err_jmp_ = &jb;
  asl->i.err_jmp1_ = &jb;
  asl->i.return_nofile_ = 1;
  g_mainexit_jump = &jb.jb;
  if (int rc = setjmp(jb.jb); rc != 0) {
    g_mainexit_jump = nullptr;
    asl->i.err_jmp_ = nullptr;
    asl->i.err_jmp1_ = nullptr;
    *error = rc;
    return nullptr;
  }
  FILE* nl = jac0dim_ASL(asl, stub, static_cast<ftnlen>(std::strlen(stub)));
  g_mainexit_jump = nullptr;
  asl->i.err_jmp_ = nullptr;
  asl->i.err_jmp1_ = nullptr;
  *error = 0;
  return nl;
}

int GuardedFgRead(ASL* asl, FILE* nl) {
  Jmp_buf jb;
  // fg_read installs its own err_jmp when ASL_return_read_err is set; this
  // one catches anything outside that window (err_jmp1 path as well), and
  // the body readers' direct mainexit_ASL calls (ascanf_ASL on a bad
  // number, found by fuzz_nl) through the override above.
  asl->i.err_jmp1_ = &jb;
  g_mainexit_jump = &jb.jb;
  if (int rc = setjmp(jb.jb); rc != 0) {
    g_mainexit_jump = nullptr;
    asl->i.err_jmp1_ = nullptr;
    asl->i.err_jmp_ = nullptr;
    return rc > 0 ? rc : ASL_readerr_corrupt;
  }
  int rc = fg_read_ASL(asl, nl, ASL_return_read_err);
  g_mainexit_jump = nullptr;
  asl->i.err_jmp1_ = nullptr;
  asl->i.err_jmp_ = nullptr;
  return rc;
}

// Evaluations: ASL reports most errors through nerror, but some paths exit
// (deriv_errchk_ASL from jac1val_ASL, found by fuzz_nl after 943 000 runs).
// f must hold only trivially destructible state (a lambda capturing
// references): the longjmp back skips ASL's C frames and f's own.
template <class F>
bool GuardedEval(F&& f) {
  std::jmp_buf jb;
  g_mainexit_jump = &jb;
  if (setjmp(jb) != 0) {
    g_mainexit_jump = nullptr;
    return false;
  }
  f();
  g_mainexit_jump = nullptr;
  return true;
}

/// Redirects ASL's Stderr into memory while alive.
class StderrCapture {
 public:
  StderrCapture() {
    mem_ = open_memstream(&buf_, &len_);
    if (mem_ != nullptr) {
      saved_ = Stderr;
      Stderr = mem_;
    }
  }
  ~StderrCapture() { Release(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  /// Restores Stderr and returns what ASL printed (trimmed).
  std::string Release() {
    if (mem_ != nullptr) {
      Stderr = saved_;
      std::fclose(mem_);
      mem_ = nullptr;
      text_.assign(buf_ != nullptr ? buf_ : "", len_);
      std::free(buf_);
      buf_ = nullptr;
      while (!text_.empty() &&
             (text_.back() == '\n' || text_.back() == ' ' ||
              text_.back() == '\t')) {
        text_.pop_back();
      }
    }
    return text_;
  }

 private:
  FILE* mem_ = nullptr;
  FILE* saved_ = nullptr;
  char* buf_ = nullptr;
  size_t len_ = 0;
  std::string text_;
};

const char* ReadErrorName(int rc) {
  switch (rc) {
    // 1 is also what exit_ASL() passes for every parse error (the file was
    // opened by then), so it does not mean ASL_readerr_nofile here.
    case ASL_readerr_nonlin: return "model involves nonlinearities";
    case ASL_readerr_argerr: return "user-defined function with bad arguments";
    case ASL_readerr_unavail: return "user-defined function not available";
    case ASL_readerr_corrupt: return "corrupt .nl file";
    case ASL_readerr_bug: return "bug in the .nl reader";
    case ASL_readerr_CLP: return "logical constraints are not supported";
    default: return "truncated or corrupt .nl file";
  }
}

double MapBound(double v) {
  if (std::isnan(v)) return v;
  if (v >= Infinity || v >= 1e300) return kInfinity;
  if (v <= negInfinity || v <= -1e300) return -kInfinity;
  return v;
}

bool AllFinite(std::span<const double> v) {
  for (double d : v) {
    if (!std::isfinite(d)) return false;
  }
  return true;
}

}  // namespace

struct NlProblem::Impl {
  ASL* asl = nullptr;
  mutable std::vector<double> xbuf;  // ASL takes non-const real*
  ~Impl() {
    if (asl != nullptr) ASL_free(&asl);
  }
  ASL* Use(std::span<const double> x) const {
    cur_ASL = asl;
    xbuf.assign(x.begin(), x.end());
    return asl;
  }
};

NlProblem::NlProblem(const std::string& path) : impl_(std::make_unique<Impl>()) {
  // ---- locate and check the file --------------------------------------------
  std::error_code ec;
  std::string file = path;
  if (!fs::exists(file, ec) && fs::exists(file + ".nl", ec)) file += ".nl";
  if (!fs::exists(file, ec)) {
    throw NlError(path + ": no such file");
  }
  if (!fs::is_regular_file(file, ec)) {
    throw NlError(file + ": not a regular file");
  }
  if (!EndsWith(file, ".nl")) {
    throw NlError(file + ": an AMPL model file name must end in \".nl\"");
  }
  {
    std::ifstream probe(file, std::ios::binary);
    if (!probe) throw NlError(file + ": cannot open for reading");
  }
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw NlError(file + ": cannot determine file size");
  if (size == 0) throw NlError(file + ": empty file, not an AMPL .nl model");
  const Header header = CheckHeader(file, size);
  if (header.logical_rows > 0) {
    throw NlError(file + ": logical constraints are not supported");
  }
  if (header.complementarities > 0) {
    throw NlError(file + ": complementarity constraints are not supported");
  }
  // Variable / function indices of the body (see BodyCheck; text only).
  if (header.text) BodyCheck(file, header).Run();

  path_ = file;
  stub_ = file.substr(0, file.size() - 3);
  name_ = StemOf(stub_);

  // ---- read through ASL -----------------------------------------------------
  const FloatingPointEnvironmentGuard keep_fp_environment;
  ASL* asl = ASL_alloc(ASL_read_fg);
  if (asl == nullptr) throw NlError(file + ": ASL_alloc failed");
  impl_->asl = asl;
  StderrCapture capture;
  int jerr = 0;
  FILE* nl = GuardedJac0dim(asl, file.c_str(), &jerr);
  if (nl == nullptr) {
    std::string msg = capture.Release();
    throw NlError(file + ": ASL could not read the header" +
                  (msg.empty() ? std::string() : ": " + msg));
  }
  asl->i.want_xpi0_ = 1 | 4;  // X0 (and havex0) if the model has a guess
  // Bounds arrays pre-filled with NaN: a file that ends before its 'b' or
  // 'r' segment leaves NaN behind, which is reported below (ASL itself
  // accepts such a file and leaves the bounds uninitialised).
  {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const int nv = asl->i.n_var_;
    const int nc = asl->i.n_con_ > 0 ? asl->i.n_con_ : 1;
    auto* lv = static_cast<double*>(M1alloc_ASL(&asl->i, 2 * sizeof(double) * nv));
    auto* lr = static_cast<double*>(M1alloc_ASL(&asl->i, 2 * sizeof(double) * nc));
    std::fill(lv, lv + 2 * nv, nan);
    std::fill(lr, lr + 2 * nc, nan);
    asl->i.LUv_ = lv;
    asl->i.LUrhs_ = lr;
  }
  const int rc = GuardedFgRead(asl, nl);
  std::string asl_message = capture.Release();
  if (rc != 0) {
    // fg_read closes the file only when it finishes; after an error jump
    // it is still open (and would leak a descriptor per failed read).
    std::fclose(nl);
    throw NlError(file + ": " + ReadErrorName(rc) +
                  (asl_message.empty() ? std::string()
                                       : " (ASL: " + asl_message + ")"));
  }

  // ---- check that every part of the model arrived ---------------------------
  // ASL accepts a file that ends at a segment boundary and leaves the
  // missing expressions null; evaluating those would crash.
  {
    auto* fg = reinterpret_cast<ASL_fg*>(asl);
    auto incomplete = [&](const std::string& what) {
      throw NlError(file + ": truncated or corrupt AMPL .nl file (" + what +
                    " missing)");
    };
    for (int i = 0; i < asl->i.n_con_; ++i) {
      if (fg->I.con_de_ == nullptr || fg->I.con_de_[i].e == nullptr) {
        incomplete("constraint " + std::to_string(i) + " expression");
      }
    }
    for (int i = 0; i < asl->i.n_obj_; ++i) {
      if (fg->I.obj_de_ == nullptr || fg->I.obj_de_[i].e == nullptr) {
        incomplete("objective " + std::to_string(i) + " expression");
      }
    }
    for (int i = 0; i < asl->i.ncom0_; ++i) {
      if (fg->I.cexps_ == nullptr || fg->I.cexps_[i].e == nullptr) {
        incomplete("defined variable " + std::to_string(i));
      }
    }
    for (int i = 0; i < asl->i.ncom1_; ++i) {
      if (fg->I.cexps1_ == nullptr || fg->I.cexps1_[i].e == nullptr) {
        incomplete("defined variable " + std::to_string(asl->i.ncom0_ + i));
      }
    }
    long gradient_entries = 0;
    for (int i = 0; i < asl->i.n_obj_; ++i) {
      for (ograd* og = asl->i.Ograd_[i]; og != nullptr; og = og->next) {
        if (og->varno < 0 || og->varno >= asl->i.n_var_) {
          incomplete("valid objective gradient");
        }
        ++gradient_entries;
      }
    }
    if (gradient_entries != asl->i.nzo_) incomplete("objective gradient ('G') data");
  }

  // ---- copy the model data ----------------------------------------------------
  n_ = asl->i.n_var_;
  m_ = asl->i.n_con_;
  nlc_ = asl->i.nlc_;
  nlo_ = asl->i.nlo_;
  has_objective_ = asl->i.n_obj_ > 0;
  maximize_ = has_objective_ && asl->i.objtype_ != nullptr &&
              asl->i.objtype_[0] != 0;
  integer_variables_ = asl->i.nbv_ + asl->i.niv_ + asl->i.nlvbi_ +
                       asl->i.nlvci_ + asl->i.nlvoi_;

  auto copy_bounds = [](int count, const double* lu, const double* u,
                        std::vector<double>& lower, std::vector<double>& upper) {
    lower.resize(count);
    upper.resize(count);
    for (int i = 0; i < count; ++i) {
      if (u != nullptr) {
        lower[i] = MapBound(lu[i]);
        upper[i] = MapBound(u[i]);
      } else {
        lower[i] = MapBound(lu[2 * i]);
        upper[i] = MapBound(lu[2 * i + 1]);
      }
    }
  };
  if (asl->i.LUv_ == nullptr || (m_ > 0 && asl->i.LUrhs_ == nullptr)) {
    throw NlError(file + ": ASL returned no bounds");
  }
  copy_bounds(n_, asl->i.LUv_, asl->i.Uvx_, x_lower_, x_upper_);
  copy_bounds(m_, asl->i.LUrhs_, asl->i.Urhsx_, g_lower_, g_upper_);
  for (int j = 0; j < n_; ++j) {
    if (std::isnan(x_lower_[j]) || std::isnan(x_upper_[j])) {
      throw NlError(file + ": truncated or corrupt AMPL .nl file (bounds of "
                    "variable " + std::to_string(j) + " missing or NaN)");
    }
  }
  for (int i = 0; i < m_; ++i) {
    if (std::isnan(g_lower_[i]) || std::isnan(g_upper_[i])) {
      throw NlError(file + ": truncated or corrupt AMPL .nl file (bounds of "
                    "row " + std::to_string(i) + " missing or NaN)");
    }
  }

  x0_.assign(n_, 0.0);
  has_x0_ = asl->i.X0_ != nullptr;
  if (has_x0_) {
    for (int j = 0; j < n_; ++j) x0_[j] = asl->i.X0_[j];
  }

  // Jacobian structure: entry cg->goff of jacval's output is (row i,
  // column cg->varno).
  const long nz = asl->i.nzc_;
  structure_.rows.assign(nz, -1);
  structure_.cols.assign(nz, -1);
  for (int i = 0; i < m_; ++i) {
    for (cgrad* cg = asl->i.Cgrad_[i]; cg != nullptr; cg = cg->next) {
      if (cg->goff < 0 || cg->goff >= nz || cg->varno < 0 ||
          cg->varno >= n_ || structure_.rows[cg->goff] != -1) {
        throw NlError(file + ": corrupt Jacobian structure");
      }
      structure_.rows[cg->goff] = i;
      structure_.cols[cg->goff] = static_cast<int>(cg->varno);
    }
  }
  for (long k = 0; k < nz; ++k) {
    if (structure_.rows[k] < 0) {
      throw NlError(file + ": corrupt Jacobian structure (unfilled entry)");
    }
  }
  impl_->xbuf.resize(n_);
}

NlProblem::~NlProblem() = default;

void NlProblem::variable_bounds(std::span<double> lower,
                                std::span<double> upper) const {
  std::copy(x_lower_.begin(), x_lower_.end(), lower.begin());
  std::copy(x_upper_.begin(), x_upper_.end(), upper.begin());
}

void NlProblem::constraint_bounds(std::span<double> lower,
                                  std::span<double> upper) const {
  std::copy(g_lower_.begin(), g_lower_.end(), lower.begin());
  std::copy(g_upper_.begin(), g_upper_.end(), upper.begin());
}

bool NlProblem::start_point(std::span<double> x) const {
  std::copy(x0_.begin(), x0_.end(), x.begin());
  return true;
}

bool NlProblem::constraint_is_linear(int row) const { return row >= nlc_; }

bool NlProblem::objective_is_linear() const { return nlo_ == 0; }

int NlProblem::num_equality_constraints() const {
  int count = 0;
  for (int i = 0; i < m_; ++i) count += g_lower_[i] == g_upper_[i];
  return count;
}

int NlProblem::num_ranged_constraints() const {
  int count = 0;
  for (int i = 0; i < m_; ++i) {
    count += std::isfinite(g_lower_[i]) && std::isfinite(g_upper_[i]) &&
             g_lower_[i] < g_upper_[i];
  }
  return count;
}

EvalStatus NlProblem::objective(std::span<const double> x, double& f) const {
  if (!has_objective_) {
    f = 0.0;
    return EvalStatus::kOk;
  }
  ASL* asl = impl_->Use(x);
  fint nerror = 0;
  double value = 0.0;
  if (!GuardedEval([&] { value = asl->p.Objval(asl, 0, impl_->xbuf.data(), &nerror); }))
    return EvalStatus::kFailed;
  if (nerror != 0 || !std::isfinite(value)) return EvalStatus::kFailed;
  f = maximize_ ? -value : value;
  return EvalStatus::kOk;
}

EvalStatus NlProblem::objective_gradient(std::span<const double> x,
                                         std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.begin() + n_, 0.0);
  if (!has_objective_) return EvalStatus::kOk;
  ASL* asl = impl_->Use(x);
  fint nerror = 0;
  if (!GuardedEval([&] { asl->p.Objgrd(asl, 0, impl_->xbuf.data(), gradient.data(), &nerror); }))
    return EvalStatus::kFailed;
  if (nerror != 0) return EvalStatus::kFailed;
  if (maximize_) {
    for (int j = 0; j < n_; ++j) gradient[j] = -gradient[j];
  }
  return AllFinite(gradient.first(n_)) ? EvalStatus::kOk : EvalStatus::kFailed;
}

EvalStatus NlProblem::constraints(std::span<const double> x,
                                  std::span<double> g) const {
  if (m_ == 0) return EvalStatus::kOk;
  ASL* asl = impl_->Use(x);
  fint nerror = 0;
  if (!GuardedEval([&] { asl->p.Conval(asl, impl_->xbuf.data(), g.data(), &nerror); }))
    return EvalStatus::kFailed;
  if (nerror != 0) return EvalStatus::kFailed;
  return AllFinite(g.first(m_)) ? EvalStatus::kOk : EvalStatus::kFailed;
}

SparsityPattern NlProblem::jacobian_structure() const { return structure_; }

EvalStatus NlProblem::jacobian_values(std::span<const double> x,
                                      std::span<double> values) const {
  if (structure_.size() == 0) return EvalStatus::kOk;
  ASL* asl = impl_->Use(x);
  fint nerror = 0;
  if (!GuardedEval([&] { asl->p.Jacval(asl, impl_->xbuf.data(), values.data(), &nerror); }))
    return EvalStatus::kFailed;
  if (nerror != 0) return EvalStatus::kFailed;
  return AllFinite(values.first(structure_.size())) ? EvalStatus::kOk
                                                    : EvalStatus::kFailed;
}

std::string NlProblem::variable_name(int j) const {
  ASL* asl = impl_->asl;
  if (asl->i.maxcolnamelen_ > 0) {
    cur_ASL = asl;
    if (const char* s = var_name_ASL(asl, j)) return s;
  }
  std::string fallback = "x";  // as Problem::variable_name (which trips a
  fallback += std::to_string(j);  // GCC 12 -Wrestrict false positive here)
  return fallback;
}

std::string NlProblem::constraint_name(int i) const {
  ASL* asl = impl_->asl;
  if (asl->i.maxrownamelen_ > 0) {
    cur_ASL = asl;
    if (const char* s = con_name_ASL(asl, i)) return s;
  }
  std::string fallback = "g";
  fallback += std::to_string(i);
  return fallback;
}

void NlProblem::WriteSolution(const std::string& message,
                              std::span<const double> x,
                              std::span<const double> y, int result_code,
                              const std::string& sol_path) const {
  if (!x.empty() && static_cast<int>(x.size()) != n_) {
    throw NlError("WriteSolution: x has " + std::to_string(x.size()) +
                  " entries, the model has " + std::to_string(n_));
  }
  if (!y.empty() && static_cast<int>(y.size()) != m_) {
    throw NlError("WriteSolution: y has " + std::to_string(y.size()) +
                  " entries, the model has " + std::to_string(m_) + " rows");
  }
  // Non-finite numbers cannot be read back by AMPL: write 0 instead.
  std::vector<double> xs(x.begin(), x.end());
  std::vector<double> ys(y.begin(), y.end());
  for (double& v : xs) {
    if (!std::isfinite(v)) v = 0.0;
  }
  for (double& v : ys) {
    if (!std::isfinite(v)) v = 0.0;
  }
  const std::string target = sol_path.empty() ? DefaultSolutionPath() : sol_path;
  ASL* asl = impl_->asl;
  cur_ASL = asl;
  asl->p.solve_code_ = result_code;
  const int saved_amplflag = asl->i.amplflag_;
  asl->i.amplflag_ = 1;  // the caller prints the message itself
  StderrCapture capture;
  const int rc = write_solf_ASL(asl, message.c_str(),
                                xs.empty() ? nullptr : xs.data(),
                                ys.empty() ? nullptr : ys.data(), nullptr,
                                target.c_str());
  asl->i.amplflag_ = saved_amplflag;
  std::string msg = capture.Release();
  if (rc != 0) {
    throw NlError(target + ": cannot write the solution file" +
                  (msg.empty() ? std::string() : " (" + msg + ")"));
  }
}

}  // namespace slp::nl
