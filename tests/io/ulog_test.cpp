// The ULog reader (issue 29, first part): a real PX4 log against pyulog's own
// listing of it, a hand-built log of every message type, truncation, appended
// data, hostile bytes; the CSV reader; `identify --list`.
#include "io/log/ulog.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "chirp_log.h"
#include "cli_util.h"
#include "report_util.h"
#include "io/format/json_path.h"
#include "io/log/csv_log.h"
#include "lft/discretize.h"
#include "lft/identification.h"

namespace hinfdob::io {
namespace {

using testing::ChirpLog;
using testing::ChirpUlog;
using testing::Exec;
using testing::Flags;
using testing::SimulateChirp;
using testing::UlogWriter;
using testing::Slurp;

const std::string kData = std::string(HINFDOB_SOURCE_DIR) + "/tests/data/ulog/";

// The topics with data in pyulog's `ulog_info` listing: name, multi id, message size, data points.
struct Listed {
  std::string name;
  int multi = 0, size = 0;
  size_t points = 0;
};
std::vector<Listed> PyulogListing() {
  std::istringstream in(Slurp(kData + "sample_info.txt"));
  const std::regex row(R"(^\s+(\S+) \((\d+), (\d+)\)\s+(\d+)\s+(\d+)\s*$)");
  std::vector<Listed> v;
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_match(line, m, row)) v.push_back({m[1], std::stoi(m[2]), std::stoi(m[3]), std::stoul(m[4])});
  return v;
}

TEST(Ulog, TheSampleLogMatchesPyulogsListing) {
  const UlogLog log = ReadUlogFile(kData + "sample.ulg");
  const std::vector<Listed> want = PyulogListing();
  ASSERT_EQ(want.size(), 15u);
  size_t with_data = 0;
  for (const UlogTopic& t : log.topics) with_data += !t.records.empty();
  EXPECT_EQ(with_data, want.size());
  for (const Listed& w : want) {
    bool found = false;
    for (const UlogTopic& t : log.topics)
      if (t.name == w.name && t.multi_id == w.multi) {
        found = true;
        EXPECT_EQ(t.format->size, w.size) << w.name;
        EXPECT_EQ(t.records.size(), w.points) << w.name;
      }
    EXPECT_TRUE(found) << w.name;
  }
  // "Dropouts: count: 4, total duration: 0.1 s"; the info messages
  EXPECT_EQ(log.dropouts, 4);
  EXPECT_NEAR(log.dropout_s, 0.1, 0.05);
  EXPECT_EQ(log.info.at("sys_name"), "PX4");
  EXPECT_EQ(log.info.at("ver_hw"), "AUAV_X21");
  EXPECT_EQ(log.info.at("ver_sw"), "fd483321a5cf50ead91164356d15aa474643aa73");
  EXPECT_TRUE(log.warnings.empty());
  // timestamps of a topic never run backwards, and a value reads
  for (const UlogTopic& t : log.topics) {
    double last = -1, v = 0;
    for (const auto& r : t.records) {
      ASSERT_TRUE(UlogValue(*t.format, r, "timestamp", 0, &v)) << t.name;
      EXPECT_GE(v, last) << t.name;
      last = v;
    }
  }
}

// ---------------------------------------------------------------- a hand-built log

std::vector<uint8_t> Data(uint16_t id, uint64_t t, float a, float b, float c, int8_t k) {
  std::vector<uint8_t> p;
  UlogWriter::Append(p, id);
  UlogWriter::Append(p, t);
  for (float v : {a, b, c}) UlogWriter::Append(p, v);
  UlogWriter::Append(p, k);  // nested inner.k and the nested type's own padding
  p.insert(p.end(), 3, 0);   // (the top-level record's trailing padding is not logged)
  return p;
}

// Every message type: flags, nested and array formats with padding, info and
// multi-info, parameters and defaults, subscriptions (one removed, one
// re-added), data, logged strings plain and tagged, sync and dropout.
std::vector<uint8_t> EveryMessageType(UlogWriter& w) {
  w.Message('B', Flags());
  w.Message('F', UlogWriter::Bytes("inner:int8_t k;uint8_t[3] _padding0;"));
  w.Message('F', UlogWriter::Bytes("thrust:uint64_t timestamp;float[3] xyz;inner in;uint8_t[3] _padding0;"));
  auto key_value = [](const std::string& key, const std::vector<uint8_t>& value, int prefix = -1) {
    std::vector<uint8_t> p;
    if (prefix >= 0) p.push_back(static_cast<uint8_t>(prefix));
    p.push_back(static_cast<uint8_t>(key.size()));
    p.insert(p.end(), key.begin(), key.end());
    p.insert(p.end(), value.begin(), value.end());
    return p;
  };
  w.Message('I', key_value("char[3] sys_name", UlogWriter::Bytes("PX4")));
  std::vector<uint8_t> one;
  UlogWriter::Append<int32_t>(one, 7);
  w.Message('I', key_value("int32_t ver_sw_release", one));
  w.Message('M', key_value("char[5] perf", UlogWriter::Bytes("ab cd"), 0));
  w.Message('M', key_value("char[2] perf", UlogWriter::Bytes("ef"), 1));
  std::vector<uint8_t> f;
  UlogWriter::Append<float>(f, 1.8f);
  w.Message('P', key_value("float MPC_XY_VEL_P_ACC", f));
  w.Message('Q', key_value("float MPC_XY_VEL_P_ACC", f, 1));
  std::vector<uint8_t> a{0};
  UlogWriter::Append<uint16_t>(a, 3);
  auto name = UlogWriter::Bytes("thrust");
  a.insert(a.end(), name.begin(), name.end());
  w.Message('A', a);
  std::vector<uint8_t> a1{1};
  UlogWriter::Append<uint16_t>(a1, 4);
  a1.insert(a1.end(), name.begin(), name.end());
  w.Message('A', a1);
  for (int k = 0; k < 5; ++k) w.Message('D', Data(3, 1000 + k, 0.5f * k, -1.0f, 2.0f, static_cast<int8_t>(k)));
  w.Message('D', Data(4, 2000, 9.0f, 9.0f, 9.0f, 9));
  std::vector<uint8_t> r;
  UlogWriter::Append<uint16_t>(r, 4);
  w.Message('R', r);
  w.Message('D', Data(4, 2001, 1, 1, 1, 1));  // after its removal: skipped
  std::vector<uint8_t> l{'6'};
  UlogWriter::Append<uint64_t>(l, 1500);
  auto msg = UlogWriter::Bytes("takeoff");
  l.insert(l.end(), msg.begin(), msg.end());
  w.Message('L', l);
  std::vector<uint8_t> c{'4'};
  UlogWriter::Append<uint16_t>(c, 2);
  UlogWriter::Append<uint64_t>(c, 1600);
  c.insert(c.end(), msg.begin(), msg.end());
  w.Message('C', c);
  w.Message('S', {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12});
  std::vector<uint8_t> o;
  UlogWriter::Append<uint16_t>(o, 40);
  w.Message('O', o);
  return w.bytes();
}

TEST(Ulog, AHandBuiltLogOfEveryMessageType) {
  UlogWriter w;
  const UlogLog log = ParseUlog(EveryMessageType(w), "hand.ulg");
  ASSERT_EQ(log.topics.size(), 2u);
  const UlogTopic& t = log.topics[0];
  EXPECT_EQ(t.name, "thrust");
  EXPECT_EQ(t.format->size, 8 + 12 + 4) << "the nested type's padding stays, the record's trailing padding is not logged";
  ASSERT_EQ(t.records.size(), 5u);
  double v = 0;
  ASSERT_TRUE(UlogValue(*t.format, t.records[2], "xyz", 0, &v));
  EXPECT_EQ(v, 1.0);
  ASSERT_TRUE(UlogValue(*t.format, t.records[2], "xyz", 2, &v));
  EXPECT_EQ(v, 2.0);
  ASSERT_TRUE(UlogValue(*t.format, t.records[4], "in.k", 0, &v));
  EXPECT_EQ(v, 4.0);
  EXPECT_FALSE(UlogValue(*t.format, t.records[0], "xyz", 3, &v)) << "out of the array";
  EXPECT_FALSE(UlogValue(*t.format, t.records[0], "_padding0", 0, &v)) << "padding is not a field";
  EXPECT_EQ(log.topics[1].multi_id, 1);
  EXPECT_EQ(log.topics[1].records.size(), 1u) << "the data after the removal is skipped";
  EXPECT_EQ(log.info.at("sys_name"), "PX4");
  EXPECT_EQ(log.info.at("perf"), "ab cdef") << "multi-info continued";
  EXPECT_NEAR(log.parameters.at("MPC_XY_VEL_P_ACC"), 1.8, 1e-6);
  ASSERT_EQ(log.messages.size(), 2u);
  EXPECT_EQ(log.messages[0], "6: takeoff");
  EXPECT_EQ(log.dropouts, 1);
  EXPECT_DOUBLE_EQ(log.dropout_s, 0.04);
  EXPECT_EQ(log.warnings.size(), 1u) << "one data message of no subscription";
}

// A truncated log is read up to its last whole message, with a warning.
TEST(Ulog, ATruncatedLogIsReadUpToItsLastWholeMessage) {
  UlogWriter w;
  const std::vector<uint8_t> full = EveryMessageType(w);
  for (size_t cut : {full.size() - 1, full.size() - 3, full.size() - 7}) {  // inside the last (O, 5 bytes) and the sync (11) message
    std::vector<uint8_t> t(full.begin(), full.begin() + static_cast<long>(cut));
    const UlogLog log = ParseUlog(t, "cut.ulg");
    bool truncated = false;
    for (const std::string& wn : log.warnings) truncated = truncated || wn.find("truncated") != std::string::npos;
    EXPECT_TRUE(truncated) << cut;
    EXPECT_EQ(log.topics[0].records.size(), 5u) << cut;
  }
}

// Appended data (the DATA_APPENDED flag): the messages at the offset are read,
// a partial message before it is dropped; an unknown incompatible flag refuses.
TEST(Ulog, AppendedDataIsReadAndUnknownFlagsAreRefused) {
  UlogWriter w;
  std::vector<uint8_t> b = EveryMessageType(w);
  // the flags message is the first after the 16-byte header; point its offset at the end
  const uint64_t at = b.size() + 7;
  b[16 + 3 + 8] = 1;
  std::memcpy(&b[16 + 3 + 16], &at, 8);
  for (int i = 0; i < 7; ++i) b.push_back(0xEE);  // garbage: a partial message before the appended data
  UlogWriter::Append<uint16_t>(b, static_cast<uint16_t>(Data(3, 0, 0, 0, 0, 0).size()));
  b.push_back('D');
  const auto d = Data(3, 5000, 7, 7, 7, 7);
  b.insert(b.end(), d.begin(), d.end());
  const UlogLog log = ParseUlog(b, "appended.ulg");
  EXPECT_EQ(log.topics[0].records.size(), 6u);
  b[16 + 3 + 8] = 2;  // an incompatible flag this reader does not know
  EXPECT_THROW(ParseUlog(b, "flags.ulg"), InputError);
}

// Hostile bytes: a reader of vehicle input never crashes or reads outside the
// file; every error is an InputError of one line naming an offset.
TEST(Ulog, HostileBytesAreReadOrRefusedCleanly) {
  const std::string s = Slurp(kData + "sample.ulg");
  const std::vector<uint8_t> head(s.begin(), s.begin() + 200000);
  std::mt19937 rng(29);
  int refused = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> b = head;
    for (int k = 0; k < 1 + trial % 8; ++k) b[rng() % b.size()] = static_cast<uint8_t>(rng());
    b.resize(16 + rng() % (b.size() - 16));
    try {
      const UlogLog log = ParseUlog(b, "mut.ulg");
      for (const UlogTopic& t : log.topics)
        for (const auto& r : t.records) ASSERT_GE(r.size(), static_cast<size_t>(t.format->size));
    } catch (const InputError& e) {
      ++refused;
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos);
      EXPECT_NE(what.find("mut.ulg: offset "), std::string::npos) << what;
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_THROW(ParseUlog(std::vector<uint8_t>{'U', 'L', 'o', 'g'}, "short.ulg"), InputError);
}

// ---------------------------------------------------------------- CSV and the command

TEST(Ulog, CsvLogsAndIdentifyList) {
  const std::string csv = testing::ScratchRoot() + "/log.csv";
  std::ofstream(csv) << "time_s,thrust,vx\n0,0.5,0\n0.004,0.51,0.001\n0.008,,0.002\n";
  const CsvLog c = ReadCsvLog(csv);
  EXPECT_EQ(c.columns, (std::vector<std::string>{"time_s", "thrust", "vx"}));
  ASSERT_EQ(c.rows.size(), 3u);
  EXPECT_TRUE(std::isnan(c.rows[2][1])) << "an empty field is a gap";
  const auto l = nlohmann::json::parse(Exec("identify " + csv + " --list --json").out);
  EXPECT_EQ(l["rows"], 3);
  EXPECT_EQ(l["time_column"], "time_s");
  // time running backwards: exit 2 naming the line
  std::ofstream(csv) << "timestamp,vx\n1000,0\n5000,1\n4000,2\n";
  const auto bad = Exec("identify " + csv + " --list");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("line 4: the time runs backwards"), std::string::npos) << bad.err;
  // the ULog listing, as JSON, has pyulog's counts
  const auto u = nlohmann::json::parse(Exec("identify " + kData + "sample.ulg --list --json").out);
  for (const auto& t : u["topics"]) {
    if (t["name"] == "sensor_combined") {
      EXPECT_EQ(t["data_points"], 17070);
    }
  }
  EXPECT_EQ(Exec("identify " + kData + "sample.ulg").status, 2) << "neither --list nor the signals: usage, exit 2";
}


