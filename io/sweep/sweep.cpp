#include "io/sweep/sweep.h"

#include <poll.h>
#include <sys/prctl.h>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "io/report/bode.h"
#include "io/report/plot.h"
#include "io/format/json_path.h"
#include "io/format/result.h"
#include "io/format/spec.h"
#include "synth/dob_analysis.h"
#include "synth/design.h"

namespace hinfdob::io {

namespace {
using nlohmann::json;

// "a.b[2].c" -> JSON pointer "/a/b/2/c"; InputError on a malformed path.
json::json_pointer Pointer(const std::string& path, const std::string& where) {
  std::string ptr;
  std::string tok;
  // Spec keys are identifiers: a token with any other character ('~' and '/'
  // are JSON pointer syntax) names nothing in a spec.
  auto flush = [&] {
    if (tok.empty()) Fail(where, "malformed path '" + path + "'");
    for (char ch : tok)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'))
        Fail(where, "malformed path '" + path + "': a key has the character '" + std::string(1, ch) + "'");
    ptr += "/" + tok;
    tok.clear();
  };
  for (size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '.') {
      flush();
    } else if (c == '[') {
      if (!tok.empty()) flush();
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) Fail(where, "malformed index in '" + path + "'");
      const std::string idx = path.substr(i + 1, close - i - 1);
      if (idx.find_first_not_of("0123456789") != std::string::npos) Fail(where, "malformed index in '" + path + "'");
      if (idx.size() > 6 || (idx.size() > 1 && idx[0] == '0'))
        Fail(where, "index [" + idx + "] in '" + path + "' is not an index of a spec array");
      ptr += "/" + idx;
      i = close;
      if (i + 1 < path.size() && path[i + 1] == '.') ++i;
    } else {
      tok += c;
    }
  }
  if (!tok.empty()) flush();
  return json::json_pointer(ptr);
}

std::vector<double> Range(const json& v, const std::string& path, bool log) {
  const json& a = GetArray(v, path);
  if (a.size() != 3) Fail(path, "expected [lo, hi, count]");
  const double lo = GetNumber(a[0], IndexPath(path, 0)), hi = GetNumber(a[1], IndexPath(path, 1));
  const int n = GetInt(a[2], IndexPath(path, 2));
  if (n < 1 || n > 10000) Fail(IndexPath(path, 2), "count must be in [1, 10000]");
  if (log && !(lo > 0 && hi > 0)) Fail(path, "log_range needs lo, hi > 0");
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    out.push_back(log ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t);
  }
  return out;
}

}  // namespace

namespace {
// {path: value} of one grid point, as every line of sweep.jsonl carries it.
json ParamsJson(const SweepGrid& grid, size_t index) {
  json params = json::object();
  const std::vector<double> v = grid.Point(index);
  for (size_t k = 0; k < v.size(); ++k) params[grid.parameters[k].path] = v[k];
  return params;
}
}  // namespace

size_t SweepGrid::size() const {
  // Counted in 64 bits and saturated: 16 parameters of 16 values would wrap to 0.
  uint64_t n = 1;
  for (const auto& p : parameters) {
    const uint64_t k = p.values.size();
    if (k != 0 && n > UINT64_MAX / k) return SIZE_MAX;
    n *= k;
  }
  return n > SIZE_MAX ? SIZE_MAX : static_cast<size_t>(n);
}

std::vector<double> SweepGrid::Point(size_t index) const {
  std::vector<double> v(parameters.size());
  for (size_t k = parameters.size(); k-- > 0;) {
    const size_t m = parameters[k].values.size();
    v[k] = parameters[k].values[index % m];
    index /= m;
  }
  return v;
}

