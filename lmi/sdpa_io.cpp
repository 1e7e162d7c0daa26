#include "lmi/sdpa_io.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>
#include <vector>

namespace hinfdob::lmi {

namespace {

struct Lines {
  std::vector<std::string> text;
  size_t next = 0;
  std::string source;
  // One printable line: tokens quoted from the file may hold control bytes.
  [[noreturn]] void Fail(size_t line, const std::string& what) const {
    std::string msg;
    for (unsigned char c : source + ":" + std::to_string(line + 1) + ": " + what) {
      if (msg.size() >= 400) {
        msg += "...";
        break;
      }
      if (c < 0x20 || c == 0x7f) {
        char b[8];
        std::snprintf(b, sizeof b, "\\x%02x", c);
        msg += b;
      } else {
        msg += static_cast<char>(c);
      }
    }
    throw SdpaFormatError(msg);
  }
};

std::vector<std::string> Tokens(std::string s, bool punctuation) {
  if (punctuation)
    for (char& ch : s)
      if (ch == ',' || ch == '(' || ch == ')' || ch == '{' || ch == '}') ch = ' ';
  std::istringstream is(s);
  std::vector<std::string> t;
  std::string w;
  while (is >> w) t.push_back(w);
  return t;
}

bool ToDouble(const std::string& s, double& v) {
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && errno != ERANGE && std::isfinite(v);
}

bool ToInt(const std::string& s, long& v) {
  errno = 0;
  char* end = nullptr;
  v = std::strtol(s.c_str(), &end, 10);
  return end && *end == '\0' && errno != ERANGE;
}

// Reads `count` numbers starting at the next line, continuing on following
// lines. On a line that gave at least one number, a non-numeric token ends the
// line (SDPA's "= bLOCKsTRUCT" style annotations); elsewhere it is an error.
std::vector<double> ReadNumbers(Lines& L, size_t count, const char* what, bool punctuation) {
  std::vector<double> out;
  while (out.size() < count) {
    if (L.next >= L.text.size())
      L.Fail(L.text.size() ? L.text.size() - 1 : 0, std::string("unexpected end of file while reading ") + what);
    const size_t ln = L.next++;
    size_t got = 0;
    for (const auto& tok : Tokens(L.text[ln], punctuation)) {
      double v;
      const bool num = ToDouble(tok, v);
      if (out.size() == count) {
        if (num) L.Fail(ln, std::string("more than ") + std::to_string(count) + " values in " + what);
        break;
      }
      if (!num) {
        if (got > 0) break;
        L.Fail(ln, std::string("expected a number in ") + what + ", got '" + tok + "'");
      }
      out.push_back(v);
      ++got;
    }
  }
  return out;
}

long ReadCount(Lines& L, const char* what, long limit) {
  while (L.next < L.text.size() && Tokens(L.text[L.next], false).empty()) ++L.next;
  if (L.next >= L.text.size()) L.Fail(L.text.size() ? L.text.size() - 1 : 0, std::string("missing ") + what);
  const size_t ln = L.next++;
  const auto t = Tokens(L.text[ln], true);
  // A line of separators only ("," or "{") has no token once they are blanked.
  if (t.empty()) L.Fail(ln, std::string("expected ") + what + ", got only separators");
  long v;
  if (!ToInt(t[0], v) || v < 1) L.Fail(ln, std::string(what) + " must be a positive integer, got '" + t[0] + "'");
  if (v > limit)
    L.Fail(ln, std::string(what) + " " + std::to_string(v) + " is above the limit " + std::to_string(limit));
  // anything after the count must be an annotation (SDPA writes "2 =nBLOCK")
  for (size_t k = 1; k < t.size(); ++k) {
    double d;
    if (ToDouble(t[k], d)) L.Fail(ln, std::string("unexpected number after ") + what);
  }
  return v;
}

}  // namespace

SdpProblem ParseSdpa(const std::string& text, const std::string& source) {
  if (text.size() > kMaxSdpaBytes)
    throw SdpaFormatError(source + ":0: larger than the limit of " + std::to_string(kMaxSdpaBytes) + " bytes");
  Lines L;
  L.source = source;
  {
    std::istringstream is(text);
    std::string line;
    while (std::getline(is, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      L.text.push_back(line);
    }
  }
  while (L.next < L.text.size()) {
    const auto& s = L.text[L.next];
    const auto p = s.find_first_not_of(" \t");
    if (p != std::string::npos && (s[p] == '"' || s[p] == '*')) {
      ++L.next;
      continue;
    }
    break;
  }
  SdpProblem pr;
  const long m = ReadCount(L, "number of constraint matrices (m)", kMaxSdpaVars);
  const long nb = ReadCount(L, "number of blocks", kMaxSdpaBlocks);
  const size_t bs_line = L.next;
  const std::vector<double> bs = ReadNumbers(L, nb, "block sizes", true);
  long long total_dim = 0;
  for (double b : bs) {
    if (b != std::floor(b) || b == 0) L.Fail(bs_line, "block sizes must be nonzero integers");
    if (std::abs(b) > kMaxSdpaBlockDim) {
      char v[32];
      std::snprintf(v, sizeof v, "%.10g", std::abs(b));
      L.Fail(bs_line, std::string("block size ") + (b < 0 ? "-" : "") + v + " is above the limit " +
                          std::to_string(kMaxSdpaBlockDim));
    }
    total_dim += static_cast<long long>(std::abs(b));
    pr.block_sizes.push_back(static_cast<int>(b));
  }
  if (total_dim > kMaxSdpaTotalDim)
    L.Fail(bs_line, "total block dimension " + std::to_string(total_dim) + " is above the limit " +
                        std::to_string(kMaxSdpaTotalDim));
  const std::vector<double> c = ReadNumbers(L, m, "objective vector c", true);
  pr.c = Eigen::Map<const Eigen::VectorXd>(c.data(), m);
  pr.F.assign(m + 1, {});
  std::set<std::tuple<long, long, long, long>> seen;
  long entries = 0;
  for (size_t ln = L.next; ln < L.text.size(); ++ln) {
    const auto t = Tokens(L.text[ln], false);
    if (t.empty()) continue;
    if (t.size() != 5) L.Fail(ln, "expected 5 fields 'matno blkno i j value', got " + std::to_string(t.size()));
    if (++entries > kMaxSdpaEntries)
      L.Fail(ln, "more than " + std::to_string(kMaxSdpaEntries) + " entries (the limit)");
    long mat, blk, i, j;
    double v;
    if (!ToInt(t[0], mat) || !ToInt(t[1], blk) || !ToInt(t[2], i) || !ToInt(t[3], j))
      L.Fail(ln, "matno, blkno, i, j must be integers");
    if (!ToDouble(t[4], v)) L.Fail(ln, "value '" + t[4] + "' is not a finite number");
    if (mat < 0 || mat > m) L.Fail(ln, "matno " + std::to_string(mat) + " outside 0.." + std::to_string(m));
    if (blk < 1 || blk > nb) L.Fail(ln, "blkno " + std::to_string(blk) + " outside 1.." + std::to_string(nb));
    const long dim = std::abs(pr.block_sizes[blk - 1]);
    if (i < 1 || j < 1 || i > dim || j > dim)
      L.Fail(ln, "entry (" + std::to_string(i) + "," + std::to_string(j) + ") outside block " + std::to_string(blk) +
                     " of size " + std::to_string(dim));
    if (i > j) std::swap(i, j);
    if (pr.block_sizes[blk - 1] < 0 && i != j)
      L.Fail(ln, "off-diagonal entry in diagonal block " + std::to_string(blk));
    if (!seen.insert({mat, blk, i, j}).second)
      L.Fail(ln, "duplicate entry (" + std::to_string(i) + "," + std::to_string(j) + ") of F_" + std::to_string(mat) +
                     " block " + std::to_string(blk));
    pr.F[mat].push_back({static_cast<int>(blk - 1), static_cast<int>(i - 1), static_cast<int>(j - 1), v});
  }
  pr.Validate();
  return pr;
}

SdpProblem ReadSdpaFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SdpaFormatError(path + ":0: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SdpaFormatError(path + ":0: cannot open file");
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= kMaxSdpaBytes && in.read(chunk, sizeof chunk).gcount() > 0)
    text.append(chunk, static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxSdpaBytes)
    throw SdpaFormatError(path + ":0: larger than the limit of " + std::to_string(kMaxSdpaBytes) + " bytes");
  return ParseSdpa(text, path);
}

std::string FormatSdpa(const SdpProblem& p, const std::string& comment) {
  std::ostringstream os;
  char buf[64];
  if (!comment.empty()) {
    std::istringstream cs(comment);
    std::string line;
    while (std::getline(cs, line)) os << "\" " << line << "\n";
  }
  os << p.num_vars() << " =mdim\n" << p.num_blocks() << " =nblocks\n";
  for (int b = 0; b < p.num_blocks(); ++b) os << (b ? " " : "") << p.block_sizes[b];
  os << "\n";
  for (int i = 0; i < p.num_vars(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", p.c[i]);
    os << (i ? " " : "") << buf;
  }
  os << "\n";
  for (size_t i = 0; i < p.F.size(); ++i)
    for (const auto& t : p.F[i]) {
      std::snprintf(buf, sizeof buf, "%.17g", t.value);
      os << i << " " << t.block + 1 << " " << t.row + 1 << " " << t.col + 1 << " " << buf << "\n";
    }
  return os.str();
}

void WriteSdpaFile(const SdpProblem& p, const std::string& path, const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << FormatSdpa(p, comment);
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace hinfdob::lmi