// ---------------------------------------------------------------- identify: log to plant

// The held-out fit can be no better than the noise allows: 1 - sigma_noise / sigma_y over
// the last quarter (the measurement noise of SimulateChirp is 2 mm/s).
double BestHeldOutFit(const ChirpLog& c) {
  const double t0 = 0.75 * c.t_vel.back();
  double m = 0, q = 0;
  int n = 0;
  for (size_t k = 0; k < c.t_vel.size(); ++k)
    if (c.t_vel[k] >= t0) m += c.vel[k], q += c.vel[k] * c.vel[k], ++n;
  m /= n;
  return 1.0 - 0.002 / std::sqrt(q / n - m * m);
}

void ExpectIdentified(const nlohmann::json& id, double K, double T, double tau, const std::string& what,
                      double best_fit) {
  const double k = id["fit"]["K"], t = id["fit"]["T_s"], d = id["fit"]["tau_s"];
  lft::IntegratorLagDelay fit, truth;
  fit.K = k, fit.T = t, fit.tau = d;
  truth.K = K, truth.T = T, truth.tau = tau;
  const auto& band = id["fit"]["coherent_band_hz"];
  const auto& mw = id["uncertainty"]["multiplicative"]["makeweight"];
  const lft::Zpk wm = lft::MakeWeight(mw["dc"], mw["hf"], mw["freq_hz"], mw["mag"]);
  int checked = 0;
  for (double f = band[0].get<double>(); f <= band[1].get<double>(); f *= 1.05, ++checked) {
    const lft::Complex ratio = fit.At(2 * M_PI * f) / truth.At(2 * M_PI * f);
    EXPECT_LT(std::abs(20 * std::log10(std::abs(ratio))), 1.0) << what << " " << f << " Hz";
    EXPECT_LT(std::abs(std::arg(ratio)) * 180 / M_PI, 5.0) << what << " " << f << " Hz";
    // W_m covers the true error
    EXPECT_GE(std::abs(lft::Evaluate(wm, lft::Complex(0.0, 2 * M_PI * f))), std::abs(1.0 / ratio - 1.0)) << what << f;
  }
  EXPECT_GT(checked, 10) << what;
  EXPECT_GT(id["fit"]["validation"]["nrmse_fit"].get<double>(), best_fit - 0.1)
      << what << ": the held-out part in time, against what the noise allows (" << best_fit << ")";
  EXPECT_LT(std::abs(k - K), std::max(3 * id["fit"]["sd_K"].get<double>(), 0.03 * K)) << what;
  EXPECT_LT(std::abs(t - T), std::max(3 * id["fit"]["sd_T_s"].get<double>(), 0.03 * T)) << what;
  EXPECT_LT(std::abs(d - tau), std::max(3 * id["fit"]["sd_tau_s"].get<double>(), 0.002)) << what;
}