SweepGrid ParseGrid(const json& grid, const json& spec) {
  CheckKeys(grid, "", {"parameters", "comment"}, {"parameters"});
  const json& ps = GetArray(grid["parameters"], "parameters");
  if (ps.empty()) Fail("parameters", "no parameters to sweep");
  if (ps.size() > 64) Fail("parameters", std::to_string(ps.size()) + " parameters, above the limit 64");
  SweepGrid g;
  for (size_t i = 0; i < ps.size(); ++i) {
    const std::string at = IndexPath("parameters", i);
    CheckKeys(ps[i], at, {"path", "mode", "values", "log_range", "linear_range"}, {"path"});
    SweepParameter p;
    p.path = GetString(ps[i]["path"], JoinPath(at, "path"));
    if (ps[i].contains("mode")) {
      const std::string mode = GetString(ps[i]["mode"], JoinPath(at, "mode"));
      if (mode != "set" && mode != "scale") Fail(JoinPath(at, "mode"), "must be \"set\" or \"scale\"");
      p.scale = mode == "scale";
    }
    int kinds = 0;
    if (ps[i].contains("values")) {
      ++kinds;
      const json& vs = GetArray(ps[i]["values"], JoinPath(at, "values"));
      if (vs.empty()) Fail(JoinPath(at, "values"), "empty list");
      for (size_t k = 0; k < vs.size(); ++k) p.values.push_back(GetNumber(vs[k], IndexPath(JoinPath(at, "values"), k)));
    }
    if (ps[i].contains("log_range")) ++kinds, p.values = Range(ps[i]["log_range"], JoinPath(at, "log_range"), true);
    if (ps[i].contains("linear_range"))
      ++kinds, p.values = Range(ps[i]["linear_range"], JoinPath(at, "linear_range"), false);
    if (kinds != 1) Fail(at, "needs exactly one of values, log_range, linear_range");
    const json::json_pointer ptr = Pointer(p.path, JoinPath(at, "path"));
    bool present = false;
    try {
      present = spec.contains(ptr);
    } catch (const json::exception&) {
      present = false;  // e.g. an index into an object
    }
    // A MODEL's "scale" may be swept where the spec does not write it (it is 1 there).
    const bool model_scale = !present && ptr.back() == "scale" && [&] {
      try {
        return spec.contains(ptr.parent_pointer()) && spec.at(ptr.parent_pointer()).is_object();
      } catch (const json::exception&) {
        return false;
      }
    }();
    if (!present && !model_scale) Fail(JoinPath(at, "path"), "'" + p.path + "' is not in the spec");
    if (model_scale) {
      g.parameters.push_back(p);
      continue;
    }
    const json& target = spec.at(ptr);
    const bool numbers = target.is_number() || (p.scale && target.is_array() && !target.empty() &&
                                                std::all_of(target.begin(), target.end(),
                                                            [](const json& e) { return e.is_number(); }));
    if (!numbers)
      Fail(JoinPath(at, "path"), "'" + p.path + "' is " + TypeName(target) +
                                     (p.scale ? ", not a number or an array of numbers" : ", not a number"));
    g.parameters.push_back(p);
  }
  if (g.size() > kMaxSweepPoints)
    Fail("parameters", "more than " + std::to_string(kMaxSweepPoints) + " grid points (the limit)");
  return g;
}

json ApplyPoint(const json& spec, const SweepGrid& grid, size_t index) {
  json s = spec;
  const std::vector<double> v = grid.Point(index);
  for (size_t k = 0; k < v.size(); ++k) {
    const auto& p = grid.parameters[k];
    const json::json_pointer ptr = Pointer(p.path, "path");
    if (!s.contains(ptr)) s[ptr] = 1.0;  // a MODEL's absent "scale" (ParseGrid allows only that)
    json& t = s.at(ptr);
    if (!p.scale) {
      t = v[k];
    } else if (t.is_array()) {
      for (auto& e : t) e = e.get<double>() * v[k];
    } else {
      t = t.get<double>() * v[k];
    }
  }
  return s;
}

json RunPoint(const json& spec, const SweepGrid& grid, size_t index) {
  const auto t0 = std::chrono::steady_clock::now();
  json line = {{"index", index}, {"params", ParamsJson(grid, index)}};
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  Spec sp;
  try {
    sp = ParseSpec(ApplyPoint(spec, grid, index));
  } catch (const InputError& e) {
    line["status"] = "bad_spec";
    line["reason"] = e.what();
    return line;
  }
  try {
    const synth::DobDesign d = synth::DesignDob(sp.Models(), sp.synthesis);
    if (!d.ok()) {
      line["status"] = d.status == synth::DesignStatus::kTooLarge ? "bad_spec" : "failed";
      line["reason"] = d.message;
      line["time_s"] = elapsed();
      return line;
    }
    const synth::SynthesisResult& r = d.synthesis;
    const synth::DobAnalysis& a = d.analysis;
    line["status"] = "ok";
    line["gamma"] = r.gamma;
    line["gamma_lmi"] = r.gamma_lmi;
    line["gamma_lower_bound"] = r.gamma_lower_bound ? json(*r.gamma_lower_bound) : json(nullptr);
    line["closed_loop_spectral_radius"] = r.closed_loop_spectral_radius;
    line["d_to_dhat_3db_hz"] = FiniteOrNull(a.bandwidth.bw_3db_hz);
    line["d_to_dhat_band_high_hz"] = FiniteOrNull(a.bandwidth.band_high_hz);
    line["n_to_dhat_peak_db"] = FiniteOrNull(a.bandwidth.n_peak_db);
    // the point's figures as result.json writes them (io::ResultJson)
    const json res = ResultJson(sp, d, nullptr, Timing{});
    line["margins"] = res["margins"]["dob"];
    line["warnings"] = res["warnings"];
  } catch (const std::exception& e) {
    line["status"] = "failed";
    line["reason"] = std::string("error: ") + e.what();
  }
  line["time_s"] = elapsed();
  return line;
}

// Worker processes, not threads: MUMPS (Ipopt's linear solver) keeps module-level
// state and is not reentrant; two solves in threads of one process crash it
// ("PB allocation in DMUMPS_LOAD_INIT", measured). So the pool is a fixed set of
// forked workers (one per core, forked once, not per point) that pull point
// indices from a shared pipe and send back their JSON lines.
std::vector<json> RunSweep(const json& spec, const SweepGrid& grid, const SweepOptions& o) {
  std::vector<size_t> mine;
  for (size_t i = 0; i < grid.size(); ++i)
    if (static_cast<int>(i % o.shards) == o.shard - 1) mine.push_back(i);
  std::vector<json> lines(mine.size());
  if (mine.empty()) return lines;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int nw = std::max(1, std::min<int>(o.threads > 0 ? o.threads : hw, static_cast<int>(mine.size())));
  std::fflush(nullptr);
  int task[2];
  if (::pipe(task) != 0) throw std::runtime_error("sweep: pipe failed");
  struct Worker {
    pid_t pid = -1;
    int fd = -1;
    std::string buf;
    bool open = true;
  };
  std::vector<Worker> workers(nw);
  const pid_t parent = ::getpid();
  for (int w = 0; w < nw; ++w) {
    int res[2];
    if (::pipe(res) != 0) throw std::runtime_error("sweep: pipe failed");
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("sweep: fork failed");
    if (pid == 0) {  // worker
      // A worker dies with its parent (a SIGKILLed sweep leaves no orphan holding
      // the output folder's lock); the check after prctl covers a parent that
      // died before it took effect.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(1);
      ::close(task[1]);
      ::close(res[0]);
      for (int v = 0; v < w; ++v) ::close(workers[v].fd);
      uint64_t k;
      while (::read(task[0], &k, sizeof k) == static_cast<ssize_t>(sizeof k)) {
        std::string rec;
        try {
          rec = RunPoint(spec, grid, mine[k]).dump();
        } catch (const std::exception& e) {
          rec = json({{"index", mine[k]},
                      {"params", ParamsJson(grid, mine[k])},
                      {"status", "failed"},
                      {"reason", std::string("error: ") + e.what()}})
                    .dump();
        }
        const uint64_t hdr[2] = {k, rec.size()};
        std::string out(reinterpret_cast<const char*>(hdr), sizeof hdr);
        out += rec;
        for (size_t off = 0; off < out.size();) {
          const ssize_t n = ::write(res[1], out.data() + off, out.size() - off);
          if (n <= 0) ::_exit(3);
          off += static_cast<size_t>(n);
        }
      }
      ::_exit(0);
    }
    ::close(res[1]);
    workers[w].pid = pid;
    workers[w].fd = res[0];
  }
  ::close(task[0]);
  // feed the task pipe from a thread (it blocks when the pipe is full)
  std::thread feeder([&] {
    for (uint64_t k = 0; k < mine.size(); ++k)
      if (::write(task[1], &k, sizeof k) != static_cast<ssize_t>(sizeof k)) break;
    ::close(task[1]);
  });
  std::vector<bool> have(mine.size(), false);
  size_t done = 0;
  for (int open = nw; open > 0;) {
    std::vector<pollfd> fds;
    for (auto& w : workers)
      if (w.open) fds.push_back({w.fd, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), -1) < 0) continue;
    for (const auto& p : fds) {
      if (!(p.revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = *std::find_if(workers.begin(), workers.end(), [&](const Worker& x) { return x.fd == p.fd; });
      char chunk[65536];
      const ssize_t n = ::read(w.fd, chunk, sizeof chunk);
      if (n <= 0) {
        w.open = false;
        ::close(w.fd);
        --open;
        continue;
      }
      w.buf.append(chunk, static_cast<size_t>(n));
      while (w.buf.size() >= 16) {
        uint64_t hdr[2];
        std::memcpy(hdr, w.buf.data(), sizeof hdr);
        if (w.buf.size() < 16 + hdr[1]) break;
        if (hdr[0] < mine.size() && !have[hdr[0]]) {
          lines[hdr[0]] = json::parse(w.buf.substr(16, hdr[1]));
          have[hdr[0]] = true;
          ++done;
          if (o.progress) o.progress(done, mine.size());
        }
        w.buf.erase(0, 16 + hdr[1]);
      }
    }
  }
  feeder.join();
  std::string deaths;
  for (auto& w : workers) {
    int status = 0;
    ::waitpid(w.pid, &status, 0);
    if (WIFSIGNALED(status)) deaths += " signal " + std::to_string(WTERMSIG(status));
  }
  for (size_t k = 0; k < mine.size(); ++k) {
    if (have[k]) continue;
    lines[k] = {{"index", mine[k]},
                {"params", ParamsJson(grid, mine[k])},
                {"status", "failed"},
                {"reason", "the worker process died before returning this point (" +
                               (deaths.empty() ? std::string("no signal") : deaths.substr(1)) + ")"}};
  }
  return lines;
}

std::vector<size_t> ParetoFront(const std::vector<json>& lines) {
  std::vector<size_t> ok;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].value("status", "") == "ok" && lines[i]["d_to_dhat_3db_hz"].is_number() &&
        lines[i]["n_to_dhat_peak_db"].is_number())
      ok.push_back(i);
  std::vector<size_t> front;
  for (size_t i : ok) {
    const double bi = lines[i]["d_to_dhat_3db_hz"], ni = lines[i]["n_to_dhat_peak_db"];
    bool dominated = false;
    for (size_t j : ok) {
      const double bj = lines[j]["d_to_dhat_3db_hz"], nj = lines[j]["n_to_dhat_peak_db"];
      if (bj >= bi && nj <= ni && (bj > bi || nj < ni)) dominated = true;
    }
    if (!dominated) front.push_back(i);
  }
  return front;
}