TEST(Identify, ChirpLogsInCsvAndUlogGiveThePlantAndASpecThatSynthesizes) {
  const double K = 15.0, T = 0.05, tau = 0.005;
  const ChirpLog c = SimulateChirp(K, T, tau, 120.0);
  const std::string dir = testing::ScratchRoot() + "/identify";
  std::filesystem::create_directories(dir);
  // CSV: one row per command sample, the velocity where it was logged (else empty: a gap-free 100 Hz column)
  {
    std::ofstream csv(dir + "/chirp.csv");
    csv << "time_s,thrust,chirp,vx\n";
    size_t j = 0;
    for (size_t k = 0; k < c.t_cmd.size(); ++k) {
      csv << c.t_cmd[k] << "," << c.cmd[k] << "," << c.chirp[k] << ",";
      if (j < c.t_vel.size() && std::abs(c.t_vel[j] - c.t_cmd[k]) < 1e-9) csv << c.vel[j++];
      csv << "\n";
    }
  }
  {
    const std::vector<uint8_t> b = ChirpUlog(c);
    std::ofstream(dir + "/chirp.ulg", std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<long>(b.size()));
  }
  const std::string spec = std::string(HINFDOB_SOURCE_DIR) + "/examples/quadrotor_vx.json";
  const auto csv = Exec("identify " + dir + "/chirp.csv --input thrust --output vx --excitation chirp --sample-time 0.004 --spec " +
                        spec + " --out " + dir + "/csv --json");
  ASSERT_EQ(csv.status, 0) << csv.err;
  ExpectIdentified(nlohmann::json::parse(csv.out), K, T, tau, "csv", BestHeldOutFit(c));
  const auto ulg = Exec("identify " + dir + "/chirp.ulg --input vehicle_thrust_setpoint.xyz[0] --output vehicle_local_position.vx "
                        "--excitation vehicle_thrust_setpoint.chirp --sample-time 0.004 --spec " + spec + " --out " + dir + "/ulg --json");
  ASSERT_EQ(ulg.status, 0) << ulg.err;
  const nlohmann::json u = nlohmann::json::parse(ulg.out);
  ExpectIdentified(u, K, T, tau, "ulog", BestHeldOutFit(c));
  EXPECT_NEAR(u["signals"][1]["rate_hz"].get<double>(), 100.0, 40.0);
  EXPECT_TRUE(u["signals"][0]["rate_hz"].get<double>() > 200.0);
  // its report.html tells identified.json's numbers
  {
    const std::string page = Slurp(dir + "/ulg/report.html");
    const auto values = hinfdob::testing::PageValues(page);
    EXPECT_GE(values.size(), 10u);
    for (const auto& v : values)
      EXPECT_EQ(hinfdob::testing::NumberPart(v.text), hinfdob::testing::ExpectedText(u, v.pointer, v.digits)) << v.pointer;
  }
  // the identified spec synthesizes, and one page holds the log's plant and its design
  const auto s = Exec("synth " + dir + "/ulg/identified_spec.json --out " + dir + "/syn");
  EXPECT_EQ(s.status, 0) << s.err;
  const auto merged = Exec("report " + dir + "/ulg " + dir + "/syn --out " + dir + "/plant_and_design.html");
  EXPECT_EQ(merged.status, 0) << merged.err;
  EXPECT_EQ(io::ReadReportHtml(dir + "/plant_and_design.html").sections.size(), 2u);
  // --structure: a general model in factors form, its parameters named, the spec synthesizes
  const auto gs = Exec("identify " + dir + "/chirp.csv --input thrust --output vx --excitation chirp --sample-time 0.004 "
                       "--structure integrator,lags=1,zeros=1,delay --spec " + spec + " --out " + dir + "/gen --json");
  ASSERT_EQ(gs.status, 0) << gs.err;
  const nlohmann::json g = nlohmann::json::parse(gs.out);
  EXPECT_EQ(g["fit"]["structure"], "integrators=1,lags=1,zeros=1,pairs=0,delay");
  EXPECT_EQ(g["fit"]["parameters"].size(), 4u);
  EXPECT_TRUE(g["model"].contains("factors"));
  EXPECT_EQ(Exec("synth " + dir + "/gen/identified_spec.json --out " + dir + "/gen_syn").status, 0);
  EXPECT_EQ(Exec("identify " + dir + "/chirp.csv --input thrust --output vx --sample-time 0.004 --structure poles=2 --out " +
                 dir + "/bad").status, 2);
  // a second plant: slower, more delay (a heavier airframe), through the ULog
  {
    const ChirpLog h = SimulateChirp(6.0, 0.15, 0.03, 120.0);
    const std::vector<uint8_t> hb = ChirpUlog(h);
    std::ofstream(dir + "/heavy.ulg", std::ios::binary).write(reinterpret_cast<const char*>(hb.data()), static_cast<long>(hb.size()));
    const auto hv = Exec("identify " + dir + "/heavy.ulg --input vehicle_thrust_setpoint.xyz[0] --output vehicle_local_position.vx "
                         "--excitation vehicle_thrust_setpoint.chirp --sample-time 0.004 --out " + dir + "/heavy --json");
    ASSERT_EQ(hv.status, 0) << hv.err;
    ExpectIdentified(nlohmann::json::parse(hv.out), 6.0, 0.15, 0.03, "heavy", BestHeldOutFit(h));
  }
  // bad signals and backwards time are exit 2
  EXPECT_EQ(Exec("identify " + dir + "/chirp.ulg --input nosuch.x --output vehicle_local_position.vx --sample-time 0.004 --out " +
                 dir + "/bad").status, 2);
  EXPECT_EQ(Exec("identify " + dir + "/chirp.csv --input thrust --output nosuch --sample-time 0.004 --out " + dir + "/bad").status, 2);
}

}  // namespace
}  // namespace hinfdob::io