std::string PointLabel(const json& params) {
  std::string s;
  for (const auto& [path, v] : params.items()) {
    if (!v.is_number()) continue;
    const size_t dot = path.rfind('.');
    char b[48];
    std::snprintf(b, sizeof b, "%.3g", v.get<double>());
    // one parameter: its value; several: each named by the last part of its path
    s += (s.empty() ? "" : ", ") + (params.size() > 1 ? path.substr(dot == std::string::npos ? 0 : dot + 1) + " " : "") + b;
  }
  return s;
}

int ParetoFigure(const std::vector<json>& lines, const std::vector<size_t>& front, Figure* fig) {
  *fig = Figure{"Weight sweep: disturbance bandwidth against noise amplification", "peak of |n -> d_hat| (dB)", false,
                {}, 900, 560};
  fig->id = "pareto";
  Panel p{"-3 dB bandwidth of d -> d_hat (Hz)", {}};
  Series rest{"other grid points", {}, {}, 0, false, true}, marks{"on the Pareto front", {}, {}, 1, false, true},
      curve{"Pareto front", {}, {}, 1, false, false};
  std::vector<bool> on_front(lines.size(), false);
  for (size_t i : front) on_front[i] = true;
  int n = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const json& l = lines[i];
    if (l.value("status", "") != "ok" || !l["d_to_dhat_3db_hz"].is_number() || !l["n_to_dhat_peak_db"].is_number())
      continue;
    Series& dst = on_front[i] ? marks : rest;
    dst.x.push_back(l["n_to_dhat_peak_db"]);
    dst.y.push_back(l["d_to_dhat_3db_hz"]);
    dst.point_labels.push_back("#" + std::to_string(l.value("index", 0)) + ": " +
                               PointLabel(l.value("params", json::object())));
    ++n;
  }
  if (n == 0) return 0;
  std::vector<std::pair<double, double>> fp;
  for (size_t i : front) fp.push_back({lines[i]["n_to_dhat_peak_db"], lines[i]["d_to_dhat_3db_hz"]});
  std::sort(fp.begin(), fp.end());
  for (const auto& [x, y] : fp) curve.x.push_back(x), curve.y.push_back(y);
  p.series = {curve, marks};
  if (!rest.x.empty()) p.series.push_back(rest);
  fig->panels.push_back(p);
  return n;
}

int WriteParetoSvg(const std::vector<json>& lines, const std::vector<size_t>& front, const std::string& path) {
  Figure fig;
  const int n = ParetoFigure(lines, front, &fig);
  if (n == 0) return 0;
  // the file labels only the front's points (the others would be a blur of text)
  if (fig.panels[0].series.size() > 2) fig.panels[0].series[2].point_labels.clear();
  WriteSvg(fig, path);
  return n;
}

}  // namespace hinfdob::io
